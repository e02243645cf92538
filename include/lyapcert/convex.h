// lyapcert — the exact convex learner: the best constant quadratic V.
//
// For a constant Q̃ in learning coordinates (scaling.h) every sample gives a
// constraint linear in Q̃:
//   c̃_i(Q̃) = 2ξ̃_iᵀQ̃ξ̃̇_i + λ̃ξ̃_iᵀQ̃ξ̃_i = ⟨M_i, Q̃⟩,  M_i = sym(ξ̃_i(2ξ̃̇_i + λ̃ξ̃_i)ᵀ),
// over the feasible set  F = {Q̃ : tr Q̃ = n, Q̃ ≽ δI},  δ = n/max_condition.
// The programme, its dual and what the witness proves are in docs/convex.md.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "lyapcert/scaling.h"

namespace lyapcert {

/// Outcome of a convex solve. Only kOptimal and kDegenerate carry a solution
/// the solver vouches for; the others still fill the best Q̃ found, if any.
enum class ConvexStatus {
  kNotRun,
  kOptimal,         ///< converged: upper and lower bound agree within the tolerance
  kDegenerate,      ///< solved, but the samples do not determine Q̃ (see message)
  kInfeasible,      ///< the solver reported primal infeasibility (should not happen)
  kInaccurate,      ///< the solver stopped short of the requested accuracy
  kIterationLimit,  ///< solver iterations or constraint-generation rounds exhausted
  kNumericalError   ///< the solver failed (no usable point)
};
[[nodiscard]] std::string_view to_string(ConvexStatus status);

/// What the convex learner minimises over Q̃ ∈ F.
enum class ConvexObjective {
  /// ε = max_i c̃_i(Q̃): the paper's criterion, every sample counts.
  kMax,
  /// CVaR_β(c̃) = min_t t + 1/(βN) Σ_i max(0, c̃_i − t) (Rockafellar–Uryasev):
  /// the mean of the worst β-share of the c̃_i, a convex bound on the
  /// (1−β)-quantile, i.e. on what a violation budget β forgives.
  kCvar,
  /// (1/N) Σ_i max(0, c̃_i + γ), γ = hinge_gamma: the neural learner's loss
  /// (docs/learner.md; its Q̃ = a·P/tr P + δI spans exactly F), so
  /// its optimum is the best that learner's optimiser could reach.
  kHinge
};

struct ConvexOptions {
  /// cond(Q̃) ≤ max_condition via Q̃ ≽ (n/max_condition)·I with tr Q̃ = n, as
  /// for the neural learner (trap 6). Must exceed n.
  double max_condition = 100;
  /// Relative optimality gap: the result is kOptimal when its objective
  /// exceeds the proven lower bound by at most tolerance·(1 + |objective|)
  /// (scaled units). DSDP is asked for a tenth of it; constraint generation
  /// adds samples exceeding the working-set optimum by more than half of it.
  double tolerance = 1e-7;
  /// Interior-point iterations per SDP solve.
  int max_iterations = 200;
  ConvexObjective objective = ConvexObjective::kMax;
  /// β of kCvar, the share of samples whose mean is minimised, in (0, 1].
  double cvar_beta = 0.05;
  /// γ of kHinge (scaled units), finite; the neural learner's default
  /// (NeuralOptions::gamma).
  double hinge_gamma = 1e-2;
  /// Solve on a working set of samples: for kMax the most violated samples
  /// join until none exceeds ε; for kCvar and kHinge the samples whose term
  /// can be positive (c̃_i above t, resp. −γ) join until no other one is.
  /// False: one DSDP solve with every sample in the programme (the
  /// reference the working set is checked against; slow for large N, and
  /// for kCvar/kHinge one variable per sample).
  bool constraint_generation = true;
  /// Most constraint-generation rounds (working-set solves).
  int max_rounds = 400;
};

/// A time span of the log that the dual witness weighs.
struct WitnessSpan {
  double begin = 0, end = 0;  ///< time stamps of the first and last sample
  double weight = 0;          ///< sum of the dual weights in the span
  Eigen::Index first = 0;     ///< first sample index
  Eigen::Index last = 0;      ///< last sample index (inclusive)
};

struct ConvexResult {
  ConvexStatus status = ConvexStatus::kNotRun;
  std::string message;
  Eigen::MatrixXd q_scaled;  ///< optimal Q̃ (tr Q̃ = n, Q̃ ≽ δI)
  /// max_i c̃_i(Q̃) over ALL samples at the returned Q̃ (scaled units), an
  /// upper bound on the optimum of kMax.
  double epsilon_scaled = 0;
  /// The objective at Q̃ over ALL samples: epsilon_scaled for kMax,
  /// CVaR_β(c̃) for kCvar, (1/N) Σ max(0, c̃_i + γ) for kHinge.
  double objective_scaled = 0;
  /// A proven lower bound on the optimal objective over F, recomputed from
  /// the multipliers w of the working set (any w with 0 ≤ w_i ≤ κ, and
  /// Σw_i = 1 for kMax/kCvar, gives min_F ⟨Σw_i M_i, Q̃⟩ + γΣw_i [kHinge]
  /// = δ·tr G + n(1−δ)·λ_min(G) + γΣw_i): objective_scaled − lower_bound is
  /// the remaining optimality gap.
  double lower_bound = 0;
  /// μ_i ≥ 0 per sample, Σμ_i = 1 (kMax only; empty otherwise): the dual
  /// solution. With G = Σμ_i M_i, every Q̃ ∈ F has
  ///   max_i c̃_i(Q̃) ≥ ⟨G, Q̃⟩ ≥ witness_bound = δ·tr G + n(1−δ)·λ_min(G).
  std::vector<double> dual_weights;
  /// δ·tr G + n(1−δ)·λ_min(G), recomputed from dual_weights; > 0 proves
  /// that no Q̃ ∈ F certifies V̇ + λV ≤ 0 on every sample.
  double witness_bound = 0;
  /// λ_min(G)/‖G‖₂. ≥ 0 (G ≽ 0) proves more: no positive semidefinite Q̃
  /// of any conditioning makes every c̃_i negative.
  double witness_min_eigenvalue = 0;
  /// Time spans holding the dual weight (filled by the overload with time).
  std::vector<WitnessSpan> witness;
  int iterations = 0;            ///< interior-point iterations, all solves
  int rounds = 0;                ///< SDP solves (constraint-generation rounds, cuts)
  Eigen::Index working_set = 0;  ///< samples (or cuts) in the last solve
};

/// min over Q̃ ∈ F of the chosen objective of c̃(Q̃) at rate λ̃ (scaled,
/// λ̃ = λ/rate_scale). Throws InputError on bad options, an empty or
/// non-finite dataset, mismatched sizes or a non-finite λ̃.
[[nodiscard]] ConvexResult SolveConvex(const ScaledData& data, double lambda_scaled,
                                       const ConvexOptions& options = {});

/// As above, and maps the dual weights to time spans of the log
/// (`time` has one stamp per sample), see WitnessSpans.
[[nodiscard]] ConvexResult SolveConvex(const ScaledData& data, const Eigen::VectorXd& time,
                                       double lambda_scaled, const ConvexOptions& options = {});

/// Consecutive samples whose weight exceeds relative_threshold × the
/// largest weight, merged into spans; a jump in time larger than max_gap
/// (time units; ≤ 0: no limit) starts a new span. Spans by decreasing weight.
[[nodiscard]] std::vector<WitnessSpan> WitnessSpans(const Eigen::VectorXd& time,
                                                    const std::vector<double>& weights,
                                                    double relative_threshold = 1e-3,
                                                    double max_gap = 0);

/// The best certifiable rate of a constant quadratic V on the data.
struct ConvexRate {
  ConvexStatus status = ConvexStatus::kNotRun;
  std::string message;
  /// λ̃* = max over Q̃ ∈ F of min_i (−V̇_i/V_i) (scaled; × rate_scale for
  /// 1/s): the largest λ̃ with min-max ε(λ̃) ≤ 0. Negative if no Q̃ ∈ F
  /// makes V decrease on every sample (then −λ̃* bounds the growth rate).
  double lambda_scaled = 0;
  Eigen::MatrixXd q_scaled;  ///< the Q̃ attaining it
  int steps = 0;             ///< Dinkelbach steps (SDP solves at fixed λ̃)
};

/// λ̃* by Dinkelbach's method for generalised fractional programmes: solve
/// min-max ε at λ̃_k, then λ̃_{k+1} = min_i (−V̇_i/V_i) at that Q̃ (samples
/// with ξ̃_i = 0 carry no information and are skipped). Uses options'
/// max_condition, tolerance, max_iterations, constraint_generation.
[[nodiscard]] ConvexRate SolveConvexRate(const ScaledData& data, const ConvexOptions& options = {});

/// SolveConvexRate(data, options).lambda_scaled.
[[nodiscard]] double ConvexLambdaMax(const ScaledData& data, const ConvexOptions& options = {});

}  // namespace lyapcert
