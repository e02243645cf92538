// lyapcert — re-checking a stored certificate on a log with the verifier's
// own thresholds (docs/certificate.md).
#pragma once

#include <string>
#include <vector>

#include "lyapcert/certificate.h"
#include "lyapcert/dataset.h"
#include "lyapcert/verify.h"

namespace lyapcert {

/// A stored certificate re-verified on a log. The verdict is the verifier's,
/// computed with `thresholds` (the verifier's defaults or its caller's
/// choice), never with the thresholds the certificate file records: a file
/// cannot relax the test it is put to. The recorded ones are kept to be shown
/// beside them.
struct Reverification {
  Verification verification;                  ///< Verify(data, Q, λ, thresholds, gain)
  Eigen::MatrixXd gain;                       ///< the stored B laid out for the data's inputs
  VerifyOptions thresholds;                   ///< what the verdict was computed with
  VerifyOptions issued;                       ///< what the certificate records (not used)
  Verdict issued_verdict = Verdict::kNotRun;  ///< what the certificate claims
  /// One sentence per threshold that differs between `issued` and
  /// `thresholds`, e.g. "violation budget: issued with 0.5, judged with 0.05
  /// (stricter here)". Empty when they agree.
  std::vector<std::string> threshold_differences;

  [[nodiscard]] bool holds() const { return verification.verdict == Verdict::kCertified; }
};

/// Throws InputError naming the field if a threshold is out of its range
/// (violation_budget in [0, 1), confidence in (0, 1), max_bound_ratio > 0,
/// max_condition > 1, min_signal_to_noise >= 0, max_violation_bound in (0, 1],
/// floor_sigmas >= 0, clean_sigmas > 0, growth_factor > 1).
void ValidateThresholds(const VerifyOptions& thresholds);

/// The sentences of Reverification::threshold_differences.
[[nodiscard]] std::vector<std::string> ThresholdDifferences(const VerifyOptions& issued,
                                                            const VerifyOptions& used);

/// Verifies the certificate's Q and λ on `data` with `thresholds`. Throws
/// InputError if the thresholds are invalid, the dimensions differ or Q is
/// not positive definite.
[[nodiscard]] Reverification Reverify(const StoredCertificate& certificate, const Dataset& data,
                                      const VerifyOptions& thresholds = {});

/// What `lyapcert verify` prints (and the Python Verification's summary()):
/// the verdict and why, the file's claim where it differs, λ and the level
/// on this data, each axis' ultimate bound, the thresholds used and each
/// difference from the issued ones, and whether `data` is the certificate's
/// input (same sha256). `certificate_name` names the certificate (its path).
[[nodiscard]] std::string VerifySummary(const StoredCertificate& certificate, const Dataset& data,
                                        const Reverification& reverification,
                                        const std::string& certificate_name);

/// What a certificate file says, read from the file alone (the Python
/// Certificate's summary() of a loaded file): its verdict and why, λ and
/// λ_max, the level, ε and its violations, the confidence statement and each
/// axis' ultimate bound. `source` names the file.
[[nodiscard]] std::string CertificateFileSummary(const StoredCertificate& certificate,
                                                 const std::string& source);

}  // namespace lyapcert
