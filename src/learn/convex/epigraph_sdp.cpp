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
    // ⟨M, Q⟩ = a·(Q_jj; Q_jk) with a's off-diagonals already doubled.
    const Eigen::VectorXd c = rows * packed_q;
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

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// Primal–dual path following in the conic form of DSDP: max bᵀy s.t.
// s = C − Āy ≥ 0 (LP rows), S = C_s − Σ_k y_k A_k ≽ 0 (the PSD block P(y)),
// with the primal min Cᵀx + ⟨C_s, X⟩ s.t. Āᵀx + 𝒜(X) = b, x ≥ 0, X ≽ 0.
// y = (P entries, t; u): the u-block of the Schur complement is diagonal and
// eliminated. Each iteration: the residuals, the Newton system (Schur
// complement of the HKM direction: Helmberg, Rendl, Vanderbei, Wolkowicz
// 1996; Kojima, Shindoh, Hara 1997; Monteiro 1997), Mehrotra's predictor
// (the affine direction, target 0) and corrector (target σμ with σ =
// (μ_aff/μ)³ and the second-order term; Mehrotra 1992), and a step of 0.95
// of the way to the boundary.
class InteriorPoint {
 public:
  InteriorPoint(const Eigen::MatrixXd& rows, ConvexObjective objective, double kappa, double gamma,
                const SdpParams& params)
      : rows_(rows),
        params_(params),
        param_(params),
        n_(params.n),
        count_(rows.rows()),
        free_(param_.free_count()),
        has_t_(objective != ConvexObjective::kHinge),
        slacked_(objective != ConvexObjective::kMax),
        mq_(free_ + (has_t_ ? 1 : 0)),
        kappa_(kappa),
        gamma_(gamma),
        w_(RowScales(rows, param_)) {
    BuildLpBlock();
    BuildSdpBlock();
    b_ = VectorXd::Zero(mq_);
    if (has_t_) b_(free_) = -1;
    b_norm_ = 1 + b_.norm() + (slacked_ ? kappa_ * std::sqrt(count_) : 0.0);
    Start();
  }

  SdpSolution Solve() {
    bool converged = false;
    int iteration = 0;
    for (;; ++iteration) {
      Residuals();
      if (gap_ <= params_.tolerance && infeasibility_ <= params_.tolerance) {
        converged = true;
        break;
      }
      if (iteration >= params_.max_iterations) break;
      if (!FactorNewtonSystem()) break;
      const Direction affine = Predictor();
      TakeStep(NewtonDirection(Sigma(affine) * mu_, &affine));
    }
    return Result(converged, iteration);
  }

 private:
  struct Direction {
    VectorXd dy, du, ds1, ds2, dx1, dx2;
    MatrixXd ds, dx;
  };

  // LP block 1: s1 = C1 − A1·y_q + w∘u = w∘(t + u − c(Q)) (kHinge: t = −γ).
  void BuildLpBlock() {
    a1_.resize(count_, mq_);
    c1_.resize(count_);
    for (Eigen::Index r = 0; r < count_; ++r) {
      const double offset = has_t_ ? 0.0 : gamma_;
      c1_(r) = -w_(r) * (param_.Constant(rows_.row(r)) + offset);
      for (int k = 0; k < free_; ++k) a1_(r, k) = w_(r) * param_.Coefficient(rows_.row(r), k);
      if (has_t_) a1_(r, free_) = -w_(r);
    }
  }

  // SDP block: S = P(y) = T·E_nn + Σ_k y_k B_k, i.e. C_s = T·E_nn, A_k = −B_k.
  void BuildSdpBlock() {
    a_sdp_.resize(static_cast<std::size_t>(mq_));
    for (int k = 0; k < free_; ++k) {
      const int p = param_.param_index[k];
      if (p < n_) {
        a_sdp_[k] = {{p, p, -1.0}, {n_ - 1, n_ - 1, 1.0}};
      } else {
        const auto [j, l] = param_.OffDiagonal(p);
        a_sdp_[k] = {{j, l, -1.0}};
      }
    }
    c_sdp_ = MatrixXd::Zero(n_, n_);
    c_sdp_(n_ - 1, n_ - 1) = param_.trace_p;
  }

