"""lyapcert: certify from logged data that a black-box controller is stabilising.

The Python face of the C++ library (docs/python.md). ``certify`` learns a
quadratic Lyapunov function V = xiᵀQxi, xi = [e; de/dt], from NumPy arrays and
verifies it; ``verify`` re-checks a certificate on other data with this
verifier's thresholds. The options are the CLI's flags in snake_case and the
results are the CLI's on the same data.

    import numpy as np, lyapcert
    cert = lyapcert.certify(t, reference=altitude_ref, state=altitude)
    print(cert.summary())
    cert.Q, cert.lambda_, cert.level, cert.verdict
"""

import json as _json
import math as _math
import numbers as _numbers
import os as _os
import tempfile as _tempfile

import numpy as _np

from . import _lyapcert
from ._lyapcert import InputError, __version__

__all__ = ["certify", "verify", "Certificate", "Verification", "InputError", "__version__"]


class _Text(str):
    """A str that shows as its text (a notebook cell ending in summary())."""

    def __repr__(self):
        return str(self)


# ---------------------------------------------------------------- arguments


def _number(name, value):
    if value is None:
        return None
    if isinstance(value, (bool, _np.bool_)) or not isinstance(value, _numbers.Real):
        raise InputError(f"{name}: expected a number, got {value!r}")
    return float(value)


def _integer(name, value, low=None, high=None):
    if value is None:
        return None
    if isinstance(value, (bool, _np.bool_)) or not isinstance(value, _numbers.Integral):
        raise InputError(f"{name}: expected an integer, got {value!r}")
    value = int(value)
    if (low is not None and value < low) or (high is not None and value > high):
        raise InputError(f"{name}: expected an integer in [{low}, {high}], got {value}")
    return value


def _flag(name, value):
    if not isinstance(value, (bool, _np.bool_)):
        raise InputError(f"{name}: expected True or False, got {value!r}")
    return bool(value)


def _string(name, value):
    if value is None:
        return None
    if isinstance(value, _os.PathLike):
        value = _os.fspath(value)
    if not isinstance(value, str):
        raise InputError(f"{name}: expected a string, got {value!r}")
    return value


def _strings(name, value):
    if value is None:
        return None
    if isinstance(value, str):
        return [value]
    try:
        items = list(value)
    except TypeError:
        raise InputError(f"{name}: expected a string or a list of strings, got {value!r}") from None
    for i, item in enumerate(items):
        if not isinstance(item, str):
            raise InputError(f"{name}[{i}]: expected a string, got {item!r}")
    return items


def _names_of(value):
    """Column names of a pandas DataFrame or the name of a Series, else None."""
    columns = getattr(value, "columns", None)
    if columns is not None:
        return [str(c) for c in columns]
    name = getattr(value, "name", None)
    if isinstance(name, str):
        return [name]
    return None


def _float_array(name, value):
    try:
        array = _np.asarray(value, dtype=_np.float64)
    except (TypeError, ValueError) as e:
        raise InputError(f"{name}: expected an array of numbers ({e})") from None
    return array


def _time(t):
    if t is None:
        raise InputError("t: the time stamps are required")
    array = _float_array("t", t)
    if array.ndim != 1:
        raise InputError(f"t: expected a 1-D array of time stamps, got shape {array.shape}")
    return array


def _axis_matrix(name, value, n, constant_ok=False):
    """An N x m float64 array from a 1-D array (one axis) or a 2-D one (one column per axis)."""
    array = _float_array(name, value)
    if array.ndim == 0:
        if not constant_ok:
            raise InputError(f"{name}: expected an array with one value per time stamp, got a number")
        return array  # broadcast once the axis count is known
    if array.ndim == 1:
        array = array.reshape(-1, 1)
    elif array.ndim != 2:
        raise InputError(
            f"{name}: expected a 1-D array or a 2-D array with one column per axis, "
            f"got a {array.ndim}-D array of shape {array.shape}")
    if array.shape[0] != n:
        raise InputError(f"{name} has {array.shape[0]} samples (rows), t has {n}")
    if array.shape[1] == 0:
        raise InputError(f"{name} has no columns (axes)")
    return array


