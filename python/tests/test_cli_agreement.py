"""certify() on arrays gives the CLI's certificate on the same CSV: the same verdict,
Q, L, lambda, level, bounds and evidence, bit for bit (the same MakeDataset path
and options), and the same printed summary."""
import json
import re

import numpy as np
import pytest

import lyapcert
from conftest import assert_same, comparable, read_csv, run_cli, suite_path

# name, CSV, CLI column flags, Python data keywords from the columns
CASES = [
    ("stable_1axis", "stable_1axis.csv", ["--reference", "x_ref", "--state", "x"],
     lambda c: dict(reference=c["x_ref"], state=c["x"], axes="x")),
    ("stable_1axis_errors", "stable_1axis_errors.csv", ["--error", "x_err"],
     lambda c: dict(error=c["x_err"], axes="x_err")),
    ("stable_2axis", "stable_2axis.csv", ["--reference", "x_ref,y_ref", "--state", "x,y"],
     lambda c: dict(reference=np.column_stack([c["x_ref"], c["y_ref"]]),
                    state=np.column_stack([c["x"], c["y"]]), axes=["x", "y"])),
    ("unstable_1axis", "unstable_1axis.csv", ["--reference", "x_ref", "--state", "x"],
     lambda c: dict(reference=c["x_ref"], state=c["x"], axes="x")),
    ("limit_cycle_1axis", "limit_cycle_1axis.csv", ["--reference", "x_ref", "--state", "x"],
     lambda c: dict(reference=c["x_ref"], state=c["x"], axes="x")),
    ("noise_floor", "noise_floor.csv", ["--reference", "x_ref", "--state", "x"],
     lambda c: dict(reference=c["x_ref"], state=c["x"], axes="x")),
]

# CLI flags -> keywords (the options of the CLI, in snake_case).
OPTION_CASES = [
    (["--lambda", "0.5"], dict(lambda_=0.5)),
    (["--method", "convex"], dict(method="convex")),
    (["--epochs", "60", "--restarts", "2", "--hidden", "8,8", "--optimizer", "gd",
      "--learning-rate", "0.05", "--gamma", "0.02", "--seed", "7", "--no-cross-check"],
     dict(epochs=60, restarts=2, hidden=[8, 8], optimizer="gd", learning_rate=0.05, gamma=0.02,
          seed=7, no_cross_check=True)),
    (["--smooth", "0.15", "--from", "1", "--to", "18", "--gap-factor", "4",
      "--violation-budget", "0.1", "--confidence", "0.9"],
     dict(smooth=0.15, from_=1.0, to=18.0, gap_factor=4.0, violation_budget=0.1, confidence=0.9)),
    (["--method", "paper", "--epochs", "20", "--restarts", "3"],
     dict(method="paper", epochs=20, restarts=3)),
    (["--resolution", "0.01"], dict(resolution=0.01)),
]


def untimed(text):
    return re.sub(r", [0-9.e+-]+ s on ([0-9]+) thread", r", (time) s on \1 thread", text)


def certify_both(cli, tmp_path, csv, flags, data, options):
    out = tmp_path / "cli.json"
    code, stdout, _ = run_cli(cli, "certify", csv, "--time", "time", *flags, "--threads", "2",
                              "--json", str(out))
    assert code in (0, 1)
    cert = lyapcert.certify(data["time"], **data["kw"], threads=2, source=csv, **options)
    return json.loads(out.read_text()), cert, stdout


@pytest.mark.parametrize("name,csv,flags,keywords", CASES, ids=[c[0] for c in CASES])
def test_suite_matches_cli(cli, tmp_path, name, csv, flags, keywords):
    path = suite_path(csv)
    columns = read_csv(path)
    data = {"time": columns["time"], "kw": keywords(columns)}
    doc, cert, stdout = certify_both(cli, tmp_path, path, flags, data, {})
    assert cert.verdict == doc["verdict"]
    np.testing.assert_array_equal(cert.Q, np.array(doc["Q"]))
    assert cert.lambda_ == doc["lambda"]
    assert_same(comparable(doc), comparable(cert.document))
    # The summary is the CLI's output, less the line naming the JSON file and
    # the run time.
    printed = "".join(l for l in stdout.splitlines(keepends=True) if not l.startswith("certificate: "))
    assert untimed(cert.summary()) == untimed(printed)