  MatrixXd SdpOperator(const VectorXd& y) const {  // Σ_k y_k A_k
    MatrixXd out = MatrixXd::Zero(n_, n_);
    for (int k = 0; k < free_; ++k) {
      for (const SymmetricEntry& e : a_sdp_[k]) {
        out(e.i, e.j) += y(k) * e.value;
        if (e.i != e.j) out(e.j, e.i) += y(k) * e.value;
      }
    }
    return out;
  }

  // Start: y strictly feasible (Q = 0.9·start + 0.1·I or I, t above the rows,
  // u above the hinge), so the dual residual is 0 throughout; x, X interior
  // with the u and t equations satisfied.
  void Start() {
    const MatrixXd q0 = params_.start != nullptr
                            ? MatrixXd(0.9 * *params_.start + 0.1 * MatrixXd::Identity(n_, n_))
                            : MatrixXd(MatrixXd::Identity(n_, n_));
    const VectorXd packed_q0 = PackSymmetric(q0);
    y_.resize(mq_);
    for (int k = 0; k < free_; ++k) {
      const int p = param_.param_index[k];
      y_(k) = packed_q0(p) - (p < n_ ? param_.delta : 0.0);
    }
    const VectorXd c_start = rows_ * packed_q0;
    const double top = count_ > 0 ? c_start.maxCoeff() : 0.0;
    const double spread = 0.1 * (1 + (count_ > 0 ? c_start.cwiseAbs().maxCoeff() : 0.0));
    if (has_t_) y_(free_) = slacked_ ? top : top + spread;
    if (slacked_) {
      const double t = has_t_ ? y_(free_) : -gamma_;
      u_ = ((c_start.array() - t).max(0.0) + spread).matrix();
    }
    s1_ = c1_ - a1_ * y_;
    if (slacked_) s1_ += w_.cwiseProduct(u_);
    s2_ = u_;
    s_psd_ = c_sdp_ - SdpOperator(y_);
    const double share = count_ > 0 ? 1.0 / static_cast<double>(count_) : 1.0;
    const double theta = slacked_ ? (has_t_ ? std::min(share, 0.5 * kappa_) : 0.5 * kappa_) : share;
    x1_ = (theta / w_.array()).matrix();
    x2_ = slacked_ ? VectorXd::Constant(count_, kappa_ - theta) : VectorXd();
    x_psd_ = MatrixXd::Identity(n_, n_);
    cones_ = static_cast<double>(count_) * (slacked_ ? 2 : 1) + n_;
    scaled_.resize(std::min<Eigen::Index>(kRowBlock, count_), mq_);
  }

  double ObjectiveValue() const {  // −bᵀy: our minimisation objective
    double value = has_t_ ? y_(free_) : 0.0;
    if (slacked_) value += kappa_ * u_.sum();
    return value;
  }
  double DualValue() const {  // −(Cᵀx + ⟨C_s, X⟩)
    return -(c1_.dot(x1_) + (c_sdp_.cwiseProduct(x_psd_)).sum());
  }

  // Primal residual R_p = b − Āᵀx − 𝒜(X), the relative gap and μ.
  void Residuals() {
    rp_q_ = b_ - a1_.transpose() * x1_;
    for (int k = 0; k < free_; ++k) rp_q_(k) -= Inner(a_sdp_[k], x_psd_);
    if (slacked_) rp_u_ = (w_.cwiseProduct(x1_) + x2_).array() - kappa_;
    const double upper = ObjectiveValue(), lower = DualValue();
    gap_ = (upper - lower) / (1 + std::abs(upper) + std::abs(lower));
    infeasibility_ =
        std::sqrt(rp_q_.squaredNorm() + (slacked_ ? rp_u_.squaredNorm() : 0.0)) / b_norm_;
    mu_ = (x1_.dot(s1_) + (slacked_ ? x2_.dot(s2_) : 0.0) + x_psd_.cwiseProduct(s_psd_).sum()) /
          cones_;
  }