def _inputs(value, names, n):
    """The exogenous inputs: a dict name -> 1-D array, or an array (N or N x p) with names."""
    if value is None:
        if names is not None:
            raise InputError("input_names given without input")
        return None, None
    if isinstance(value, dict):
        if names is not None:
            raise InputError("input_names: the names are the keys of the input dict")
        names = [str(k) for k in value]
        columns = [_axis_matrix(f"input[{k!r}]", v, n) for k, v in value.items()]
        for k, c in zip(names, columns):
            if c.shape[1] != 1:
                raise InputError(f"input[{k!r}]: expected a 1-D array, got {c.shape[1]} columns")
        if not columns:
            return None, None
        return _np.hstack(columns), names
    array = _axis_matrix("input", value, n)
    if names is None:
        names = _names_of(value)
    names = _strings("input_names", names)
    if names is not None and len(names) != array.shape[1]:
        raise InputError(f"{len(names)} input_names for {array.shape[1]} input columns")
    return array, names


def _check_finite(arrays, t, keep):
    """First NaN/Inf among the rows `keep`, named by argument and 0-based index."""
    bad_t = ~_np.isfinite(t)
    if bad_t.any():
        i = int(_np.argmax(bad_t))
        raise InputError(f"t[{i}] is {t[i]!r}: time stamps must be finite")
    for name, array, labels in arrays:
        bad = ~_np.isfinite(array) & keep[:, None]
        if bad.any():
            i, k = (int(x) for x in _np.argwhere(bad)[0])
            where = f"{name}[{i}]" if array.shape[1] == 1 else f"{name}[{i}, {k}]"
            label = f" ({labels[k]!r})" if labels else ""
            raise InputError(f"{where}{label} is {array[i, k]!r} (NaN and Inf are not data; "
                             "skip_bad_rows=True drops such rows)")


def _series(t, *, reference, state, error, error_rate, error_accel, reference_rate,
            reference_accel, input, input_names, axes, source, from_, to, skip_bad_rows):
    """The dict `_lyapcert` builds a RawSeries from, checked as the CLI checks its columns."""
    time = _time(t)
    n = time.shape[0]
    positions = reference is not None or state is not None
    if positions and error is not None:
        raise InputError("give either reference + state or error, not both")
    if not positions and error is None:
        raise InputError("no axes: give reference + state or error")
    given = {}
    if positions:
        if state is None:
            raise InputError("reference needs state (e = reference - state)")
        if reference is None:
            raise InputError("state needs reference (a number for a constant setpoint)")
        if error_rate is not None or error_accel is not None:
            raise InputError("error_rate / error_accel need error, not reference + state")
        given["state"] = _axis_matrix("state", state, n)
        m = given["state"].shape[1]
        ref = _axis_matrix("reference", reference, n, constant_ok=True)
        given["reference"] = _np.full((n, m), float(ref)) if ref.ndim == 0 else ref
        extra = {"reference_rate": reference_rate, "reference_accel": reference_accel}
        first, default_axes = "state", _names_of(state)
    else:
        if reference_rate is not None or reference_accel is not None:
            raise InputError("reference_rate / reference_accel need reference + state; with "
                             "error give the reference's motion as input")
        given["error"] = _axis_matrix("error", error, n)
        m = given["error"].shape[1]
        extra = {"error_rate": error_rate, "error_accel": error_accel}
        first, default_axes = "error", _names_of(error)
    for name, value in extra.items():
        if value is not None:
            given[name] = _axis_matrix(name, value, n)
    for name, array in given.items():  # the CLI's CheckSpec messages
        k = array.shape[1]
        if k != m:
            pair = (f"{k} {name} column(s) but {m} {first} column(s)" if name == "reference"
                    else f"{m} {first} column(s) but {k} {name} column(s)")
            raise InputError(pair + "; give one per axis")
    axes = _strings("axes", axes)
    if axes is None:
        axes = default_axes
    if axes is not None and len(axes) != m:
        raise InputError(f"{len(axes)} axis names for {m} axes")
    inputs, input_names = _inputs(input, input_names, n)

    if not skip_bad_rows:
        keep = _np.ones(n, dtype=bool)
        with _np.errstate(invalid="ignore"):
            if from_ is not None:
                keep &= time >= from_
            if to is not None:
                keep &= time <= to
        arrays = [(k, v, axes) for k, v in given.items()]
        if isinstance(input, dict):
            arrays += [(f"input[{k!r}]", inputs[:, [j]], None) for j, k in enumerate(input)]
        elif inputs is not None:
            arrays.append(("input", inputs, input_names))
        _check_finite(arrays, time, keep)
        kept = _np.flatnonzero(keep)
        steps = _np.diff(time[kept])
        if (steps <= 0).any():
            j = int(_np.argmax(steps <= 0))
            i0, i1 = int(kept[j]), int(kept[j + 1])
            how = "repeats" if time[i1] == time[i0] else "is before"
            raise InputError(f"t[{i1}] = {time[i1]!r} {how} t[{i0}] = {time[i0]!r} "
                             "(time must be strictly increasing)")
    series = {"source": source, "time": time, **given}
    if axes is not None:
        series["axes"] = axes
    if inputs is not None:
        series["input"] = inputs
        if input_names is not None:
            series["input_names"] = input_names
    return series


