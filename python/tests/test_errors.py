"""Bad input: an InputError (a ValueError) naming the argument and the index, with the
CLI's message where the CLI has the same error; no output file written."""
import os
import re

import numpy as np
import pytest

import lyapcert
from conftest import read_csv, run_cli, suite_path


@pytest.fixture(scope="module")
def log():
    c = read_csv(suite_path("stable_1axis.csv"))
    return c["time"], c["x_ref"], c["x"]


def certify_error(*args, **kwargs):
    with pytest.raises(lyapcert.InputError) as e:
        lyapcert.certify(*args, **kwargs)
    return str(e.value)


def test_input_error_is_a_value_error():
    assert issubclass(lyapcert.InputError, ValueError)


def test_mismatched_length(log):
    t, r, x = log
    assert certify_error(t, reference=r, state=x[:-1]) == (
        f"state has {len(t) - 1} samples (rows), t has {len(t)}")


def test_nan_names_argument_and_index(log):
    t, r, x = log
    x = x.copy()
    x[17] = np.nan
    assert certify_error(t, reference=r, state=x).startswith("state[17] is nan")


def test_inf_in_a_column_of_two(log):
    t, r, x = log
    ref = np.column_stack([r, r])
    ref[5, 1] = np.inf
    message = certify_error(t, reference=ref, state=np.column_stack([x, x]), axes=["a", "b"])
    assert message.startswith("reference[5, 1] ('b') is inf")


def test_nan_in_input_dict(log):
    t, r, x = log
    w = np.zeros_like(t)
    w[3] = np.nan
    assert certify_error(t, reference=r, state=x, input={"wind": w}).startswith(
        "input['wind'][3] is nan")


def test_nan_time(log):
    t, r, x = log
    t = t.copy()
    t[2] = np.nan
    assert certify_error(t, reference=r, state=x).startswith("t[2] is nan")


def test_skip_bad_rows_drops_them(log):
    t, r, x = log
    x = x.copy()
    x[17] = np.nan
    cert = lyapcert.certify(t, reference=r, state=x, skip_bad_rows=True, threads=2,
                            no_cross_check=True, epochs=30, restarts=1)
    assert cert.document["input"]["rows_skipped"] == 1


def test_nan_outside_window_is_ignored(log):
    t, r, x = log
    x = x.copy()
    x[0] = np.nan
    cert = lyapcert.certify(t, reference=r, state=x, from_=1.0, threads=2, no_cross_check=True,
                            epochs=30, restarts=1)
    assert cert.document["input"]["rows_outside_window"] > 0


def test_time_not_increasing(log):
    t, r, x = log
    t = t.copy()
    t[10] = t[9]
    assert certify_error(t, reference=r, state=x).startswith(
        f"t[10] = {t[10]!r} repeats t[9] = {t[9]!r}")
    t[10] = t[9] - 1
    assert "is before t[9]" in certify_error(t, reference=r, state=x)


def test_wrong_dimensions(log):
    t, r, x = log
    assert certify_error(t, reference=r, state=x.reshape(-1, 1, 1)).startswith(
        "state: expected a 1-D array or a 2-D array with one column per axis, got a 3-D array")
    assert certify_error(np.column_stack([t, t]), reference=r, state=x).startswith(
        "t: expected a 1-D array of time stamps")
    assert certify_error(t, reference=np.column_stack([r, r]), state=x) == (
        "2 reference column(s) but 1 state column(s); give one per axis")
    assert certify_error(t, reference=r, state=x, axes=["a", "b"]) == "2 axis names for 1 axes"


def test_wrong_combinations(log):
    t, r, x = log
    assert certify_error(t, reference=r, state=x, error=x) == (
        "give either reference + state or error, not both")
    assert certify_error(t) == "no axes: give reference + state or error"
    assert certify_error(t, reference=r) == "reference needs state (e = reference - state)"
    assert certify_error(t, error=x, reference_rate=x).startswith(
        "reference_rate / reference_accel need reference + state")
    assert certify_error(t, reference=r, state=["a"] * len(t)).startswith(
        "state: expected an array of numbers")


