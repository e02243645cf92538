// lyapcert — the main entry point: learn a Q, verify it, give a verdict.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lyapcert/convex.h"
#include "lyapcert/dataset.h"
#include "lyapcert/input_model.h"
#include "lyapcert/learn.h"
#include "lyapcert/verdict.h"
#include "lyapcert/verify.h"

namespace lyapcert {

enum class Method { kNeural, kPaper, kConvex };
[[nodiscard]] std::string_view to_string(Method method);
/// Inverse of to_string ("neural", "paper", "convex"); throws InputError.
[[nodiscard]] Method MethodFromString(std::string_view name);

struct CertifyOptions {
  Method method = Method::kNeural;
  /// Decay rate λ in 1/(time unit). Unset: the verdict does not depend on a
  /// guess; λ is chosen from the data (docs/verdict.md) and λ_max reported.
  std::optional<double> lambda;
  NeuralOptions neural;
  PaperOptions paper;
  ConvexOptions convex;
  /// Solve the convex programme beside the learner and report the gap. Skipped
  /// (with a note) above `cross_check_max_work` = samples × n² (≈ 1.25·10⁶ samples at n = 2,
  /// 3·10⁵ at n = 4, 3.5·10⁴ at n = 12; the n = 12
  /// programme on 10⁶ samples takes minutes).
  bool cross_check = true;
  double cross_check_max_work = 5e6;
  VerifyOptions verify;
  std::uint64_t seed = 1;
  int threads = 0;  ///< 0 = all cores
  ProgressFn progress;

  /// Throws InputError naming the offending field and value.
  void Validate() const;
};

/// The learner's options as a user states them — the CLI's flags, the Python
/// package's keywords: unset means the method's own default. Options() lays
/// them out as CertifyOptions (gamma, epochs, ... go to the chosen method),
/// so the CLI and the Python package map them in one place.
struct CertifySettings {
  std::string method = "neural";  ///< neural, paper or convex
  std::optional<double> lambda;
  std::optional<double> gamma;
  std::optional<int> epochs;
  std::optional<int> restarts;
  std::optional<double> learning_rate;
  std::vector<int> hidden;         ///< empty: the method's default
  std::string optimizer = "adam";  ///< neural: adam or gd
  std::uint64_t seed = 1;
  int threads = 0;
  double violation_budget = VerifyOptions{}.violation_budget;
  double confidence = VerifyOptions{}.confidence;
  bool no_cross_check = false;

  /// Throws InputError on an unknown method or optimizer.
  [[nodiscard]] CertifyOptions Options() const;
};

/// The exact convex optimum beside the learned certificate (docs/convex.md).
struct ConvexCrossCheck {
  ConvexStatus status = ConvexStatus::kNotRun;
  std::string message;
  /// min over constant Q̃ (tr Q̃ = n, cond ≤ max_condition) of max_i c̃_i, at
  /// the training rate, in scaled units (c̃ = c / rate_scale).
  double epsilon_scaled = 0;
  /// The learned Q's max_i c̃_i (normalised to tr Q̃ = n) minus the optimum:
  /// ≥ 0 up to solver tolerance; 0 means the learner found the optimum.
  double gap_scaled = 0;
  Eigen::MatrixXd q;      ///< the optimal Q, physical units
  double lambda_max = 0;  ///< the verifier's best rate for the optimal Q (1/s)
  /// The neural learner's loss (mean hinge, its γ) at the optimal Q̃.
  double hinge_loss = 0;
  /// Neural method only (else kNotRun): the exact minimum over the same Q̃
  /// set of the learner's own loss (1/N) Σ max(0, c̃_i + γ) at the training
  /// rate (SolveConvex, kHinge), and the lowest loss any restart reached:
  /// how far the network's optimiser stopped from the best it could reach.
  ConvexStatus hinge_status = ConvexStatus::kNotRun;
  double hinge_optimum = 0;
  double hinge_learned = 0;
  /// Largest λ with V̇ ≤ −λV on every sample for some constant Q (1/s,
  /// Dinkelbach); negative when no constant Q decreases on every sample.
  double lambda_strict = 0;
  /// When the optimum is > 0 (no quadratic V decreases at that rate on every
  /// sample): the dual witness, the spans of the log that rule it out.
  std::vector<WitnessSpan> witness;
  double witness_bound = 0;  ///< > 0 proves infeasibility (docs/convex.md)
};

struct CertifyTimings {
  double learn_seconds = 0;
  double verify_seconds = 0;
  double total_seconds = 0;
  int threads = 1;
};

struct CertifyResult {
  Verdict verdict = Verdict::kNotRun;
  Method method = Method::kNeural;
  double lambda = 0;  ///< rate the certificate is stated at
  Eigen::MatrixXd q;  ///< physical units
  Eigen::MatrixXd l;  ///< Cholesky factor of q (lower)
  Verification verification;
  VerifyOptions verify_options;  ///< the thresholds the verdict was reached with
  /// The input model: B (n x p) identified from the data, G = Q·B enters the
  /// condition V̇ ≤ −λ(V − v) + 2ξᵀGw. p = 0 without input.
  InputModel input;
  LearnResult learning;  ///< runs of the learner (empty for convex)
  int best_run = -1;
  ScaledData scaling;       ///< coordinates used for learning (xi arrays cleared)
  double lambda_train = 0;  ///< rate the learner trained at (1/s)
  ConvexCrossCheck convex;  ///< status kNotRun when skipped
  CertifyTimings timings;
  std::vector<std::string> notes;  ///< caveats worth showing the user

  /// A few lines: verdict, V, λ, ε, bounds, violations, confidence.
  [[nodiscard]] std::string BriefReport() const;
  /// Everything, including per-axis evidence and the worst violations.
  [[nodiscard]] std::string FullReport() const;
};

/// Learns and verifies a certificate on the data. Throws InputError on bad
/// options or data too small to learn from.
[[nodiscard]] CertifyResult Certify(const Dataset& data, const CertifyOptions& options = {});

/// What `lyapcert certify` prints (and the Python package's summary()): a
/// line naming this lyapcert's version and the data (source, samples, axes,
/// bad rows skipped, state samples dropped before the first reference), then
/// BriefReport(), or FullReport() if `full`.
[[nodiscard]] std::string CertifySummary(const CertifyResult& result, const Dataset& data,
                                         bool full = false);

/// "V = 1.2 e² + 0.3 e·ė + ..." with the axis names, physical units.
[[nodiscard]] std::string FormatQuadratic(const Eigen::MatrixXd& q,
                                          const std::vector<std::string>& axes);

}  // namespace lyapcert