def _load(smooth, gap_factor, from_, to, skip_bad_rows, resolution=None):
    load = {"smooth": _number("smooth", smooth), "gap_factor": _number("gap_factor", gap_factor),
            "from": _number("from_", from_), "to": _number("to", to),
            "skip_bad_rows": _flag("skip_bad_rows", skip_bad_rows)}
    if resolution is not None:
        if isinstance(resolution, _numbers.Real) and not isinstance(resolution, bool):
            resolution = [resolution]
        try:
            values = list(resolution)
        except TypeError:
            raise InputError(f"resolution: expected a step or one per axis, got {resolution!r}") \
                from None
        load["resolution"] = [_number(f"resolution[{i}]", q) for i, q in enumerate(values)]
    return load


def _thresholds(**values):
    return {k: _number(k, v) for k, v in values.items()}


def _check_output(name, path):
    """An output's directory must exist: no learning for a file that cannot be written."""
    path = _string(name, path)
    if path is not None and not _os.path.isdir(_os.path.dirname(_os.path.abspath(path))):
        raise InputError(f"{path}: directory does not exist")
    return path


# ---------------------------------------------------------------- results


def _matrix(rows):
    """A JSON matrix (null for a non-finite entry) as a float array."""
    if rows is None:
        return None
    array = _np.array(rows, dtype=_np.float64)
    if array.ndim == 1 and array.size == 0:
        array = array.reshape(0, 0)
    return array


def _float(x):
    return _math.nan if x is None else float(x)


