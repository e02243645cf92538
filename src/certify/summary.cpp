// The texts `lyapcert certify` and `lyapcert verify` print, and the Python
// package's summary() returns: written once, here.
#include <sstream>
#include <string>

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

}  // namespace lyapcert
