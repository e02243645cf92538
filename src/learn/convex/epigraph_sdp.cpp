// lyapcert — internal: the small SDPs of the convex learner, solved by DSDP.
#include "learn/convex/epigraph_sdp.h"

extern "C" {
#include <dsdp/dsdp5.h>
}

#include <dlfcn.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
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

SdpSolution SolveCvarExact(const Eigen::MatrixXd& rows, double kappa, const SdpParams& params,
                           const double* fixed_t) {
  const Parametrisation param(params);
  const int count = static_cast<int>(rows.rows());
  const int free = param.free_count();
  const bool has_t = fixed_t == nullptr;
  const int t_var = free;  // 0-based; then u_0..u_{K−1}
  const int first_u = free + (has_t ? 1 : 0);
  const int m = first_u + count;
  const Eigen::VectorXd w = RowScales(rows, param);
  // Row r: w_r(u_r + t − c_r(Q)) ≥ 0; row K + r: u_r ≥ 0.
  const double t_constant = has_t ? 0.0 : *fixed_t;
  LpColumns lp;
  for (int r = 0; r < count; ++r) {
    lp.Add(r, -w(r) * (param.Constant(rows.row(r)) - t_constant));
  }
  lp.Close();
  for (int k = 0; k < free; ++k) {
    for (int r = 0; r < count; ++r) lp.Add(r, w(r) * param.Coefficient(rows.row(r), k));
    lp.Close();
  }
  if (has_t) {
    for (int r = 0; r < count; ++r) lp.Add(r, -w(r));
    lp.Close();
  }
  for (int r = 0; r < count; ++r) {
    lp.Add(r, -w(r));
    lp.Add(count + r, -1.0);
    lp.Close();
  }
  DsdpProblem problem(param, m, 2 * count);
  problem.SetLp(std::move(lp.pointer), std::move(lp.index), std::move(lp.value));
  Eigen::VectorXd objective = Eigen::VectorXd::Zero(m);
  if (has_t) objective(t_var) = -1;
  objective.tail(count).setConstant(-kappa);
  SdpSolution solution;
  problem.Solve(params, objective, solution);
  solution.t = has_t ? problem.y()[t_var] : t_constant;
  if (solution.mu.size() == 2 * count) {
    solution.mu = (solution.mu.head(count).array() * w.array()).matrix().eval();
  }
  return solution;
}

namespace {

// One symmetric entry pair of a constraint matrix A_k of the SDP block:
// value at (i, j) and (j, i).
struct SymmetricEntry {
  int i = 0, j = 0;
  double value = 0;
};

// ⟨A, Y⟩ = tr(A Y) for A given by its entries (Y need not be symmetric).
double Inner(const std::vector<SymmetricEntry>& a, const Eigen::MatrixXd& y) {
  double sum = 0;
  for (const SymmetricEntry& e : a) {
    sum += e.i == e.j ? e.value * y(e.i, e.i) : e.value * (y(e.i, e.j) + y(e.j, e.i));
  }
  return sum;
}

// Largest α with X + αΔX ≽ 0 (infinity if every α ≥ 0 is).
double MaxStepPsd(const Eigen::MatrixXd& x, const Eigen::MatrixXd& dx) {
  const Eigen::LLT<Eigen::MatrixXd> llt(x);
  if (llt.info() != Eigen::Success) return 0;
  const Eigen::MatrixXd l_inv = llt.matrixL().solve(Eigen::MatrixXd::Identity(x.rows(), x.cols()));
  const Eigen::MatrixXd z = l_inv * dx * l_inv.transpose();
  const double lowest = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (z + z.transpose()),
                                                                       Eigen::EigenvaluesOnly)
                            .eigenvalues()(0);
  return lowest < 0 ? -1 / lowest : std::numeric_limits<double>::infinity();
}

double MaxStepPositive(const Eigen::VectorXd& x, const Eigen::VectorXd& dx) {
  double step = std::numeric_limits<double>::infinity();
  for (Eigen::Index r = 0; r < x.size(); ++r) {
    if (dx(r) < 0) step = std::min(step, -x(r) / dx(r));
  }
  return step;
}

}  // namespace