class Certificate:
    """A certificate (the JSON document ``lyapcert certify --json`` writes).

    Typed views of its fields: ``Q`` and ``L`` (n x n arrays, physical units,
    state order e_1..e_m, de_1..de_m), ``lambda_`` (= ``rate``, 1/time unit),
    ``level``, ``epsilon``, ``verdict`` ("certified", "not_certified",
    "inconclusive"), ``reason``, ``bounds`` (per axis), ``evidence``,
    ``input_model`` (B, G, inputs; None without input). ``document`` is the
    whole JSON as a dict; ``to_json()`` the exact text.
    """

    def __init__(self, document, *, source="<certificate>", _summaries=None):
        if not isinstance(document, str):
            raise InputError(f"Certificate: expected the JSON text, got {type(document).__name__}")
        _lyapcert.check_certificate(document, source)
        self._json = document
        self._source = source
        self._summaries = _summaries
        self.document = _json.loads(document)

    @classmethod
    def from_json(cls, text, *, source="<json>"):
        """Reads and validates a certificate from its JSON text (schema, digest, Q)."""
        return cls(text, source=source)

    @classmethod
    def load(cls, path):
        """Reads and validates a certificate file."""
        path = _os.fspath(path)
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise InputError(f"{path}: cannot read ({e.strerror})") from None
        return cls(text, source=path)

    def to_json(self):
        """The JSON document, byte for byte as the CLI writes it."""
        return self._json

    def save(self, path):
        """Writes the JSON document to `path` atomically (temporary file + rename)."""
        path = _os.fspath(path)
        directory = _os.path.dirname(_os.path.abspath(path))
        if not _os.path.isdir(directory):
            raise InputError(f"{path}: directory does not exist")
        fd, tmp = _tempfile.mkstemp(prefix=_os.path.basename(path) + ".", suffix=".tmp",
                                    dir=directory)
        try:
            with _os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(self._json)
            _os.replace(tmp, path)
        except BaseException:
            if _os.path.exists(tmp):
                _os.unlink(tmp)
            raise

    # Typed fields.
    @property
    def verdict(self):
        return self.document["verdict"]

    @property
    def certified(self):
        return self.verdict == "certified"

    @property
    def reason(self):
        return self.document.get("reason", "")

    @property
    def notes(self):
        return list(self.document.get("notes", []))

    @property
    def reasons(self):
        """The verdict's reason, then the caveats (notes) the certificate records."""
        return [self.reason] + self.notes

    @property
    def method(self):
        return self.document.get("method")

    @property
    def axes(self):
        return list(self.document["axes"])

    @property
    def state_names(self):
        return list(self.document.get("state", []))

    @property
    def Q(self):  # noqa: N802 (the paper's name)
        return _matrix(self.document["Q"])

    @property
    def L(self):  # noqa: N802
        return _matrix(self.document.get("L"))

    @property
    def lambda_(self):
        return _float(self.document["lambda"])

    rate = lambda_

    @property
    def lambda_max(self):
        return _float(self.document.get("lambda_max"))

    @property
    def lambda_train(self):
        return _float(self.document.get("lambda_train"))

    @property
    def epsilon(self):
        return _float(self.document.get("epsilon"))

    @property
    def epsilon_max(self):
        return _float(self.document.get("epsilon_max"))

    @property
    def level(self):
        return _float(self.document.get("level"))

    @property
    def v_max(self):
        return _float(self.document.get("v_max"))

    @property
    def condition_number(self):
        return _float(self.document.get("condition_number"))

    @property
    def samples(self):
        return int(self.document.get("samples", 0))

    @property
    def violation_rate(self):
        return _float(self.document.get("violation_rate"))

    @property
    def violations(self):
        return self.document.get("violations", {})

    @property
    def confidence(self):
        return self.document.get("confidence", {})

    @property
    def bounds(self):
        """Per axis: dict with axis, bound, max_abs_error, ratio, noise_std, signal_to_noise, verdict."""
        return [{k: (_float(v) if k not in ("axis", "verdict") else v) for k, v in b.items()}
                for b in self.document.get("ultimate_bound", [])]

    @property
    def ultimate_bound(self):
        """The ultimate bound of each axis (array, the axis' unit)."""
        return _np.array([b["bound"] for b in self.bounds], dtype=_np.float64)

    @property
    def evidence(self):
        return self.document.get("evidence", {})

    @property
    def input_model(self):
        """B (n x p), G = Q·B (n x p), inputs (names) and the fit's figures; None without input."""
        model = self.document.get("input_model")
        if not model or not model.get("inputs"):
            return None
        out = dict(model)
        n = len(self.document["Q"])
        for key in ("B", "G", "error_per_unit_input"):
            if key in out:
                a = _matrix(out[key])
                out[key] = a.reshape(-1, len(model["inputs"])) if a.size else a
        out["B"] = out["B"].reshape(n, -1)
        return out

    @property
    def B(self):  # noqa: N802
        m = self.input_model
        return None if m is None else m["B"]

    @property
    def G(self):  # noqa: N802
        m = self.input_model
        return None if m is None else m["G"]

    @property
    def input_names(self):
        m = self.input_model
        return [] if m is None else list(m["inputs"])

    @property
    def convex(self):
        return self.document.get("convex")

    @property
    def learning(self):
        return self.document.get("learning")

    @property
    def options(self):
        return self.document.get("options", {})

    @property
    def seed(self):
        return self.document.get("seed")

    @property
    def version(self):
        return self.document.get("version")

    def value(self, xi):
        """V(xi) = xiᵀQxi for a state (n,) or states (N x n)."""
        xi = _np.asarray(xi, dtype=_np.float64)
        return _np.einsum("...i,ij,...j->...", xi, self.Q, xi)

    def summary(self, full=False):
        """What `lyapcert certify` prints (--full: `full=True`). A certificate read from a
        file has no learner's run: its summary is the file's verdict, rate, level, confidence
        and bounds, as certify printed them."""
        if self._summaries is not None:
            return _Text(self._summaries[1 if full else 0])
        return _Text(_lyapcert.certificate_summary(self._json, self._source))

    def verify(self, t, **kwargs):
        """verify(self, t, ...): see lyapcert.verify."""
        return verify(self, t, **kwargs)

    def report(self, path, t, *, plots=None, units=None, time_unit="s", **kwargs):
        """Writes the HTML report of this certificate on the data (as `lyapcert report`): the
        certificate is re-verified on it with this verifier's thresholds (keyword arguments as
        verify's) and the page shows that verdict. Returns the Verification."""
        return _verify(self, t, outputs={"report": _check_output("path", path),
                                         "plots": _string("plots", plots),
                                         "units": _strings("units", units),
                                         "time_unit": _string("time_unit", time_unit)}, **kwargs)

    def __str__(self):
        return self.summary()

    def __repr__(self):
        return (f"<lyapcert.Certificate {self.verdict}: lambda={self.lambda_:.4g}/s, "
                f"level={self.level:.4g}, axes={self.axes}>")


