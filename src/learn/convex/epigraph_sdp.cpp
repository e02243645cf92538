// lyapcert — internal: the small SDPs of the convex learner, solved by DSDP.
#include "learn/convex/epigraph_sdp.h"

extern "C" {
#include <dsdp/dsdp5.h>
}

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

namespace lyapcert::internal {
namespace {

// Row data in the variables y of DSDP: c = constant + Σ_k g_k y_k.
struct Parametrisation {
  int n = 0;
  int packed = 0;                // n(n+1)/2
  std::vector<int> param_index;  // packed index of each free variable of P
  double delta = 0;
  double trace_p = 0;  // tr P = n(1 − δ)

  explicit Parametrisation(const SdpParams& params)
      : n(params.n), packed(params.n * (params.n + 1) / 2), delta(params.delta) {
    trace_p = n - n * delta;
    for (int p = 0; p < packed; ++p) {
      if (p != n - 1) param_index.push_back(p);  // P_nn = T − Σ_{j<n} P_jj
    }
  }
  int free_count() const { return static_cast<int>(param_index.size()); }

  double Constant(const Eigen::Ref<const Eigen::RowVectorXd>& a) const {
    return delta * a.head(n).sum() + trace_p * a(n - 1);
  }
  double Coefficient(const Eigen::Ref<const Eigen::RowVectorXd>& a, int k) const {
    const int p = param_index[k];
    return p < n ? a(p) - a(n - 1) : a(p);
  }

  std::pair<int, int> OffDiagonal(int p) const {
    int rest = p - n;
    for (int j = 0; j < n; ++j) {
      const int in_row = n - 1 - j;
      if (rest < in_row) return {j, j + 1 + rest};
      rest -= in_row;
    }
    std::abort();  // invariant: p < packed
  }

  Eigen::MatrixXd Q(const double* y) const {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(packed);
    q.head(n).setConstant(delta);
    q(n - 1) += trace_p;
    for (int k = 0; k < free_count(); ++k) {
      const int p = param_index[k];
      q(p) += y[k];
      if (p < n) q(n - 1) -= y[k];
    }
    return UnpackSymmetric(q, n);
  }
};

// DSDP keeps pointers to the data: everything lives here until Destroy.
// DSDP's form: max bᵀy s.t. C − Σ_k A_k y_k ≽ 0 (one PSD block, one LP
// block); its primal min ⟨C, X⟩, ⟨A_k, X⟩ = b_k, X ≽ 0 gives the dual weights.
class DsdpProblem {
 public:
  DsdpProblem(const Parametrisation& param, int variables, int lp_rows)
      : param_(param), m_(variables), rows_(lp_rows) {
    DSDPCreate(m_, &dsdp_);
    DSDPCreateSDPCone(dsdp_, 1, &sdp_);
    SDPConeSetBlockSize(sdp_, 0, param.n);
    DSDPCreateLPCone(dsdp_, &lp_);
    psd_index_.resize(m_ + 1);
    psd_value_.resize(m_ + 1);
    // P(y) = T·E_nn + Σ_k y_k B_k ≽ 0, i.e. C = T·E_nn, A_k = −B_k (packed lower).
    const int n = param.n;
    const auto lower = [](int i, int j) { return i * (i + 1) / 2 + j; };
    psd_index_[0] = {lower(n - 1, n - 1)};
    psd_value_[0] = {param.trace_p};
    for (int k = 0; k < param.free_count(); ++k) {
      const int p = param.param_index[k];
      if (p < n) {
        psd_index_[k + 1] = {lower(p, p), lower(n - 1, n - 1)};
        psd_value_[k + 1] = {-1.0, 1.0};
      } else {
        const auto [j, l] = param.OffDiagonal(p);
        psd_index_[k + 1] = {lower(l, j)};
        psd_value_[k + 1] = {-1.0};
      }
    }
    for (int k = 0; k <= param.free_count(); ++k) {
      SDPConeSetASparseVecMat(sdp_, 0, k, n, 1.0, 0, psd_index_[k].data(), psd_value_[k].data(),
                              static_cast<int>(psd_index_[k].size()));
    }
  }
  ~DsdpProblem() { DSDPDestroy(dsdp_); }
  DsdpProblem(const DsdpProblem&) = delete;
  DsdpProblem& operator=(const DsdpProblem&) = delete;

  // LP block in compressed columns: column 0 is C, column k the A_k.
  void SetLp(std::vector<int> pointer, std::vector<int> index, std::vector<double> value) {
    lp_pointer_ = std::move(pointer);
    lp_index_ = std::move(index);
    lp_value_ = std::move(value);
    LPConeSetData(lp_, rows_, lp_pointer_.data(), lp_index_.data(), lp_value_.data());
  }

  void SetStart(const Eigen::VectorXd& y) {
    for (int k = 0; k < m_; ++k) DSDPSetY0(dsdp_, k + 1, y(k));
  }