@pytest.mark.parametrize("flags,options", OPTION_CASES, ids=[" ".join(f) for f, _ in OPTION_CASES])
def test_options_match_cli(cli, tmp_path, flags, options):
    path = suite_path("stable_1axis.csv")
    columns = read_csv(path)
    data = {"time": columns["time"], "kw": dict(reference=columns["x_ref"], state=columns["x"], axes="x")}
    doc, cert, _ = certify_both(cli, tmp_path, path, ["--reference", "x_ref", "--state", "x", *flags],
                                data, options)
    assert_same(comparable(doc), comparable(cert.document))


def test_demo_matches_cli(cli, tmp_path):
    """The demo's drone altitude log (a moving reference: the input model's B, G)."""
    run_cli(cli, "demo", "--out", str(tmp_path), "--quiet", "--threads", "2", expect=0)
    csv = str(tmp_path / "drone_altitude.csv")
    columns = read_csv(csv)
    cert = lyapcert.certify(columns["time"], reference=columns["altitude_ref"],
                            state=columns["altitude"], axes="altitude", threads=2, source=csv)
    doc = json.loads((tmp_path / "certificate.json").read_text())
    assert cert.verdict == doc["verdict"] == "certified"
    assert_same(comparable(doc), comparable(cert.document))
    assert cert.input_model is not None and cert.B.shape == (2, len(cert.input_names))


def test_constant_reference_and_inputs_match_cli(cli, tmp_path):
    """A number as the reference (a constant setpoint) and exogenous input columns."""
    path = suite_path("stable_1axis_errors.csv")
    columns = read_csv(path)
    t = columns["time"]
    gust = np.sin(0.7 * t)
    csv = tmp_path / "with_input.csv"
    np.savetxt(csv, np.column_stack([t, -columns["x_err"], gust]), delimiter=",",
               header="time,x,gust", comments="", fmt="%.17g")
    out = tmp_path / "cli.json"
    run_cli(cli, "certify", str(csv), "--reference", "0", "--state", "x", "--input", "gust",
            "--threads", "2", "--json", str(out))
    read = read_csv(str(csv))
    cert = lyapcert.certify(read["time"], reference=0.0, state=read["x"], axes="x",
                            input={"gust": read["gust"]}, threads=2)
    assert_same(comparable(json.loads(out.read_text())), comparable(cert.document))
    assert cert.input_names == ["gust"]


def test_logged_reference_motion_matches_cli(cli, tmp_path):
    """--reference-rate / --reference-accel columns against reference_rate= / reference_accel=."""
    run_cli(cli, "demo", "--out", str(tmp_path), "--quiet", "--threads", "2", expect=0)
    demo = read_csv(str(tmp_path / "drone_altitude.csv"))
    t, r = demo["time"], demo["altitude_ref"]
    rate = np.gradient(r, t)
    accel = np.gradient(rate, t)
    csv = tmp_path / "logged.csv"
    np.savetxt(csv, np.column_stack([t, r, demo["altitude"], rate, accel]), delimiter=",",
               header="time,z_ref,z,z_ref_rate,z_ref_accel", comments="", fmt="%.17g")
    out = tmp_path / "cli.json"
    run_cli(cli, "certify", str(csv), "--reference", "z_ref", "--state", "z", "--reference-rate",
            "z_ref_rate", "--reference-accel", "z_ref_accel", "--threads", "2", "--json", str(out))
    read = read_csv(str(csv))
    cert = lyapcert.certify(read["time"], reference=read["z_ref"], state=read["z"],
                            reference_rate=read["z_ref_rate"], reference_accel=read["z_ref_accel"],
                            axes="z", threads=2)
    assert_same(comparable(json.loads(out.read_text())), comparable(cert.document))
    assert cert.input_names == ["z.rate", "z.accel"]


class Frame:
    """Stands in for a pandas DataFrame: column names and an array."""

    def __init__(self, columns, values):
        self.columns = columns
        self._values = values

    def __array__(self, dtype=None):
        return np.asarray(self._values, dtype=dtype)


def test_axis_names_from_frame_columns():
    c = read_csv(suite_path("stable_2axis.csv"))
    state = Frame(["x", "y"], np.column_stack([c["x"], c["y"]]))
    cert = lyapcert.certify(c["time"], reference=np.column_stack([c["x_ref"], c["y_ref"]]),
                            state=state, threads=2, method="convex")
    assert cert.axes == ["x", "y"] and cert.Q.shape == (4, 4)