  // The Schur complement over y_q of the HKM direction, factored; false if
  // a factorisation fails (near the optimum).
  bool FactorNewtonSystem() {
    const Eigen::LLT<MatrixXd> s_llt(s_psd_);
    if (s_llt.info() != Eigen::Success) return false;
    s_inv_ = s_llt.solve(MatrixXd::Identity(n_, n_));
    d1_ = x1_.cwiseQuotient(s1_);
    VectorXd e = d1_;
    if (slacked_) {
      d2_ = x2_.cwiseQuotient(s2_);
      m_uu_ = (w_.array().square() * d1_.array() + d2_.array()).matrix();
      e = (d1_.array() * d2_.array() / m_uu_.array()).matrix();
    }
    // A1ᵀ diag(e) A1 by blocks of rows held in cache: no K × m temporary
    // (K reaches 10⁵ for kHinge).
    MatrixXd m = MatrixXd::Zero(mq_, mq_);
    for (Eigen::Index begin = 0; begin < count_; begin += kRowBlock) {
      const Eigen::Index block = std::min(kRowBlock, count_ - begin);
      scaled_.topRows(block).noalias() =
          e.segment(begin, block).cwiseSqrt().asDiagonal() * a1_.middleRows(begin, block);
      m.selfadjointView<Eigen::Lower>().rankUpdate(scaled_.topRows(block).transpose());
    }
    m = m.selfadjointView<Eigen::Lower>();
    std::vector<MatrixXd> x_a_sinv(static_cast<std::size_t>(free_));
    for (int l = 0; l < free_; ++l) {
      MatrixXd& y_l = x_a_sinv[l];
      y_l = MatrixXd::Zero(n_, n_);
      for (const SymmetricEntry& entry : a_sdp_[l]) {
        y_l.noalias() += entry.value * x_psd_.col(entry.i) * s_inv_.row(entry.j);
        if (entry.i != entry.j)
          y_l.noalias() += entry.value * x_psd_.col(entry.j) * s_inv_.row(entry.i);
      }
    }
    for (int k = 0; k < free_; ++k) {
      for (int l = 0; l < free_; ++l) m(k, l) += Inner(a_sdp_[k], x_a_sinv[l]);
    }
    m_llt_.compute(0.5 * (m + m.transpose()));
    return m_llt_.info() == Eigen::Success;
  }

  // Newton direction for target σμ, with Mehrotra's second-order term from
  // `affine` if given.
  Direction NewtonDirection(double target, const Direction* affine) const {
    VectorXd h1 = (target / s1_.array() - x1_.array()).matrix();
    VectorXd h2;
    MatrixXd h = target * s_inv_ - x_psd_;
    if (affine != nullptr) {
      h1 -= affine->dx1.cwiseProduct(affine->ds1).cwiseQuotient(s1_);
      h -= affine->dx * affine->ds * s_inv_;
    }
    if (slacked_) {
      h2 = (target / s2_.array() - x2_.array()).matrix();
      if (affine != nullptr) h2 -= affine->dx2.cwiseProduct(affine->ds2).cwiseQuotient(s2_);
    }
    VectorXd rhs = rp_q_ - a1_.transpose() * h1;
    for (int k = 0; k < free_; ++k) rhs(k) -= Inner(a_sdp_[k], h);
    VectorXd rhs_u;
    if (slacked_) {
      rhs_u = rp_u_ + w_.cwiseProduct(h1) + h2;
      rhs.noalias() +=
          a1_.transpose() * (w_.cwiseProduct(d1_).cwiseProduct(rhs_u).cwiseQuotient(m_uu_));
    }
    Direction d;
    d.dy = m_llt_.solve(rhs);
    const VectorXd a1_dy = a1_ * d.dy;
    d.ds1 = -a1_dy;
    if (slacked_) {
      d.du = (rhs_u + w_.cwiseProduct(d1_).cwiseProduct(a1_dy)).cwiseQuotient(m_uu_);
      d.ds1 += w_.cwiseProduct(d.du);
      d.ds2 = d.du;
      d.dx2 = h2 - d2_.cwiseProduct(d.ds2);
    }
    d.dx1 = h1 - d1_.cwiseProduct(d.ds1);
    d.ds = -SdpOperator(d.dy);
    const MatrixXd dx = h - x_psd_ * d.ds * s_inv_;
    d.dx = 0.5 * (dx + dx.transpose());
    return d;
  }