def test_option_types(log):
    t, r, x = log
    assert certify_error(t, reference=r, state=x, epochs=1.5) == "epochs: expected an integer, got 1.5"
    assert certify_error(t, reference=r, state=x, lambda_="fast") == (
        "lambda_: expected a number, got 'fast'")
    assert certify_error(t, reference=r, state=x, seed=-1).startswith("seed: expected an integer in")
    assert certify_error(t, reference=r, state=x, optimizer="sgd") == (
        "column 'optimizer': unknown optimizer 'sgd' (expected adam or gd)")
    with pytest.raises(TypeError):
        lyapcert.certify(t, reference=r, state=x, no_such_option=1)


# CLI flags, keywords: the library's validation message, as `lyapcert certify` prints it
# (the library names the option field, "column 'epochs': ...", the CLI the flag that sets
# it, "--epochs: ...").
SAME_AS_CLI = [
    (["--lambda", "-1"], dict(lambda_=-1.0)),
    (["--epochs", "0"], dict(epochs=0)),
    (["--restarts", "0"], dict(restarts=0)),
    (["--threads", "-1"], dict(threads=-1)),
    (["--hidden", "0"], dict(hidden=[0])),
    (["--learning-rate", "0"], dict(learning_rate=0.0)),
    (["--violation-budget", "1.5"], dict(violation_budget=1.5)),
    (["--confidence", "1"], dict(confidence=1.0)),
    (["--method", "paper", "--restarts", "0"], dict(method="paper", restarts=0)),
]


@pytest.mark.parametrize("flags,keywords", SAME_AS_CLI, ids=[" ".join(f) for f, _ in SAME_AS_CLI])
def test_option_messages_are_the_clis(cli, tmp_path, log, flags, keywords):
    t, r, x = log
    path = suite_path("stable_1axis.csv")
    out = tmp_path / "cert.json"
    _, _, stderr = run_cli(cli, "certify", path, "--reference", "x_ref", "--state", "x", *flags,
                           "--json", str(out), expect=2)
    assert not out.exists()
    message = certify_error(t, reference=r, state=x, json=str(out), **keywords)
    field = re.match(r"column '([a-z_.]+)': ", message)
    if field:
        flag = "--" + field.group(1).split(".")[-1].replace("_", "-")
        if flag in flags:
            message = flag + ": " + message[field.end():]
    assert stderr.strip() == "lyapcert: error: " + message
    assert not out.exists()


@pytest.mark.parametrize("flags,keywords", [
    (["--smooth", "-1"], dict(smooth=-1.0)),
    (["--gap-factor", "1"], dict(gap_factor=1.0)),
    (["--from", "5", "--to", "2"], dict(from_=5.0, to=2.0)),
], ids=["smooth", "gap_factor", "window"])
def test_load_messages_are_the_clis(cli, log, flags, keywords):
    """Load options: the same message after the source (the CLI's file, here the arrays')."""
    t, r, x = log
    path = suite_path("stable_1axis.csv")
    _, _, stderr = run_cli(cli, "certify", path, "--reference", "x_ref", "--state", "x", *flags,
                           expect=2)
    message = certify_error(t, reference=r, state=x, source=path, **keywords)
    assert stderr.strip() == "lyapcert: error: " + message


def test_no_output_file_on_error(tmp_path, log):
    t, r, x = log
    x = x.copy()
    x[100] = np.inf
    out, page = tmp_path / "c.json", tmp_path / "r.html"
    certify_error(t, reference=r, state=x, json=str(out), report=str(page))
    assert not out.exists() and not page.exists()
    message = certify_error(t, reference=r, state=x[:10], json=str(tmp_path / "no" / "c.json"))
    assert "samples" in message
    assert os.listdir(tmp_path) == []


def test_missing_output_directory_fails_before_learning(tmp_path, log):
    t, r, x = log
    target = tmp_path / "missing" / "c.json"
    assert certify_error(t, reference=r, state=x, json=str(target)) == (
        f"{target}: directory does not exist")


def test_too_few_samples(log):
    t, r, x = log
    assert "too few samples: 5 rows" in certify_error(t[:5], reference=r[:5], state=x[:5])
