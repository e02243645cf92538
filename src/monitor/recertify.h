// Re-certification of one window, warm-started from the last certificate.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "lyapcert/certify.h"
#include "lyapcert/dataset.h"
#include "lyapcert/monitor.h"

namespace lyapcert::monitor {

/// Keeps the last certified Q. On a new window it first re-verifies that Q
/// (cheap: a few passes over the samples); only when it no longer certifies
/// (or every `relearn_every` evaluations) does it learn afresh with Certify.
/// Either way the verdict is the verifier's.
class Recertifier {
 public:
  Recertifier(CertifyOptions options, int relearn_every);

  /// Fills every field of the evaluation but t, latency_ms, window_full and
  /// malformed_rows. Throws InputError only for bad options.
  [[nodiscard]] MonitorEvaluation Evaluate(const Dataset& data);

  /// The last evaluation as a certify result (for the certificate file).
  [[nodiscard]] const std::optional<CertifyResult>& last_result() const { return last_; }
  [[nodiscard]] const CertifyOptions& options() const { return options_; }
  /// Forgets the warm start (e.g. after the column layout changed).
  void Reset();

 private:
  [[nodiscard]] std::optional<CertifyResult> TryWarm(const Dataset& data);

  CertifyOptions options_;
  int relearn_every_;
  int since_learning_ = 0;
  Eigen::MatrixXd q_;  // last certified Q, physical units
  double lambda_ = 0;  // rate it was stated at
  std::optional<CertifyResult> last_;
};

/// Fills the evaluation's certificate fields from a certify result.
void FillEvaluation(const CertifyResult& result, MonitorEvaluation* evaluation);

}  // namespace lyapcert::monitor
