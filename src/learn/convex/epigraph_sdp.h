// lyapcert — internal: the small SDPs of the convex learner, solved by DSDP
// (SolveEpigraph, SolveCvarExact) and by our interior point (SolveInteriorPoint).
//
// A constraint row is a packed symmetric matrix a (length n(n+1)/2):
// a = (M_11..M_nn, 2M_12, 2M_13, .., 2M_(n-1)n), so ⟨M, Q⟩ = a·q with
// q = (Q_11..Q_nn, Q_12, Q_13, ..). The feasible set is
// F = {Q : tr Q = n, Q ≽ δI}, parametrised as Q = δI + P(x), P ≽ 0, with
// P_nn eliminated by the trace (no equality constraint, so the solvers keep
// an interior).
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>

#include "lyapcert/convex.h"

namespace lyapcert::internal {

/// Index of Q_jk (j ≤ k) in the packed vector.
inline int PackedIndex(int n, int j, int k) {
  if (j == k) return j;
  if (j > k) std::swap(j, k);
  // Off-diagonals row by row after the n diagonal entries.
  return n + j * (2 * n - j - 1) / 2 + (k - j - 1);
}

/// Packed matrix back to a full symmetric one (inverse of Pack of Q, not of a row).
Eigen::MatrixXd UnpackSymmetric(const Eigen::VectorXd& q, int n);
/// q = (Q_jj; Q_jk, j < k).
Eigen::VectorXd PackSymmetric(const Eigen::MatrixXd& q);

struct SdpParams {
  int n = 0;
  double delta = 0;  ///< Q ≽ δI
  double tolerance = 1e-8;
  int max_iterations = 200;
  /// Optional start: a Q of F (moved into its interior here), for the
  /// epigraph; ε starts above every row at it (a dual-feasible DSDP start).
  const Eigen::MatrixXd* start = nullptr;
};

struct SdpSolution {
  ConvexStatus status = ConvexStatus::kNotRun;
  std::string message;
  Eigen::MatrixXd q;   ///< n x n
  double primal = 0;   ///< primal objective (upper bound on the working set)
  double dual = 0;     ///< dual objective (lower bound)
  Eigen::VectorXd mu;  ///< dual weight per row (epigraph) or per sample (cvar)
  double t = 0;        ///< CVaR threshold (cvar only)
  int iterations = 0;
};

/// min ε s.t. rows·q(Q) ≤ ε, Q ∈ F. rows: K x n(n+1)/2.
SdpSolution SolveEpigraph(const Eigen::MatrixXd& rows, const SdpParams& params);

/// min t + κ Σ_r max(0, rows_r·q(Q) − t), Q ∈ F, with one slack variable
/// per row (the exact Rockafellar–Uryasev LP, κ = 1/(βN); for small K only).
/// With fixed_t, t is a constant: min κ Σ_r max(0, rows_r·q(Q) − fixed_t),
/// the hinge loss with γ = −fixed_t.
SdpSolution SolveCvarExact(const Eigen::MatrixXd& rows, double kappa, const SdpParams& params,
                           const double* fixed_t = nullptr);

/// The programme of a working set of rows, by the project's own primal–dual
/// interior point (docs/convex.md "Interior point"):
///   kMax:   min ε                      s.t. rows_r·q(Q) ≤ ε
///   kCvar:  min t + κ Σ_r u_r          s.t. u_r ≥ rows_r·q(Q) − t, u_r ≥ 0
///   kHinge: min κ Σ_r u_r              s.t. u_r ≥ rows_r·q(Q) + γ, u_r ≥ 0
/// over Q ∈ F. The slacks u are eliminated from the Newton system, so one
/// iteration costs O(K·m²) (m = n(n+1)/2) whatever the objective.
/// solution.mu holds the multiplier of each row (Σ = 1 for kMax and kCvar,
/// each in [0, κ] for kCvar and kHinge), solution.primal the objective at
/// solution.q on the rows, solution.dual the dual objective.
SdpSolution SolveInteriorPoint(const Eigen::MatrixXd& rows, ConvexObjective objective, double kappa,
                               double gamma, const SdpParams& params);

/// OpenBLAS (behind DSDP's LAPACK calls) single-threaded for the guard's
/// lifetime; the caller's thread count is restored after. The setting is
/// process-wide: a solve running on another thread meanwhile may see it
/// restored early (slower, the same answer). No-op for another BLAS.
class ScopedSingleThreadedBlas {
 public:
  ScopedSingleThreadedBlas();
  ~ScopedSingleThreadedBlas();
  ScopedSingleThreadedBlas(const ScopedSingleThreadedBlas&) = delete;
  ScopedSingleThreadedBlas& operator=(const ScopedSingleThreadedBlas&) = delete;

 private:
  int previous_ = 0;  // 0: nothing to restore
};

}  // namespace lyapcert::internal