  void Solve(const SdpParams& params, const Eigen::VectorXd& objective, SdpSolution& solution) {
    for (int k = 0; k < m_; ++k) {
      if (objective(k) != 0) DSDPSetDualObjective(dsdp_, k + 1, objective(k));
    }
    DSDPSetGapTolerance(dsdp_, params.tolerance);
    DSDPSetMaxIts(dsdp_, params.max_iterations);
    DSDPSetStandardMonitor(dsdp_, 0);
    int info = DSDPSetup(dsdp_);
    if (info == 0) info = DSDPSolve(dsdp_);
    if (info == 0) info = DSDPComputeX(dsdp_);
    DSDPTerminationReason reason = CONTINUE_ITERATING;
    DSDPSolutionType type = DSDP_PDUNKNOWN;
    DSDPStopReason(dsdp_, &reason);
    DSDPGetSolutionType(dsdp_, &type);
    DSDPGetIts(dsdp_, &solution.iterations);
    // DSDP maximises −(our objective).
    double primal = 0, dual = 0;
    DSDPGetPObjective(dsdp_, &primal);
    DSDPGetDObjective(dsdp_, &dual);
    solution.primal = -dual;
    solution.dual = -primal;
    y_.assign(m_, 0.0);
    DSDPGetY(dsdp_, y_.data(), m_);
    solution.q = param_.Q(y_.data());
    double* x = nullptr;
    int x_size = 0;
    LPConeGetXArray(lp_, &x, &x_size);
    solution.mu = x ? Eigen::Map<const Eigen::VectorXd>(x, x_size) : Eigen::VectorXd();
    Classify(info, reason, type, params, solution);
  }

  const std::vector<double>& y() const { return y_; }

 private:
  static void Classify(int info, DSDPTerminationReason reason, DSDPSolutionType type,
                       const SdpParams& params, SdpSolution& solution) {
    const bool finite = std::isfinite(solution.primal) && std::isfinite(solution.dual) &&
                        solution.q.allFinite() && solution.mu.allFinite();
    if (info == 0 && finite && reason == DSDP_CONVERGED && type == DSDP_PDFEASIBLE) {
      solution.status = ConvexStatus::kOptimal;
      return;
    }
    char buffer[256];
    std::snprintf(buffer, sizeof buffer,
                  "DSDP stopped (reason %d, solution type %d, error code %d) after %d "
                  "iterations (objective %.9g, bound %.9g)",
                  static_cast<int>(reason), static_cast<int>(type), info, solution.iterations,
                  solution.primal, solution.dual);
    solution.message = buffer;
    if (!finite || info != 0) {
      solution.status = ConvexStatus::kNumericalError;
    } else if (reason == DSDP_MAX_IT || solution.iterations >= params.max_iterations) {
      solution.status = ConvexStatus::kIterationLimit;
    } else if (type == DSDP_INFEASIBLE || type == DSDP_UNBOUNDED) {
      solution.status = ConvexStatus::kInfeasible;
    } else {
      // Short steps near the optimum are common; the caller checks the
      // certified gap and decides.
      solution.status = ConvexStatus::kInaccurate;
    }
  }

