"""verify(): a certificate re-checked on its own data and on an unstable log, with this
verifier's thresholds, as `lyapcert verify` does."""
import json

import numpy as np
import pytest

import lyapcert
from conftest import read_csv, run_cli, suite_path


def positions(name):
    c = read_csv(suite_path(name))
    return c["time"], dict(reference=c["x_ref"], state=c["x"])


@pytest.fixture(scope="module")
def cert():
    t, data = positions("stable_1axis.csv")
    return lyapcert.certify(t, **data, axes="x", threads=2)


def test_holds_on_its_own_data(cert):
    t, data = positions("stable_1axis.csv")
    v = lyapcert.verify(cert, t, **data)
    assert v.holds and v.verdict == "certified" and v.issued_verdict == "certified"
    assert v.level == pytest.approx(cert.level, rel=1e-12)
    assert v.threshold_differences == []
    assert "certificate holds: certified" in v.summary()
    assert cert.verify(t, **data).holds


def test_does_not_hold_on_an_unstable_log(cert):
    t, data = positions("unstable_1axis.csv")
    v = lyapcert.verify(cert, t, **data)
    assert not v.holds and v.verdict != "certified"
    assert "does not hold" in v.summary()


def test_own_thresholds(cert):
    t, data = positions("stable_1axis.csv")
    v = lyapcert.verify(cert, t, **data, violation_budget=0.01, max_bound_ratio=0.5)
    assert v.thresholds["violation_budget"] == 0.01
    assert len(v.threshold_differences) == 2
    with pytest.raises(lyapcert.InputError, match="max_bound_ratio"):
        lyapcert.verify(cert, t, **data, max_bound_ratio=-1)


def test_wrong_dimension(cert):
    c = read_csv(suite_path("stable_2axis.csv"))
    with pytest.raises(lyapcert.InputError, match="dimension 2 but the data has dimension 4"):
        lyapcert.verify(cert, c["time"], reference=np.column_stack([c["x_ref"], c["y_ref"]]),
                        state=np.column_stack([c["x"], c["y"]]), axes=["x", "y"])


@pytest.mark.parametrize("log", ["stable_1axis.csv", "unstable_1axis.csv"])
def test_matches_cli_verify(cli, cli_certificate, log):
    """A certificate the CLI wrote, verified from Python, prints what `lyapcert verify` prints
    (less the sha256 line: arrays have no file hash)."""
    golden = cli_certificate
    path = suite_path(log)
    code, stdout, _ = run_cli(cli, "verify", golden, path)
    t, data = positions(log)
    v = lyapcert.verify(golden, t, **data, source=path)
    assert v.holds == (code == 0)
    expected = "".join(l for l in stdout.splitlines(keepends=True)
                       if "sha256 matches" not in l)
    assert v.summary() == expected


def test_report(cert, tmp_path):
    t, data = positions("unstable_1axis.csv")
    page = tmp_path / "report.html"
    v = cert.report(page, t, **data, units="m")
    assert not v.holds
    html = page.read_text()
    assert "<html" in html.lower() and "does not hold" in html
    with pytest.raises(lyapcert.InputError, match="directory does not exist"):
        cert.report(tmp_path / "no" / "r.html", t, **data)


def test_certify_writes_json_and_report(tmp_path):
    t, data = positions("stable_1axis.csv")
    out, page = tmp_path / "c.json", tmp_path / "r.html"
    cert = lyapcert.certify(t, **data, json=str(out), report=str(page), threads=2,
                            no_cross_check=True)
    assert out.read_text() == cert.to_json()
    assert json.loads(out.read_text())["verdict"] == cert.verdict
    assert page.stat().st_size > 1000
