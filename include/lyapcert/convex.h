// lyapcert — the exact convex learner: the best constant quadratic V.
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

#include "lyapcert/scaling.h"

namespace lyapcert {

/// Outcome of the convex solve.
enum class ConvexStatus { kNotRun, kOptimal, kInfeasible, kInaccurate, kIterationLimit, kNumericalError };
[[nodiscard]] std::string_view to_string(ConvexStatus status);

struct ConvexOptions {
  double max_condition = 100;   ///< cond(Q̃) ≤ this, as for the neural learner
  double tolerance = 1e-7;      ///< solver's relative gap
  int max_iterations = 200;
};

/// A time span of the log that the dual witness weighs.
struct WitnessSpan {
  double begin = 0, end = 0;  ///< time stamps
  double weight = 0;          ///< sum of the dual weights in the span
};

struct ConvexResult {
  ConvexStatus status = ConvexStatus::kNotRun;
  std::string message;
  Eigen::MatrixXd q_scaled;       ///< optimal Q̃ (tr Q̃ = n)
  double epsilon_scaled = 0;      ///< optimal max_i c̃_i (scaled units)
  std::vector<double> dual_weights;  ///< μ_i ≥ 0 per sample (witness), may be empty
  std::vector<WitnessSpan> witness;
  int iterations = 0;
};

/// min ε s.t. c̃_i(Q̃) ≤ ε ∀i, tr Q̃ = n, Q̃ ≽ (n/max_condition) I (DESIGN.md).
[[nodiscard]] ConvexResult SolveConvex(const ScaledData& data, double lambda_scaled,
                                       const ConvexOptions& options = {});

}  // namespace lyapcert