// Primal–dual path following (Mehrotra predictor–corrector, HKM direction)
// in the conic form of DSDP: max bᵀy s.t. s = C − Āy ≥ 0 (LP rows),
// S = C_s − Σ_k y_k A_k ≽ 0 (the PSD block P(y)), with the primal
// min Cᵀx + ⟨C_s, X⟩ s.t. Āᵀx + 𝒜(X) = b, x ≥ 0, X ≽ 0. y = (P entries, t;
// u): the u-block of the Schur complement is diagonal and eliminated.
SdpSolution SolveInteriorPoint(const Eigen::MatrixXd& rows, ConvexObjective objective, double kappa,
                               double gamma, const SdpParams& params) {
  using Eigen::MatrixXd;
  using Eigen::VectorXd;
  const Parametrisation param(params);
  const int n = params.n;
  const Eigen::Index count = rows.rows();
  const int free = param.free_count();
  const bool has_t = objective != ConvexObjective::kHinge;
  const bool slacked = objective != ConvexObjective::kMax;
  const int mq = free + (has_t ? 1 : 0);
  const VectorXd w = RowScales(rows, param);

  // LP block 1: s1 = C1 − A1·y_q + w∘u = w∘(t + u − c(Q)) (kHinge: t = −γ).
  MatrixXd a1(count, mq);
  VectorXd c1(count);
  for (Eigen::Index r = 0; r < count; ++r) {
    const double offset = has_t ? 0.0 : gamma;
    c1(r) = -w(r) * (param.Constant(rows.row(r)) + offset);
    for (int k = 0; k < free; ++k) a1(r, k) = w(r) * param.Coefficient(rows.row(r), k);
    if (has_t) a1(r, free) = -w(r);
  }
  // SDP block: S = P(y) = T·E_nn + Σ_k y_k B_k, i.e. C_s = T·E_nn, A_k = −B_k.
  std::vector<std::vector<SymmetricEntry>> a_sdp(mq);
  for (int k = 0; k < free; ++k) {
    const int p = param.param_index[k];
    if (p < n) {
      a_sdp[k] = {{p, p, -1.0}, {n - 1, n - 1, 1.0}};
    } else {
      const auto [j, l] = param.OffDiagonal(p);
      a_sdp[k] = {{j, l, -1.0}};
    }
  }
  MatrixXd c_sdp = MatrixXd::Zero(n, n);
  c_sdp(n - 1, n - 1) = param.trace_p;
  const auto sdp_op = [&](const VectorXd& y) {  // Σ_k y_k A_k
    MatrixXd out = MatrixXd::Zero(n, n);
    for (int k = 0; k < free; ++k) {
      for (const SymmetricEntry& e : a_sdp[k]) {
        out(e.i, e.j) += y(k) * e.value;
        if (e.i != e.j) out(e.j, e.i) += y(k) * e.value;
      }
    }
    return out;
  };
  VectorXd b = VectorXd::Zero(mq);
  if (has_t) b(free) = -1;

  // Start: y strictly feasible (Q = 0.9·start + 0.1·I or I, t above the rows,
  // u above the hinge), so the dual residual is 0 throughout; x, X interior
  // with the u and t equations satisfied.
  const MatrixXd q0 = params.start != nullptr
                          ? MatrixXd(0.9 * *params.start + 0.1 * MatrixXd::Identity(n, n))
                          : MatrixXd(MatrixXd::Identity(n, n));
  const VectorXd packed_q0 = PackSymmetric(q0);
  VectorXd y(mq);
  for (int k = 0; k < free; ++k) {
    const int p = param.param_index[k];
    y(k) = packed_q0(p) - (p < n ? param.delta : 0.0);
  }
  const VectorXd c_start = rows * packed_q0;
  const double top = count > 0 ? c_start.maxCoeff() : 0.0;
  const double spread = 0.1 * (1 + (count > 0 ? c_start.cwiseAbs().maxCoeff() : 0.0));
  if (has_t) y(free) = slacked ? top : top + spread;
  VectorXd u;
  if (slacked) {
    const double t = has_t ? y(free) : -gamma;
    u = ((c_start.array() - t).max(0.0) + spread).matrix();
  }
  VectorXd s1 = c1 - a1 * y;
  if (slacked) s1 += w.cwiseProduct(u);
  VectorXd s2 = u;
  MatrixXd s_psd = c_sdp - sdp_op(y);
  const double share = count > 0 ? 1.0 / static_cast<double>(count) : 1.0;
  const double theta = slacked ? (has_t ? std::min(share, 0.5 * kappa) : 0.5 * kappa) : share;
  VectorXd x1 = (theta / w.array()).matrix();
  VectorXd x2 = slacked ? VectorXd::Constant(count, kappa - theta) : VectorXd();
  MatrixXd x_psd = MatrixXd::Identity(n, n);
  const double cones = static_cast<double>(count) * (slacked ? 2 : 1) + n;

  SdpSolution solution;
  const auto objective_value = [&] {  // −bᵀy: our minimisation objective
    double value = has_t ? y(free) : 0.0;
    if (slacked) value += kappa * u.sum();
    return value;
  };
  const auto dual_value = [&] {  // −(Cᵀx + ⟨C_s, X⟩)
    return -(c1.dot(x1) + (c_sdp.cwiseProduct(x_psd)).sum());
  };
  const double b_norm = 1 + b.norm() + (slacked ? kappa * std::sqrt(count) : 0.0);
  constexpr Eigen::Index kRowBlock = 512;
  MatrixXd scaled(std::min<Eigen::Index>(kRowBlock, count), mq);
  bool converged = false;
  int iteration = 0;
  double gap = 0, infeasibility = 0;
  for (;; ++iteration) {
    // Primal residual R_p = b − Āᵀx − 𝒜(X).
    VectorXd rp_q = b - a1.transpose() * x1;
    for (int k = 0; k < free; ++k) rp_q(k) -= Inner(a_sdp[k], x_psd);
    VectorXd rp_u;
    if (slacked) rp_u = (w.cwiseProduct(x1) + x2).array() - kappa;
    const double upper = objective_value(), lower = dual_value();
    gap = (upper - lower) / (1 + std::abs(upper) + std::abs(lower));
    infeasibility = std::sqrt(rp_q.squaredNorm() + (slacked ? rp_u.squaredNorm() : 0.0)) / b_norm;
    if (gap <= params.tolerance && infeasibility <= params.tolerance) {
      converged = true;
      break;
    }
    if (iteration >= params.max_iterations) break;
    const double mu =
        (x1.dot(s1) + (slacked ? x2.dot(s2) : 0.0) + x_psd.cwiseProduct(s_psd).sum()) / cones;

    // Schur complement over y_q.
    const Eigen::LLT<MatrixXd> s_llt(s_psd);
    if (s_llt.info() != Eigen::Success) break;
    const MatrixXd s_inv = s_llt.solve(MatrixXd::Identity(n, n));
    const VectorXd d1 = x1.cwiseQuotient(s1);
    VectorXd d2, m_uu, e = d1;
    if (slacked) {
      d2 = x2.cwiseQuotient(s2);
      m_uu = (w.array().square() * d1.array() + d2.array()).matrix();
      e = (d1.array() * d2.array() / m_uu.array()).matrix();
    }
    // A1ᵀ diag(e) A1 by blocks of rows held in cache: no K × m temporary
    // (K reaches 10⁵ for kHinge).
    MatrixXd m = MatrixXd::Zero(mq, mq);
    for (Eigen::Index begin = 0; begin < count; begin += kRowBlock) {
      const Eigen::Index block = std::min(kRowBlock, count - begin);
      scaled.topRows(block).noalias() =
          e.segment(begin, block).cwiseSqrt().asDiagonal() * a1.middleRows(begin, block);
      m.selfadjointView<Eigen::Lower>().rankUpdate(scaled.topRows(block).transpose());
    }
    m = m.selfadjointView<Eigen::Lower>();
    std::vector<MatrixXd> x_a_sinv(free);
    for (int l = 0; l < free; ++l) {
      MatrixXd& y_l = x_a_sinv[l];
      y_l = MatrixXd::Zero(n, n);
      for (const SymmetricEntry& entry : a_sdp[l]) {
        y_l.noalias() += entry.value * x_psd.col(entry.i) * s_inv.row(entry.j);
        if (entry.i != entry.j)
          y_l.noalias() += entry.value * x_psd.col(entry.j) * s_inv.row(entry.i);
      }
    }
    for (int k = 0; k < free; ++k) {
      for (int l = 0; l < free; ++l) m(k, l) += Inner(a_sdp[k], x_a_sinv[l]);
    }
    const Eigen::LLT<MatrixXd> m_llt(0.5 * (m + m.transpose()));
    if (m_llt.info() != Eigen::Success) break;

    struct Direction {
      VectorXd dy, du, ds1, ds2, dx1, dx2;
      MatrixXd ds, dx;
    };
    // Newton direction for target σμ, with Mehrotra's second-order term
    // from `affine` if given.
    const auto solve = [&](double target, const Direction* affine) {
      VectorXd h1 = (target / s1.array() - x1.array()).matrix();
      VectorXd h2;
      MatrixXd h = target * s_inv - x_psd;
      if (affine != nullptr) {
        h1 -= affine->dx1.cwiseProduct(affine->ds1).cwiseQuotient(s1);
        h -= affine->dx * affine->ds * s_inv;
      }
      if (slacked) {
        h2 = (target / s2.array() - x2.array()).matrix();
        if (affine != nullptr) h2 -= affine->dx2.cwiseProduct(affine->ds2).cwiseQuotient(s2);
      }
      VectorXd rhs = rp_q - a1.transpose() * h1;
      for (int k = 0; k < free; ++k) rhs(k) -= Inner(a_sdp[k], h);
      VectorXd rhs_u;
      if (slacked) {
        rhs_u = rp_u + w.cwiseProduct(h1) + h2;
        rhs.noalias() +=
            a1.transpose() * (w.cwiseProduct(d1).cwiseProduct(rhs_u).cwiseQuotient(m_uu));
      }
      Direction d;
      d.dy = m_llt.solve(rhs);
      const VectorXd a1_dy = a1 * d.dy;
      d.ds1 = -a1_dy;
      if (slacked) {
        d.du = (rhs_u + w.cwiseProduct(d1).cwiseProduct(a1_dy)).cwiseQuotient(m_uu);
        d.ds1 += w.cwiseProduct(d.du);
        d.ds2 = d.du;
        d.dx2 = h2 - d2.cwiseProduct(d.ds2);
      }
      d.dx1 = h1 - d1.cwiseProduct(d.ds1);
      d.ds = -sdp_op(d.dy);
      const MatrixXd dx = h - x_psd * d.ds * s_inv;
      d.dx = 0.5 * (dx + dx.transpose());
      return d;
    };
    const auto steps = [&](const Direction& d) {
      double primal = std::min(MaxStepPositive(x1, d.dx1), MaxStepPsd(x_psd, d.dx));
      double dual = std::min(MaxStepPositive(s1, d.ds1), MaxStepPsd(s_psd, d.ds));
      if (slacked) {
        primal = std::min(primal, MaxStepPositive(x2, d.dx2));
        dual = std::min(dual, MaxStepPositive(s2, d.ds2));
      }
      return std::pair<double, double>{primal, dual};
    };
    const Direction affine = solve(0, nullptr);
    const auto [pa, da] = steps(affine);
    const double ap = std::min(1.0, pa), ad = std::min(1.0, da);
    double mu_affine = (x1 + ap * affine.dx1).dot(s1 + ad * affine.ds1) +
                       (x_psd + ap * affine.dx).cwiseProduct(s_psd + ad * affine.ds).sum();
    if (slacked) mu_affine += (x2 + ap * affine.dx2).dot(s2 + ad * affine.ds2);
    mu_affine /= cones;
    const double sigma = std::pow(std::clamp(mu_affine / mu, 0.0, 1.0), 3);
    const Direction d = solve(sigma * mu, &affine);
    const auto [pmax, dmax] = steps(d);
    constexpr double kFraction = 0.95;  // of the way to the boundary
    const double alpha_p = std::min(1.0, kFraction * pmax);
    const double alpha_d = std::min(1.0, kFraction * dmax);
    x1 += alpha_p * d.dx1;
    x_psd += alpha_p * d.dx;
    y += alpha_d * d.dy;
    s1 += alpha_d * d.ds1;
    s_psd += alpha_d * d.ds;
    if (slacked) {
      x2 += alpha_p * d.dx2;
      u += alpha_d * d.du;
      s2 += alpha_d * d.ds2;
    }
  }
  solution.iterations = iteration;
  solution.q = param.Q(y.data());
  solution.primal = objective_value();
  solution.dual = dual_value();
  solution.t = has_t ? y(free) : -gamma;
  solution.mu = w.cwiseProduct(x1);
  const bool finite = std::isfinite(solution.primal) && std::isfinite(solution.dual) &&
                      solution.q.allFinite() && solution.mu.allFinite();
  if (converged && finite) {
    solution.status = ConvexStatus::kOptimal;
    return solution;
  }
  char buffer[256];
  std::snprintf(buffer, sizeof buffer,
                "interior point stopped after %d iterations (relative gap %.3g, primal "
                "infeasibility %.3g, objective %.9g, bound %.9g)",
                iteration, gap, infeasibility, solution.primal, solution.dual);
  solution.message = buffer;
  if (!finite) {
    solution.status = ConvexStatus::kNumericalError;
  } else if (iteration >= params.max_iterations) {
    solution.status = ConvexStatus::kIterationLimit;
  } else {
    solution.status = ConvexStatus::kInaccurate;  // a factorisation failed near the optimum
  }
  return solution;
}

namespace {

// DSDP's LAPACK calls go to OpenBLAS on Debian (the libblas/liblapack
// alternatives). Its worker threads spin in sched_yield between our tiny
// calls (≈ 14 % of CPU in a profile) and buy nothing at n ≤ 12; the symbols
// are looked up rather than linked so that any other BLAS works unchanged.
using GetThreads = int (*)();
using SetThreads = void (*)(int);

SetThreads OpenBlasSetThreads() {
  return reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
}

}  // namespace

ScopedSingleThreadedBlas::ScopedSingleThreadedBlas() {
  const auto get = reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  const SetThreads set = OpenBlasSetThreads();
  if (get == nullptr || set == nullptr) return;
  previous_ = get();
  if (previous_ != 1) set(1);
}

ScopedSingleThreadedBlas::~ScopedSingleThreadedBlas() {
  if (previous_ > 1) OpenBlasSetThreads()(previous_);
}

}  // namespace lyapcert::internal
