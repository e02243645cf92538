// lyapcert — the verifier: everything the verdict rests on, computed from a
// given (Q, λ) and the data alone. The rule is documented in docs/verdict.md.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "lyapcert/dataset.h"
#include "lyapcert/input_model.h"
#include "lyapcert/verdict.h"

namespace lyapcert {

/// Parameters of the verdict rule (docs/verdict.md gives the reasons).
struct VerifyOptions {
  /// Largest share of (effective) samples outside the claimed set {V ≤ level}
  /// allowed to violate V̇ + λV ≤ λ·level + 2ξᵀGw.
  double violation_budget = 0.05;
  /// Confidence of the stated upper bound on the violation rate.
  double confidence = 0.95;
  /// The certifying limit: certified only if the upper confidence bound on the
  /// violation rate outside the claimed set is at most this.
  double max_violation_bound = 0.25;
  /// Contraction is shown when, on every excited axis, the ultimate bound is at
  /// most this × the largest |e| seen (the claimed set is smaller than what the
  /// log visited).
  double max_bound_ratio = 0.8;
  /// Certified only if cond(Q) in scaled coordinates is at most this.
  double max_condition = 1e3;
  /// An axis whose largest |e| is below this many noise standard deviations
  /// never left its noise floor: the log is inconclusive on it.
  double min_signal_to_noise = 8.0;
  /// The claimed set always contains the noise ellipse of this many noise
  /// standard deviations: no bound below what the sensor resolves.
  double floor_sigmas = 3.0;
  /// A sample at least this many noise standard deviations out (in the metric
  /// of V) is a clean observation: its decrease is decided by the signal, and
  /// it counts as one independent sample whatever the smoothing window.
  double clean_sigmas = 10.0;
  /// Growth by this factor in V (2× in the error) that no input explains and
  /// the log never recovers from is decisive evidence against contraction.
  double growth_factor = 4.0;
  /// How many worst violations to list.
  int worst_count = 10;
  /// Also search the best certifiable rate λ_max (≈ 20 verdicts by bisection);
  /// false leaves Verification::lambda_max at 0 (callers that know it already).
  bool compute_rate = true;
};

/// Growth of V into its largest value, and what the log did afterwards.
struct GrowthEvidence {
  std::string axis;       ///< the axis whose own part of V shows it (empty: V as a whole)
  double peak_time = 0;   ///< when V reached its largest value
  double start_time = 0;  ///< the lowest V before it (same segment)
  double factor = 1;  ///< growth of the error (√V) from start to peak not explained by the input
  double explained = 0;    ///< share of the growth of ln V the input explains, in [0, 1]
  bool recovered = false;  ///< V later fell to peak / growth_factor
  bool decisive = false;   ///< unexplained, unrecovered growth by ≥ growth_factor in V
  /// Over the last half of the log V never came within peak / growth_factor²
  /// of zero: an orbit that does not shrink.
  bool orbit = false;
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
  double effective_samples = 0;  ///< independent samples outside the claimed set
  double effective_violations = 0;
  Eigen::Index clean_samples = 0;  ///< samples outside at ≥ clean_sigmas (count as one each)
  /// Integrated autocorrelation time of the normalised decrease V̇/V (samples):
  /// how many consecutive noisy samples make one independent observation.
  double correlation_samples = 1;
  /// The noise ellipse {V ≤ noise_level} the claimed set always contains.
  double noise_level = 0;
  /// The rate at which large errors decay under this Q: no more than the
  /// level-based rate, and no more than the observed pure rate −V̇/V on the
  /// samples far above the level (docs/verdict.md, "which λ").
  double lambda_level = 0;  ///< largest λ the level rule certifies
  /// Share of the growth of V (∫ max(0, V̇) outside the set) the input explains.
  double input_explained_share = 0;
  GrowthEvidence growth;
  /// Damping ratio (Re/|λ|) of the slowest mode of the linear model fitted to
  /// ξ̇ − Bw, when no contraction was shown (else 0): orbit evidence.
  double undamped_mode = 0;
  double condition_scaled = 0;  ///< cond(Q) in unit-RMS coordinates
  double lambda_max = 0;        ///< best rate this Q certifies (0 if none)
  std::vector<Violation> worst;
  std::vector<AxisEvidence> axes;
  Verdict verdict = Verdict::kNotRun;
  std::string reason;  ///< one sentence: why this verdict
};

/// V_i, c_i = V̇_i + λV_i − 2ξᵢᵀG wᵢ and V̇_i − 2ξᵢᵀG wᵢ for every sample (N x 3),
/// G = Q·gain (gain: n x p input gain B, empty without input). Vectorised.
[[nodiscard]] Eigen::MatrixXd EvaluateCertificate(const Dataset& data, const Eigen::MatrixXd& q,
                                                  double lambda,
                                                  const Eigen::MatrixXd& input_gain = {});

/// The largest level a sample with (V, V̇ − 2ξᵀGw) violates at rate λ: it is a
/// violation of a certificate with level v exactly when this exceeds v (the
/// one rule the verifier and the report's plots share).
[[nodiscard]] double DecreaseThreshold(double v, double vdot, double lambda);

/// Verifies Q (physical units, symmetric positive definite) at decay rate
/// λ ≥ 0 on the data, with the input entering through G = Q·input_gain (n x p,
/// p = data.input.cols(); empty: no input). Throws InputError if Q or the
/// gain has the wrong size or Q is not positive definite.
[[nodiscard]] Verification Verify(const Dataset& data, const Eigen::MatrixXd& q, double lambda,
                                  const VerifyOptions& options = {},
                                  const Eigen::MatrixXd& input_gain = {});

/// The reported rate of Verify (Verification::lambda_max), 0 if none.
[[nodiscard]] double CertifiableRate(const Dataset& data, const Eigen::MatrixXd& q,
                                     const VerifyOptions& options = {},
                                     const Eigen::MatrixXd& input_gain = {});

/// Verifies many candidate Q on one log (the learner's restarts, the convex
/// cross-check's Q): what does not depend on Q — the free motion fitted to
/// the log, the derivative window, the largest errors — is computed once, at
/// construction (the input's part Bw is formed per block of samples with each
/// Q: no N x n buffer is kept). `data` must outlive the Verifier.
/// Verify and CertifiableRate above are one-shot uses of it.
class Verifier {
 public:
  /// Throws InputError if the gain has the wrong size or a non-finite entry.
  explicit Verifier(const Dataset& data, const Eigen::MatrixXd& input_gain = {});