  // The longest primal and dual steps along d that stay in the cones.
  std::pair<double, double> MaxSteps(const Direction& d) const {
    double primal = std::min(MaxStepPositive(x1_, d.dx1), MaxStepPsd(x_psd_, d.dx));
    double dual = std::min(MaxStepPositive(s1_, d.ds1), MaxStepPsd(s_psd_, d.ds));
    if (slacked_) {
      primal = std::min(primal, MaxStepPositive(x2_, d.dx2));
      dual = std::min(dual, MaxStepPositive(s2_, d.ds2));
    }
    return {primal, dual};
  }

  // Mehrotra's predictor: the affine-scaling direction (target 0).
  Direction Predictor() const { return NewtonDirection(0, nullptr); }

  // Mehrotra's centring σ = (μ_aff/μ)³, μ_aff the complementarity after the
  // longest affine step.
  double Sigma(const Direction& affine) const {
    const auto [pa, da] = MaxSteps(affine);
    const double ap = std::min(1.0, pa), ad = std::min(1.0, da);
    double mu_affine = (x1_ + ap * affine.dx1).dot(s1_ + ad * affine.ds1) +
                       (x_psd_ + ap * affine.dx).cwiseProduct(s_psd_ + ad * affine.ds).sum();
    if (slacked_) mu_affine += (x2_ + ap * affine.dx2).dot(s2_ + ad * affine.ds2);
    mu_affine /= cones_;
    return std::pow(std::clamp(mu_affine / mu_, 0.0, 1.0), 3);
  }

  // The corrector's step: a fraction of the way to the boundary, primal and
  // dual separately.
  void TakeStep(const Direction& d) {
    const auto [pmax, dmax] = MaxSteps(d);
    constexpr double kFraction = 0.95;  // of the way to the boundary
    const double alpha_p = std::min(1.0, kFraction * pmax);
    const double alpha_d = std::min(1.0, kFraction * dmax);
    x1_ += alpha_p * d.dx1;
    x_psd_ += alpha_p * d.dx;
    y_ += alpha_d * d.dy;
    s1_ += alpha_d * d.ds1;
    s_psd_ += alpha_d * d.ds;
    if (slacked_) {
      x2_ += alpha_p * d.dx2;
      u_ += alpha_d * d.du;
      s2_ += alpha_d * d.ds2;
    }
  }

  SdpSolution Result(bool converged, int iteration) const {
    SdpSolution solution;
    solution.iterations = iteration;
    solution.q = param_.Q(y_.data());
    solution.primal = ObjectiveValue();
    solution.dual = DualValue();
    solution.t = has_t_ ? y_(free_) : -gamma_;
    solution.mu = w_.cwiseProduct(x1_);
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
                  iteration, gap_, infeasibility_, solution.primal, solution.dual);
    solution.message = buffer;
    if (!finite) {
      solution.status = ConvexStatus::kNumericalError;
    } else if (iteration >= params_.max_iterations) {
      solution.status = ConvexStatus::kIterationLimit;
    } else {
      solution.status = ConvexStatus::kInaccurate;  // a factorisation failed near the optimum
    }
    return solution;
  }

  static constexpr Eigen::Index kRowBlock = 512;

  // The problem.
  const Eigen::MatrixXd& rows_;
  const SdpParams& params_;
  const Parametrisation param_;
  const int n_;
  const Eigen::Index count_;
  const int free_;
  const bool has_t_;
  const bool slacked_;
  const int mq_;
  const double kappa_, gamma_;
  const VectorXd w_;
  MatrixXd a1_;
  VectorXd c1_;
  std::vector<std::vector<SymmetricEntry>> a_sdp_;
  MatrixXd c_sdp_;
  VectorXd b_;
  double b_norm_ = 0;
  double cones_ = 0;
  // The iterate.
  VectorXd y_, u_, s1_, s2_, x1_, x2_;
  MatrixXd s_psd_, x_psd_;
  // This iteration's residuals and Newton system.
  VectorXd rp_q_, rp_u_;
  double gap_ = 0, infeasibility_ = 0, mu_ = 0;
  MatrixXd s_inv_;
  VectorXd d1_, d2_, m_uu_;
  Eigen::LLT<MatrixXd> m_llt_;
  MatrixXd scaled_;
};

}  // namespace

SdpSolution SolveInteriorPoint(const Eigen::MatrixXd& rows, ConvexObjective objective, double kappa,
                               double gamma, const SdpParams& params) {
  return InteriorPoint(rows, objective, kappa, gamma, params).Solve();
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