class Verification:
    """A certificate re-checked on data (`lyapcert verify`): the verdict is this verifier's,
    with its own thresholds, never the ones the certificate file records."""

    def __init__(self, fields):
        self._fields = fields
        self.holds = bool(fields["holds"])
        self.verdict = fields["verdict"]
        self.reason = fields["reason"]
        self.issued_verdict = fields["issued_verdict"]
        self.lambda_ = float(fields["lambda"])
        self.lambda_max = float(fields["lambda_max"])
        self.level = float(fields["level"])
        self.certificate_level = float(fields["certificate_level"])
        self.epsilon = float(fields["epsilon"])
        self.samples = int(fields["samples"])
        self.samples_outside = int(fields["samples_outside"])
        self.violations = int(fields["violations"])
        self.violation_rate = float(fields["violation_rate"])
        self.violation_rate_upper = float(fields["violation_rate_upper"])
        self.condition_number = float(fields["condition_number"])
        self.bounds = list(fields["bounds"])
        self.ultimate_bound = _np.array([b["bound"] for b in self.bounds], dtype=_np.float64)
        self.thresholds = dict(fields["thresholds"])
        self.issued_thresholds = dict(fields["issued_thresholds"])
        self.threshold_differences = list(fields["threshold_differences"])
        self.same_input = bool(fields["same_input"])

    def summary(self):
        """What `lyapcert verify` prints."""
        return _Text(self._fields["summary"])

    def __str__(self):
        return self.summary()

    def __repr__(self):
        return (f"<lyapcert.Verification {'holds' if self.holds else 'does not hold'}: "
                f"{self.verdict}>")


# ---------------------------------------------------------------- entry points


def certify(t, *, reference=None, state=None, error=None, error_rate=None, error_accel=None,
            reference_rate=None, reference_accel=None, input=None, input_names=None, axes=None,
            source="<arrays>", smooth=None, gap_factor=None, from_=None, to=None,
            skip_bad_rows=False, resolution=None, method="neural", lambda_=None, gamma=None, epochs=None,
            restarts=None, learning_rate=None, hidden=None, optimizer="adam", seed=1, threads=0,
            violation_budget=None, confidence=None, no_cross_check=False, json=None, report=None,
            plots=None, units=None, time_unit="s"):
    """Learns a Lyapunov certificate from the arrays and verifies it (`lyapcert certify`).

    Data: `t` (N time stamps, strictly increasing) and either `reference` and
    `state` (e = reference - state; a number for a constant setpoint) or `error`
    (with optional `error_rate`, `error_accel`); each 1-D (one axis) or N x m (one
    column per axis). `reference_rate`, `reference_accel`: the reference's logged
    derivatives; `input`: exogenous inputs (dict name -> array, or N x p with
    `input_names`). `axes`: axis names (default: a DataFrame's column names, else
    axis1..m). The other keywords are the CLI's flags (docs/python.md); `json`,
    `report`, `plots` write the files the CLI's --json, --report, --plots write.
    Returns a Certificate; raises InputError on bad input (before any file is written).
    """
    if isinstance(hidden, _numbers.Integral) and not isinstance(hidden, bool):
        hidden = [hidden]
    if hidden is not None:
        try:
            hidden = list(hidden)
        except TypeError:
            raise InputError(f"hidden: expected layer widths, e.g. [32, 32], got {hidden!r}") from None
        hidden = [_integer(f"hidden[{i}]", w) for i, w in enumerate(hidden)]
    options = {
        "method": _string("method", method), "lambda": _number("lambda_", lambda_),
        "gamma": _number("gamma", gamma), "epochs": _integer("epochs", epochs),
        "restarts": _integer("restarts", restarts),
        "learning_rate": _number("learning_rate", learning_rate), "hidden": hidden,
        "optimizer": _string("optimizer", optimizer),
        "seed": _integer("seed", seed, 0, 2**64 - 1), "threads": _integer("threads", threads),
        "violation_budget": _number("violation_budget", violation_budget),
        "confidence": _number("confidence", confidence),
        "no_cross_check": _flag("no_cross_check", no_cross_check)}
    for name in ("epochs", "restarts", "threads"):
        if options[name] is not None and not -2**31 <= options[name] < 2**31:
            raise InputError(f"{name}: out of range, got {options[name]}")
    _lyapcert.check_options(options)  # first, as the CLI
    series = _series(t, reference=reference, state=state, error=error, error_rate=error_rate,
                     error_accel=error_accel, reference_rate=reference_rate,
                     reference_accel=reference_accel, input=input, input_names=input_names,
                     axes=axes, source=_string("source", source), from_=_number("from_", from_),
                     to=_number("to", to), skip_bad_rows=_flag("skip_bad_rows", skip_bad_rows))
    load = _load(smooth, gap_factor, from_, to, skip_bad_rows, resolution)
    outputs = {"json": _check_output("json", json), "report": _check_output("report", report),
               "plots": _string("plots", plots), "units": _strings("units", units),
               "time_unit": _string("time_unit", time_unit)}
    result = _lyapcert.certify(series, load, options, outputs)
    return Certificate(result["json"], source=json or "<certify>",
                       _summaries=(result["summary"], result["full_summary"]))


