// The `_lyapcert` extension: the public API for the Python package (docs/python.md).
// python/lyapcert/__init__.py checks and normalises the arguments (NumPy arrays,
// option types) and passes plain dicts; this file maps them onto RawSeries,
// LoadOptions, CertifyOptions and VerifyOptions the way apps/lyapcert/main.cpp
// maps its flags, so that the same data and options give the CLI's results
// (and the CLI's printed texts: CertifySummary, VerifySummary, CertificateFileSummary).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lyapcert/certificate.h"
#include "lyapcert/certify.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"
#include "lyapcert/report.h"
#include "lyapcert/reverify.h"
#include "lyapcert/version.h"

namespace py = pybind11;

namespace {

template <class T>
std::optional<T> Get(const py::dict& d, const char* key) {
  if (!d.contains(key)) return std::nullopt;
  const py::object value = d[key];
  if (value.is_none()) return std::nullopt;
  return value.cast<T>();
}

template <class T>
void Set(const py::dict& d, const char* key, T* target) {
  if (auto value = Get<T>(d, key)) *target = std::move(*value);
}

lyapcert::RawSeries SeriesFrom(const py::dict& d) {
  lyapcert::RawSeries s;
  Set(d, "source", &s.source);
  Set(d, "axes", &s.axes);
  Set(d, "time", &s.time);
  Set(d, "reference", &s.reference);
  Set(d, "state", &s.state);
  Set(d, "error", &s.error);
  Set(d, "error_rate", &s.error_rate);
  Set(d, "error_accel", &s.error_accel);
  Set(d, "reference_rate", &s.reference_rate);
  Set(d, "reference_accel", &s.reference_accel);
  Set(d, "input", &s.input);
  Set(d, "input_names", &s.input_names);
  return s;
}

// InputFlags::Load of the CLI (no delimiter or extra fields: no CSV here).
lyapcert::LoadOptions LoadFrom(const py::dict& d) {
  lyapcert::LoadOptions o;
  o.smooth_seconds = Get<double>(d, "smooth");
  o.from = Get<double>(d, "from");
  o.to = Get<double>(d, "to");
  Set(d, "skip_bad_rows", &o.skip_bad_rows);
  Set(d, "gap_factor", &o.gap_factor);
  Set(d, "resolution", &o.resolution);
  return o;
}

// The CLI's learner flags, keyword for keyword (CertifySettings maps both).
lyapcert::CertifyOptions CertifyFrom(const py::dict& d) {
  lyapcert::CertifySettings s;
  Set(d, "method", &s.method);
  Set(d, "optimizer", &s.optimizer);
  s.lambda = Get<double>(d, "lambda");
  s.gamma = Get<double>(d, "gamma");
  s.epochs = Get<int>(d, "epochs");
  s.restarts = Get<int>(d, "restarts");
  s.learning_rate = Get<double>(d, "learning_rate");
  Set(d, "hidden", &s.hidden);
  Set(d, "seed", &s.seed);
  Set(d, "threads", &s.threads);
  Set(d, "violation_budget", &s.violation_budget);
  Set(d, "confidence", &s.confidence);
  Set(d, "no_cross_check", &s.no_cross_check);
  return s.Options();
}

// VerifyFlags of the CLI: this verifier's defaults unless given.
lyapcert::VerifyOptions ThresholdsFrom(const py::dict& d) {
  lyapcert::VerifyOptions t;
  Set(d, "violation_budget", &t.violation_budget);
  Set(d, "confidence", &t.confidence);
  Set(d, "max_bound_ratio", &t.max_bound_ratio);
  Set(d, "max_condition", &t.max_condition);
  Set(d, "min_signal_to_noise", &t.min_signal_to_noise);
  Set(d, "max_violation_bound", &t.max_violation_bound);
  return t;
}

struct ReportRequest {
  std::string report;  // HTML file, empty: none
  std::string plots;   // SVG directory, empty: none
  lyapcert::ReportOptions options;
};

ReportRequest ReportFrom(const py::dict& d) {
  ReportRequest r;
  Set(d, "report", &r.report);
  Set(d, "plots", &r.plots);
  Set(d, "units", &r.options.units);
  Set(d, "time_unit", &r.options.time_unit);
  return r;
}

void WriteReport(const ReportRequest& r, const std::string& json, const lyapcert::Dataset& data) {
  if (!r.report.empty()) lyapcert::WriteHtmlReport(r.report, json, data, r.options);
  if (!r.plots.empty()) (void)lyapcert::WritePlots(r.plots, json, data, r.options);
}

py::dict ThresholdsDict(const lyapcert::VerifyOptions& t) {
  py::dict d;
  d["violation_budget"] = t.violation_budget;
  d["confidence"] = t.confidence;
  d["max_bound_ratio"] = t.max_bound_ratio;
  d["max_condition"] = t.max_condition;
  d["min_signal_to_noise"] = t.min_signal_to_noise;
  d["max_violation_bound"] = t.max_violation_bound;
  return d;
}

py::dict VerificationDict(const lyapcert::StoredCertificate& cert, const lyapcert::Dataset& data,
                          const lyapcert::Reverification& r, const std::string& label) {
  const lyapcert::Verification& v = r.verification;
  py::dict d;
  d["holds"] = r.holds();
  d["verdict"] = std::string(lyapcert::to_string(v.verdict));
  d["reason"] = v.reason;
  d["issued_verdict"] = std::string(lyapcert::to_string(r.issued_verdict));
  d["lambda"] = cert.lambda;
  d["lambda_max"] = v.lambda_max;
  d["level"] = v.level;
  d["certificate_level"] = cert.level;
  d["epsilon"] = v.epsilon;
  d["samples"] = static_cast<std::int64_t>(v.samples);
  d["samples_outside"] = static_cast<std::int64_t>(v.samples_outside);
  d["violations"] = static_cast<std::int64_t>(v.violations);
  d["violation_rate"] = v.violation_rate;
  d["violation_rate_upper"] = v.violation_rate_upper;
  d["condition_number"] = v.condition_scaled;
  py::list axes;
  for (const auto& a : v.axes) {
    py::dict x;
    x["axis"] = a.name;
    x["bound"] = a.ultimate_bound;
    x["max_abs_error"] = a.max_abs_error;
    x["ratio"] = a.bound_ratio;
    x["noise_std"] = a.noise_std;
    x["signal_to_noise"] = a.signal_to_noise;
    x["verdict"] = std::string(lyapcert::to_string(a.verdict));
    axes.append(std::move(x));
  }
  d["bounds"] = std::move(axes);
  d["thresholds"] = ThresholdsDict(r.thresholds);
  d["issued_thresholds"] = ThresholdsDict(r.issued);
  d["threshold_differences"] = r.threshold_differences;
  d["same_input"] = !cert.input_sha256.empty() && cert.input_sha256 == data.input_sha256;
  d["summary"] = lyapcert::VerifySummary(cert, data, r, label);
  return d;
}

// certify(series, load, options, outputs) -> {json, summary, full_summary}
py::dict CertifyArrays(const py::dict& series_in, const py::dict& load_in,
                       const py::dict& options_in, const py::dict& outputs_in) {
  const lyapcert::RawSeries series = SeriesFrom(series_in);
  const lyapcert::LoadOptions load = LoadFrom(load_in);
  const lyapcert::CertifyOptions options = CertifyFrom(options_in);
  const ReportRequest report = ReportFrom(outputs_in);
  const std::string json_path = Get<std::string>(outputs_in, "json").value_or("");
  std::string json, brief, full;
  {
    py::gil_scoped_release release;
    options.Validate();
    const lyapcert::Dataset data = lyapcert::MakeDataset(series, load);
    const lyapcert::CertifyResult result = lyapcert::Certify(data, options);
    // Columns are not recorded: a certificate from arrays names none (a
    // `lyapcert verify` of it on a CSV file needs its column flags).
    json = lyapcert::CertificateJson(result, data, options, nullptr, &load);
    brief = lyapcert::CertifySummary(result, data, false);
    full = lyapcert::CertifySummary(result, data, true);
    WriteReport(report, json, data);
    if (!json_path.empty()) lyapcert::WriteFileAtomically(json_path, json);
  }
  py::dict out;
  out["json"] = json;
  out["summary"] = brief;
  out["full_summary"] = full;
  return out;
}

// verify(json, label, series, load, thresholds, outputs): Reverify as the CLI's
// `verify` (and, with outputs, `report`: the page shows this verdict).
py::dict VerifyArrays(const std::string& json, const std::string& label, const py::dict& series_in,
                      const py::dict& load_in, const py::dict& thresholds_in,
                      const py::dict& outputs_in) {
  const lyapcert::RawSeries series = SeriesFrom(series_in);
  const lyapcert::LoadOptions load = LoadFrom(load_in);
  const lyapcert::VerifyOptions thresholds = ThresholdsFrom(thresholds_in);
  ReportRequest report = ReportFrom(outputs_in);
  const lyapcert::StoredCertificate cert = lyapcert::ParseCertificate(json, label);
  std::optional<lyapcert::Dataset> data;
  std::optional<lyapcert::Reverification> r;
  {
    py::gil_scoped_release release;
    data = lyapcert::MakeDataset(series, load);
    r = lyapcert::Reverify(cert, *data, thresholds);
    if (!report.report.empty() || !report.plots.empty()) {
      report.options.verification = *r;
      WriteReport(report, cert.json, *data);
    }
  }
  return VerificationDict(cert, *data, *r, label);
}

// Validates a certificate document (schema, digest, Q, dimensions) as
// ReadCertificate does; the Python layer reads the fields itself.
void CheckCertificate(const std::string& json, const std::string& label) {
  (void)lyapcert::ParseCertificate(json, label);
}

std::string CertificateSummary(const std::string& json, const std::string& label) {
  return lyapcert::CertificateFileSummary(lyapcert::ParseCertificate(json, label), label);
}

}  // namespace

PYBIND11_MODULE(_lyapcert, m) {
  m.doc() = "lyapcert's C++ library (use the `lyapcert` package, not this module)";
  m.attr("__version__") = std::string(lyapcert::kVersion);
  py::register_exception<lyapcert::InputError>(m, "InputError", PyExc_ValueError);
  m.def("certify", &CertifyArrays, py::arg("series"), py::arg("load"), py::arg("options"),
        py::arg("outputs"));
  m.def("verify", &VerifyArrays, py::arg("json"), py::arg("label"), py::arg("series"),
        py::arg("load"), py::arg("thresholds"), py::arg("outputs"));
  m.def("check_certificate", &CheckCertificate, py::arg("json"), py::arg("label"));
  m.def("certificate_summary", &CertificateSummary, py::arg("json"), py::arg("label"));
  // The CLI validates the options before it reads the data; so does certify().
  m.def(
      "check_options", [](const py::dict& options) { CertifyFrom(options).Validate(); },
      py::arg("options"));
}
