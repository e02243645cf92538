// The texts `lyapcert certify` and `lyapcert verify` print, and the Python
// package's summary() returns: written once, here.
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>

#include "certify/json_read.h"
#include "certify/summary_lines.h"
#include "lyapcert/certificate.h"
#include "lyapcert/certify.h"
#include "lyapcert/reverify.h"
#include "lyapcert/version.h"

namespace lyapcert {
namespace {

std::string ThresholdsText(const VerifyOptions& t) {
  std::ostringstream s;
  s << "violation budget " << t.violation_budget << ", confidence " << t.confidence
    << ", max bound ratio " << t.max_bound_ratio << ", max condition " << t.max_condition
    << ", min signal-to-noise " << t.min_signal_to_noise << ", certifying limit "
    << t.max_violation_bound;
  return s.str();
}

}  // namespace

namespace certify {

void WriteRateLine(std::ostream& s, double lambda, double lambda_max) {
  s << "  decay rate lambda = " << lambda << " /s (best certifiable lambda_max = " << lambda_max
    << " /s)\n";
}

void WriteLevelLine(std::ostream& s, double level, double epsilon, std::int64_t violations,
                    std::int64_t samples_outside, double violation_rate) {
  s << "  outside V <= " << level << ": dV/dt + lambda V <= epsilon = " << epsilon << " ("
    << violations << " of " << samples_outside << " samples violate, " << 100 * violation_rate
    << "%)\n";
}

void WriteBoundLine(std::ostream& s, std::string_view axis, double bound, double max_abs_error,
                    double ratio, std::string_view verdict) {
  s << "  ultimate bound: |" << axis << "| <= " << bound << " (largest seen " << max_abs_error
    << ", " << 100 * ratio << "%; " << verdict << ")\n";
}

}  // namespace certify

std::string CertifySummary(const CertifyResult& result, const Dataset& data, bool full) {
  std::ostringstream s;
  s << "lyapcert " << kVersion << " — " << data.source << ": " << data.samples() << " samples, "
    << data.axis_count() << " axis" << (data.axis_count() == 1 ? "" : "es");
  if (data.rows_skipped > 0) s << ", " << data.rows_skipped << " bad rows skipped";
  if (data.samples_before_reference > 0) {
    s << ", " << data.samples_before_reference
      << " state samples before the first reference/input sample dropped";
  }
  if (data.samples_dropped_at_jumps > 0) {
    s << ", " << data.samples_dropped_at_jumps
      << " samples within one smoothing window of a step at the log's edge dropped";
  }
  s << "\n" << (full ? result.FullReport() : result.BriefReport());
  return s.str();
}

std::string VerifySummary(const StoredCertificate& certificate, const Dataset& data,
                          const Reverification& r, const std::string& certificate_name) {
  const Verification& v = r.verification;
  std::ostringstream s;
  s << "lyapcert " << kVersion << " — verify " << certificate_name << " on " << data.source << " ("
    << data.samples() << " samples)\n";
  s << "certificate " << (r.holds() ? "holds" : "does not hold") << ": " << to_string(v.verdict)
    << "\n  why: " << v.reason << "\n";
  if (r.issued_verdict != v.verdict) {
    s << "  the certificate file claims: " << to_string(r.issued_verdict)
      << " (not used: the verdict above is this verifier's)\n";
  }
  s << "  lambda = " << certificate.lambda << " /s, level on this data " << v.level
    << " (certificate " << certificate.level << "), violations " << v.violations << " of "
    << v.samples_outside << "\n";
  for (const auto& a : v.axes) {
    s << "  ultimate bound: |" << a.name << "| <= " << a.ultimate_bound << " (largest seen "
      << a.max_abs_error << ")\n";
  }
  s << "  judged with this verifier's thresholds: " << ThresholdsText(r.thresholds) << "\n";
  if (r.threshold_differences.empty()) {
    s << "  the certificate was issued with the same thresholds\n";
  } else {
    s << "  the certificate was issued with other thresholds (not used):\n";
    for (const auto& d : r.threshold_differences) s << "    " << d << "\n";
  }
  if (!certificate.input_sha256.empty() && certificate.input_sha256 == data.input_sha256) {
    s << "  same input as the certificate (sha256 matches)\n";
  }
  return s.str();
}

std::string CertificateFileSummary(const StoredCertificate& certificate,
                                   const std::string& source) {
  const nlohmann::json doc = certify::ParseLocated(certificate.json, source);
  // A non-finite figure is written as null (docs/certificate.md).
  const auto number = [](const nlohmann::json& j) {
    return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
  };
  const auto field = [&](const char* key) {
    return doc.contains(key) ? number(doc[key]) : std::numeric_limits<double>::quiet_NaN();
  };
  const auto text = [](const nlohmann::json& j, const char* key) {
    return j.contains(key) && j[key].is_string() ? j[key].get<std::string>() : std::string();
  };
  std::ostringstream s;
  s.precision(4);
  s << "lyapcert certificate " << source << " (lyapcert "
    << (certificate.version.empty() ? "?" : certificate.version) << ")\n"
    << "verdict: " << to_string(certificate.verdict) << "\n"
    << "  why: " << text(doc, "reason") << "\n";
  certify::WriteRateLine(s, certificate.lambda, field("lambda_max"));
  const nlohmann::json violations = doc.value("violations", nlohmann::json::object());
  certify::WriteLevelLine(
      s, certificate.level, certificate.epsilon, violations.value("count", std::int64_t{0}),
      violations.value("samples_outside", std::int64_t{0}), field("violation_rate"));
  const nlohmann::json confidence = doc.value("confidence", nlohmann::json::object());
  if (const std::string statement = text(confidence, "statement"); !statement.empty()) {
    s << "  confidence: " << statement << "\n";
  }
  for (const nlohmann::json& b : doc.value("ultimate_bound", nlohmann::json::array())) {
    certify::WriteBoundLine(s, text(b, "axis"), number(b.value("bound", nlohmann::json())),
                            number(b.value("max_abs_error", nlohmann::json())),
                            number(b.value("ratio", nlohmann::json())), text(b, "verdict"));
  }
  return s.str();
}

}  // namespace lyapcert