  const Parametrisation& param_;
  int m_ = 0;
  int rows_ = 0;
  DSDP dsdp_ = nullptr;
  SDPCone sdp_ = nullptr;
  LPCone lp_ = nullptr;
  std::vector<std::vector<int>> psd_index_;
  std::vector<std::vector<double>> psd_value_;
  std::vector<int> lp_pointer_, lp_index_;
  std::vector<double> lp_value_;
  std::vector<double> y_;
};

// Column-wise assembly of the LP block.
struct LpColumns {
  std::vector<int> pointer{0}, index;
  std::vector<double> value;
  void Add(int row, double v) {
    if (v == 0) return;
    index.push_back(row);
    value.push_back(v);
  }
  void Close() { pointer.push_back(static_cast<int>(index.size())); }
};

// Rows of very different magnitude (samples near and far from 0) are
// equilibrated: row r is multiplied by w_r = 1/max|entry|; its dual weight
// is then w_r·X_r.
Eigen::VectorXd RowScales(const Eigen::MatrixXd& rows, const Parametrisation& param) {
  Eigen::VectorXd w(rows.rows());
  for (Eigen::Index r = 0; r < rows.rows(); ++r) {
    double largest = std::abs(param.Constant(rows.row(r)));
    for (int k = 0; k < param.free_count(); ++k) {
      largest = std::max(largest, std::abs(param.Coefficient(rows.row(r), k)));
    }
    w(r) = largest > 0 ? 1 / largest : 1.0;
  }
  return w;
}

}  // namespace

Eigen::MatrixXd UnpackSymmetric(const Eigen::VectorXd& q, int n) {
  Eigen::MatrixXd m(n, n);
  for (int j = 0; j < n; ++j) {
    for (int k = j; k < n; ++k) m(j, k) = m(k, j) = q(PackedIndex(n, j, k));
  }
  return m;
}

Eigen::VectorXd PackSymmetric(const Eigen::MatrixXd& q) {
  const int n = static_cast<int>(q.rows());
  Eigen::VectorXd p(n * (n + 1) / 2);
  for (int j = 0; j < n; ++j) {
    for (int k = j; k < n; ++k) p(PackedIndex(n, j, k)) = 0.5 * (q(j, k) + q(k, j));
  }
  return p;
}

SdpSolution SolveEpigraph(const Eigen::MatrixXd& rows, const SdpParams& params) {
  const Parametrisation param(params);
  const int count = static_cast<int>(rows.rows());
  const int free = param.free_count();
  const int m = free + 1;  // last variable: ε
  const Eigen::VectorXd w = RowScales(rows, param);
  // Row r: w_r(ε − c_r(Q)) ≥ 0, i.e. C_r = −w_r·const_r, A_kr = w_r·g_rk, A_εr = −w_r.
  LpColumns lp;
  for (int r = 0; r < count; ++r) lp.Add(r, -w(r) * param.Constant(rows.row(r)));
  lp.Close();
  for (int k = 0; k < free; ++k) {
    for (int r = 0; r < count; ++r) lp.Add(r, w(r) * param.Coefficient(rows.row(r), k));
    lp.Close();
  }
  for (int r = 0; r < count; ++r) lp.Add(r, -w(r));
  lp.Close();
  DsdpProblem problem(param, m, count);
  problem.SetLp(std::move(lp.pointer), std::move(lp.index), std::move(lp.value));
  if (params.start != nullptr) {
    // Strictly inside F (P ≻ 0) and ε above every row: S ≻ 0 at the start.
    const Eigen::MatrixXd q =
        0.9 * *params.start + 0.1 * Eigen::MatrixXd::Identity(params.n, params.n);
    const Eigen::VectorXd packed_q = PackSymmetric(q);
    Eigen::VectorXd y(m);
    for (int k = 0; k < free; ++k) {
      const int p = param.param_index[k];
      y(k) = packed_q(p) - (p < params.n ? param.delta : 0.0);
    }
    Eigen::VectorXd packed_for_rows = packed_q;
    // ⟨M, Q⟩ = a·(Q_jj; Q_jk) with a's off-diagonals already doubled.
    const Eigen::VectorXd c = rows * packed_for_rows;
    const double top = c.size() > 0 ? c.maxCoeff() : 0.0;
    y(m - 1) = top + 0.1 * (1 + std::abs(top));
    problem.SetStart(y);
  }
  Eigen::VectorXd objective = Eigen::VectorXd::Zero(m);
  objective(m - 1) = -1;  // max −ε
  SdpSolution solution;
  problem.Solve(params, objective, solution);
  solution.primal = problem.y()[m - 1];
  if (solution.mu.size() == count) solution.mu.array() *= w.array();
  return solution;
}

SdpSolution SolveCvarExact(const Eigen::MatrixXd& rows, double beta, double total,
                           const SdpParams& params) {
  const Parametrisation param(params);
  const int count = static_cast<int>(rows.rows());
  const int free = param.free_count();
  const int t_var = free;  // 0-based; then u_0..u_{K−1}
  const int m = free + 1 + count;
  const Eigen::VectorXd w = RowScales(rows, param);
  // Row r: w_r(u_r + t − c_r(Q)) ≥ 0; row K + r: u_r ≥ 0.
  LpColumns lp;
  for (int r = 0; r < count; ++r) lp.Add(r, -w(r) * param.Constant(rows.row(r)));
  lp.Close();
  for (int k = 0; k < free; ++k) {
    for (int r = 0; r < count; ++r) lp.Add(r, w(r) * param.Coefficient(rows.row(r), k));
    lp.Close();
  }
  for (int r = 0; r < count; ++r) lp.Add(r, -w(r));
  lp.Close();
  for (int r = 0; r < count; ++r) {
    lp.Add(r, -w(r));
    lp.Add(count + r, -1.0);
    lp.Close();
  }
  DsdpProblem problem(param, m, 2 * count);
  problem.SetLp(std::move(lp.pointer), std::move(lp.index), std::move(lp.value));
  Eigen::VectorXd objective = Eigen::VectorXd::Zero(m);
  objective(t_var) = -1;
  objective.tail(count).setConstant(-1.0 / (beta * total));
  SdpSolution solution;
  problem.Solve(params, objective, solution);
  solution.t = problem.y()[t_var];
  if (solution.mu.size() == 2 * count) {
    solution.mu = (solution.mu.head(count).array() * w.array()).matrix().eval();
  }
  return solution;
}

}  // namespace lyapcert::internal