  /// As Verify(data, q, lambda, options, input_gain).
  [[nodiscard]] Verification Verify(const Eigen::MatrixXd& q, double lambda,
                                    const VerifyOptions& options = {}) const;

  /// As CertifiableRate(data, q, options, input_gain). `hint`: a rate near
  /// the answer (another candidate's, the training rate), where the search's
  /// bracket starts. A good one saves most of the search; where the verdict
  /// is monotone in λ the answer is the same to the search's 1e-3 relative
  /// resolution.
  [[nodiscard]] double CertifiableRate(const Eigen::MatrixXd& q, const VerifyOptions& options = {},
                                       double hint = 0) const;

  /// Q-independent parts of the evaluation (internal; public for the
  /// verifier's own translation unit).
  struct Context {
    Eigen::MatrixXd gain;       ///< n x p: B (empty without input); B w is formed per block
    AutonomousFit autonomous;   ///< the best linear model of ξ̇ − Bw
    bool has_input = false;     ///< an input column with a non-zero gain
    double window_samples = 1;  ///< samples per derivative window (the widest axis's)
    /// Samples per derivative window of the narrowest axis: the rate's
    /// per-window averages span it (a wider span, over a fast axis's decay,
    /// is led by its fastest early part).
    double rate_window_samples = 1;
    Eigen::VectorXd max_abs_error;  ///< largest |e_k| per axis
    /// Per axis: a noise floor is known, or |e_k| reaches 3 of its smallest
    /// sample-to-sample changes (an upper bound of its quantum); growth is
    /// decisive only on such axes.
    std::vector<char> leaves_quanta;
    Eigen::MatrixXd unit_rms;  ///< diag(1/rms_j²) of ξ: the growth check's own form
    /// Cumulative time during which the reference moves (or moved within one
    /// derivative window): growth over a rise the reference mostly moves in
    /// is not decisive. Empty without reference-motion inputs.
    Eigen::VectorXd reference_moving_time;
  };

  /// The free motion fitted to the data (IdentifyAutonomous with this gain),
  /// computed once with the verifier.
  [[nodiscard]] const AutonomousFit& autonomous() const { return context_.autonomous; }

 private:
  const Dataset& data_;
  Context context_;
};

}  // namespace lyapcert

namespace lyapcert {

/// A certificate is stated at a rate large errors are seen to decay at: a
/// certified verdict at a λ above `v.lambda_max` (the decrease held there only
/// because the level or the violation budget bought rate, DESIGN.md trap 13)
/// becomes inconclusive, its reason saying which rate the log supports.
/// Verify applies it whenever it computes the rate; a caller that states the
/// certificate at a λ of its own after the rate search applies it itself.
void HoldToReportedRate(Verification* v);

/// The confidence statement of a verification, in words a safety assessor
/// can sign (or the words that say why it does not support a certificate).
[[nodiscard]] std::string ConfidenceStatement(const Verification& v, const VerifyOptions& options);

}  // namespace lyapcert
