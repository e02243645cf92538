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
/// While learning keeps failing (an unstable loop), learning is retried
/// after 1, 3, 7, 7, ... evaluations, and the last learned Q is re-verified
/// in between. A window that fails only because of its newest seconds (a fresh
/// excursion that has not decayed yet) is judged without them: at least
/// `guard_seconds`, at least 1/λ of the certificate tried. Either way the
/// verdict is the verifier's, on the data it names (judged_until).
class Recertifier {
 public:
  Recertifier(CertifyOptions options, int relearn_every, double guard_seconds);

  /// Builds the window's dataset (MakeDataset) and judges it. Fills every
  /// field of the evaluation but t, latency_ms, window_full and
  /// malformed_rows. Throws InputError if the window is not usable.
  [[nodiscard]] MonitorEvaluation Evaluate(const RawSeries& series, const LoadOptions& load);
  /// The data the last verdict rests on (the guarded window if it was used).
  [[nodiscard]] const std::optional<Dataset>& dataset() const { return dataset_; }
  /// The whole last window (differs from dataset() when guarded).
  [[nodiscard]] const Dataset& window_dataset() const {
    return window_dataset_ ? *window_dataset_ : *dataset_;
  }

  /// The last evaluation as a certify result (for the certificate file).
  [[nodiscard]] const std::optional<CertifyResult>& last_result() const { return last_; }
  [[nodiscard]] const CertifyOptions& options() const { return options_; }
  /// Forgets the warm start (e.g. after the column layout changed).
  void Reset();

 private:
  // The verified result for `q` on the data (nothing if it does not
  // certify and `certified_only`, or if q does not fit the data).
  [[nodiscard]] std::optional<CertifyResult> TryQ(const Dataset& data, const Eigen::MatrixXd& q,
                                                  double lambda_hint, bool certified_only) const;
  [[nodiscard]] double GuardSeconds(double lambda) const;

  CertifyOptions options_;
  int relearn_every_;
  double guard_seconds_;
  double smooth_seconds_ = 0;  // differentiator window chosen when last learning
  Eigen::MatrixXd failed_q_;   // last learned Q that did not certify
  double failed_lambda_ = 0;
  int backoff_ = 0;    // evaluations to skip learning after a failure
  int cold_wait_ = 0;  // of which still to go
  int since_learning_ = 0;
  Eigen::MatrixXd q_;  // last certified Q, physical units
  double lambda_ = 0;  // rate it was stated at
  std::optional<CertifyResult> last_;
  std::optional<Dataset> dataset_;
  std::optional<Dataset> window_dataset_;
};

/// The rows with time ≤ `until`.
[[nodiscard]] RawSeries HeadSeries(const RawSeries& series, double until);

/// Fills the evaluation's certificate fields from a certify result.
void FillEvaluation(const CertifyResult& result, MonitorEvaluation* evaluation);

}  // namespace lyapcert::monitor
