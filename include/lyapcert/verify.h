// lyapcert — the verifier: everything the verdict rests on, computed from a
// given (Q, λ) and the data alone. The rule is documented in docs/verdict.md.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "lyapcert/dataset.h"
#include "lyapcert/verdict.h"

namespace lyapcert {

/// Parameters of the verdict rule (docs/verdict.md gives the reasons).
struct VerifyOptions {
  /// Largest share of samples outside the claimed set {V ≤ level} allowed to
  /// violate V̇ + λV ≤ λ·level.
  double violation_budget = 0.05;
  /// Confidence of the stated upper bound on the violation rate.
  double confidence = 0.95;
  /// Certified only if, on every axis, ultimate bound ≤ this × largest |e| seen.
  double max_bound_ratio = 0.5;
  /// Certified only if cond(Q) in scaled coordinates is at most this.
  double max_condition = 1e3;
  /// An axis whose largest |e| is below this many noise standard deviations
  /// never left its noise floor: the log is inconclusive on it.
  double min_signal_to_noise = 8.0;
  /// Fewest effective (decorrelated) samples outside the claimed set: one
  /// smoothing window counts once, so a few transients suffice.
  double min_effective_samples = 4.0;
  /// How many worst violations to list.
  int worst_count = 10;
  /// Also search the best certifiable rate λ_max (≈ 20 verdicts by bisection);
  /// false leaves Verification::lambda_max at 0 (callers that know it already).
  bool compute_rate = true;
};

/// A sample outside the claimed set where the decrease condition fails.
struct Violation {
  Eigen::Index sample = 0;
  double time = 0;
  double V = 0;       ///< V(ξ_i)
  double excess = 0;  ///< (V̇ + λV − ε) at the sample, > 0
};

/// Per-axis evidence.
struct AxisEvidence {
  std::string name;
  double ultimate_bound = 0;   ///< sqrt(level·(Q⁻¹)_kk), user's units
  double max_abs_error = 0;    ///< largest |e_k| in the log
  double bound_ratio = 0;      ///< ultimate_bound / max_abs_error
  double noise_std = 0;        ///< Dataset::noise_std
  double signal_to_noise = 0;  ///< max_abs_error / noise_std
  Verdict verdict = Verdict::kNotRun;
};

/// The verifier's findings for one (Q, λ).
struct Verification {
  double lambda = 0;       ///< 1/(time unit)
  double epsilon_max = 0;  ///< max_i (V̇ + λV)_i, the paper's ε over all samples
  double epsilon_q50 = 0, epsilon_q90 = 0, epsilon_q99 = 0;  ///< quantiles of V̇ + λV
  /// The claimed set {V ≤ level}: outside it V̇ + λV ≤ epsilon holds on all
  /// but the counted violations; epsilon = λ·level, and V(t) − level decays
  /// like e^{−λt} while V > level.
  double level = 0;
  double epsilon = 0;
  double v_max = 0;  ///< largest V in the log
  Eigen::Index samples = 0;
  Eigen::Index samples_outside = 0;  ///< samples with V > level
  Eigen::Index violations = 0;
  double violation_rate = 0;        ///< violations / samples_outside
  double violation_rate_upper = 1;  ///< Clopper–Pearson bound at `confidence`
  double confidence = 0.95;
  double effective_samples = 0;  ///< samples_outside / correlation length
  double condition_scaled = 0;   ///< cond(Q) in unit-RMS coordinates
  double lambda_max = 0;         ///< best rate this Q certifies (0 if none)
  std::vector<Violation> worst;
  std::vector<AxisEvidence> axes;
  Verdict verdict = Verdict::kNotRun;
  std::string reason;  ///< one sentence: why this verdict
};

/// V_i and c_i = V̇_i + λV_i for every sample (N x 2: V, c). Vectorised.
[[nodiscard]] Eigen::MatrixXd EvaluateCertificate(const Dataset& data, const Eigen::MatrixXd& q,
                                                  double lambda);

/// Verifies Q (physical units, symmetric positive definite) at decay rate
/// λ ≥ 0 on the data. Throws InputError if Q has the wrong size or is not
/// positive definite.
[[nodiscard]] Verification Verify(const Dataset& data, const Eigen::MatrixXd& q, double lambda,
                                  const VerifyOptions& options = {});

/// The largest λ at which Verify(data, q, λ) certifies, 0 if none
/// (bisection; the claimed level is non-decreasing in λ).
[[nodiscard]] double CertifiableRate(const Dataset& data, const Eigen::MatrixXd& q,
                                     const VerifyOptions& options = {});

}  // namespace lyapcert