def _verify(certificate, t, *, outputs, reference=None, state=None, error=None, error_rate=None,
            error_accel=None, reference_rate=None, reference_accel=None, input=None,
            input_names=None, axes=None, source="<arrays>", smooth=None, gap_factor=None,
            from_=None, to=None, skip_bad_rows=False, resolution=None, violation_budget=None,
            confidence=None, max_bound_ratio=None, max_condition=None, min_signal_to_noise=None,
            max_violation_bound=None):
    if isinstance(certificate, (str, _os.PathLike)):
        certificate = Certificate.load(certificate)
    if not isinstance(certificate, Certificate):
        raise InputError("certificate: expected a Certificate or the path of a certificate file, "
                         f"got {type(certificate).__name__}")
    series = _series(t, reference=reference, state=state, error=error, error_rate=error_rate,
                     error_accel=error_accel, reference_rate=reference_rate,
                     reference_accel=reference_accel, input=input, input_names=input_names,
                     axes=axes, source=_string("source", source), from_=_number("from_", from_),
                     to=_number("to", to), skip_bad_rows=_flag("skip_bad_rows", skip_bad_rows))
    # Unnamed axes are the certificate's (its inputs' names, e.g. "x.rate",
    # follow them); a count that differs is the library's dimension message.
    width = series.get("state", series.get("error")).shape[1]
    if "axes" not in series and width == len(certificate.axes):
        series["axes"] = certificate.axes
    # As `lyapcert verify CERT FILE` without column flags: the certificate's own
    # smoothing window and gap factor unless given.
    recorded = certificate.options.get("load", {})
    if smooth is None:
        smooth = recorded.get("smooth_seconds")
    if gap_factor is None:
        gap_factor = recorded.get("gap_factor")
    if resolution is None and recorded.get("resolution"):
        resolution = recorded.get("resolution")
    load = _load(smooth, gap_factor, from_, to, skip_bad_rows, resolution)
    thresholds = _thresholds(violation_budget=violation_budget, confidence=confidence,
                             max_bound_ratio=max_bound_ratio, max_condition=max_condition,
                             min_signal_to_noise=min_signal_to_noise,
                             max_violation_bound=max_violation_bound)
    fields = _lyapcert.verify(certificate.to_json(), certificate._source, series, load, thresholds,
                              outputs)
    return Verification(fields)


def verify(certificate, t, **kwargs):
    """Re-checks a certificate (a Certificate or a file path) on data (`lyapcert verify`).

    Data keywords as certify's (axes default to the certificate's); `smooth`,
    `gap_factor` and `resolution` default to the ones the certificate records. Thresholds:
    violation_budget, confidence, max_bound_ratio, max_condition,
    min_signal_to_noise, max_violation_bound (this verifier's defaults unless
    given, never the file's). Returns a Verification (`.holds`, `.verdict`, ...).
    """
    return _verify(certificate, t, outputs={}, **kwargs)
