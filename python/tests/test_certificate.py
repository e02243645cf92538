"""The Certificate: typed fields, JSON round trip, files, tampering."""
import json

import numpy as np
import pytest

import lyapcert
from conftest import read_csv, suite_path


@pytest.fixture(scope="module")
def cert():
    c = read_csv(suite_path("stable_1axis.csv"))
    return lyapcert.certify(c["time"], reference=c["x_ref"], state=c["x"], axes="x", threads=2)


def test_typed_fields(cert):
    assert cert.verdict == "certified" and cert.certified
    assert isinstance(cert.Q, np.ndarray) and cert.Q.shape == (2, 2) and cert.Q.dtype == np.float64
    np.testing.assert_allclose(cert.Q, cert.Q.T)
    assert np.all(np.linalg.eigvalsh(cert.Q) > 0)
    np.testing.assert_allclose(cert.L @ cert.L.T, cert.Q, rtol=1e-12)
    assert isinstance(cert.lambda_, float) and cert.lambda_ > 0 and cert.rate == cert.lambda_
    assert isinstance(cert.level, float) and cert.level > 0
    assert cert.axes == ["x"] and cert.state_names == ["e_x", "de_x"]
    assert isinstance(cert.reason, str) and cert.reasons[0] == cert.reason
    assert all(isinstance(r, str) for r in cert.reasons)
    assert isinstance(cert.evidence, dict) and "noise_level" in cert.evidence
    [bound] = cert.bounds
    assert bound["axis"] == "x" and 0 < bound["bound"] < bound["max_abs_error"]
    assert cert.ultimate_bound.shape == (1,)
    # Steps of the setpoint: no reference motion between them, no input.
    assert cert.input_model is None and cert.B is None
    assert cert.value(np.zeros(2)) == 0
    assert repr(cert).startswith("<lyapcert.Certificate certified")


def test_summary(cert):
    text = cert.summary()
    assert isinstance(text, str) and "verdict: certified" in text and "ultimate bound: |x|" in text
    assert repr(text) == text  # shows as text in a notebook
    assert cert.summary(full=True).startswith(text.rstrip("\n").rsplit("\n", 1)[0])
    assert "training runs:" in cert.summary(full=True)


def test_json_round_trip(cert, tmp_path):
    text = cert.to_json()
    again = lyapcert.Certificate.from_json(text)
    assert again.to_json() == text
    np.testing.assert_array_equal(again.Q, cert.Q)
    assert again.lambda_ == cert.lambda_ and again.verdict == cert.verdict
    assert again.bounds == cert.bounds
    path = tmp_path / "c.json"
    cert.save(path)
    assert path.read_text() == text
    loaded = lyapcert.Certificate.load(path)
    assert loaded.to_json() == text
    assert "verdict: certified" in loaded.summary()  # from the file's fields


def test_file_summary_says_what_certify_said(cert):
    """A loaded certificate's summary (C++ CertificateFileSummary, from the file's fields)
    repeats the lines certify printed: verdict, why, rate, level, confidence, bounds."""
    lines = lyapcert.Certificate.from_json(cert.to_json()).summary().splitlines()
    assert lines[0].startswith("lyapcert certificate <json> (lyapcert ")
    assert any(line.startswith("  ultimate bound: |") for line in lines)
    printed = cert.summary().splitlines()
    for line in lines[1:]:
        assert line in printed


def test_cli_certificate_loads(cli_certificate):
    """A certificate the CLI wrote reads with the same fields."""
    path = cli_certificate
    cert = lyapcert.Certificate.load(path)
    doc = json.loads(open(path).read())
    np.testing.assert_array_equal(cert.Q, np.array(doc["Q"]))
    assert cert.lambda_ == doc["lambda"] and cert.level == doc["level"]


def test_tampered_certificate_is_refused(cert):
    doc = json.loads(cert.to_json())
    doc["lambda"] = 2 * doc["lambda"]
    with pytest.raises(lyapcert.InputError, match="digest"):
        lyapcert.Certificate.from_json(json.dumps(doc))
    with pytest.raises(lyapcert.InputError, match="<json>"):
        lyapcert.Certificate.from_json("{not json")
    with pytest.raises(lyapcert.InputError, match="cannot read"):
        lyapcert.Certificate.load("/nonexistent/c.json")


def test_input_model():
    c = read_csv(suite_path("stable_1axis_errors.csv"))
    t = c["time"]
    wind = np.sin(0.7 * t)
    cert = lyapcert.certify(t, error=c["x_err"], input={"wind": wind}, threads=2,
                            no_cross_check=True)
    model = cert.input_model
    assert cert.input_names == ["wind"] and model["B"].shape == (2, 1)
    np.testing.assert_allclose(model["G"], cert.Q @ model["B"], rtol=1e-9, atol=1e-12)
    again = lyapcert.Certificate.from_json(cert.to_json())
    np.testing.assert_array_equal(again.B, cert.B)


def test_error_mode_without_input():
    c = read_csv(suite_path("stable_1axis_errors.csv"))
    cert = lyapcert.certify(c["time"], error=c["x_err"], threads=2, no_cross_check=True)
    assert cert.axes == ["axis1"]
    assert cert.input_model is None and cert.B is None and cert.input_names == []
