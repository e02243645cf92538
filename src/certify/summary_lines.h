// The lines a certificate's summary shares wherever it is printed: after
// `certify` (CertifyResult::BriefReport) and from a certificate file alone
// (CertificateFileSummary). Written once (summary.cpp); the caller's stream
// sets the precision.
#pragma once

#include <cstdint>
#include <ostream>
#include <string_view>

namespace lyapcert::certify {

/// "  decay rate lambda = λ /s (best certifiable lambda_max = λ_max /s)".
void WriteRateLine(std::ostream& s, double lambda, double lambda_max);

/// "  outside V <= level: dV/dt + lambda V <= epsilon = ε (k of n samples
/// violate, p%)"; `violation_rate` is a share (0–1).
void WriteLevelLine(std::ostream& s, double level, double epsilon, std::int64_t violations,
                    std::int64_t samples_outside, double violation_rate);

/// "  ultimate bound: |axis| <= b (largest seen M, r%; verdict)"; `ratio` is b/M.
void WriteBoundLine(std::ostream& s, std::string_view axis, double bound, double max_abs_error,
                    double ratio, std::string_view verdict);

}  // namespace lyapcert::certify
