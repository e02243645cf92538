// Identification of the input gain B by least squares (include/lyapcert/input_model.h).
#include "lyapcert/input_model.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <vector>

#include "lyapcert/error.h"

namespace lyapcert {
namespace {

// An input column carries information when its RMS is above round-off of
// its own scale and it is not a constant (an offset is fitted separately).
constexpr double kMinRelativeVariation = 1e-9;

// Rows per block of the least-squares sums: a block's regressors cost a few
// hundred kB, never N x (n + p + 1) (docs/performance.md, "Memory at scale").
constexpr Eigen::Index kBlockRows = 4096;

struct Regression {
  Eigen::MatrixXd coefficients;  // k x m
  double residual_rms = 0;
  double target_variance = 0;  // of y about its column means, over all N·m entries
};

// Writes the regressors (rows x k) and targets (rows x m) of the samples
// [begin, begin + rows).
using Block =
    std::function<void(Eigen::Index begin, Eigen::Index rows, Eigen::MatrixXd*, Eigen::MatrixXd*)>;

// Calls `visit(x, y)` on the blocks of the N samples in order.
template <typename Visit>
void ForBlocks(Eigen::Index n, const Block& block, Visit visit) {
  Eigen::MatrixXd x, y;
  for (Eigen::Index begin = 0; begin < n; begin += kBlockRows) {
    block(begin, std::min(kBlockRows, n - begin), &x, &y);
    visit(x, y);
  }
}

// Least squares of y (N x m) on the regressors (N x k) plus an offset, by
// normal equations on RMS-scaled columns (k is small: n + p + 1), summed
// block by block. Columns with mask false are left out (coefficient 0).
Regression Fit(Eigen::Index n, const Block& block, const std::vector<bool>& use) {
  std::vector<Eigen::Index> cols;
  for (std::size_t j = 0; j < use.size(); ++j) {
    if (use[j]) cols.push_back(static_cast<Eigen::Index>(j));
  }
  const auto k = static_cast<Eigen::Index>(cols.size());
  Eigen::VectorXd squares = Eigen::VectorXd::Zero(k);
  Eigen::RowVectorXd target_sum;
  ForBlocks(n, block, [&](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    for (Eigen::Index c = 0; c < k; ++c)
      squares[c] += x.col(cols[static_cast<std::size_t>(c)]).squaredNorm();
    if (target_sum.size() == 0) target_sum = Eigen::RowVectorXd::Zero(y.cols());
    target_sum += y.colwise().sum();
  });
  const double rows = static_cast<double>(std::max<Eigen::Index>(n, 1));
  Eigen::VectorXd scale(k + 1);
  for (Eigen::Index c = 0; c < k; ++c) {
    const double rms = std::sqrt(squares[c] / rows);
    scale[c] = rms > 0 ? rms : 1.0;
  }
  scale[k] = 1;
  Eigen::MatrixXd z;
  const auto regressors = [&](const Eigen::MatrixXd& x) {
    z.resize(x.rows(), k + 1);
    for (Eigen::Index c = 0; c < k; ++c)
      z.col(c) = x.col(cols[static_cast<std::size_t>(c)]) / scale[c];
    z.col(k).setOnes();
  };
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(k + 1, k + 1);
  Eigen::MatrixXd zty = Eigen::MatrixXd::Zero(k + 1, target_sum.size());
  ForBlocks(n, block, [&](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    regressors(x);
    gram.noalias() += z.transpose() * z;
    zty.noalias() += z.transpose() * y;
  });
  // A whisper of ridge keeps exactly collinear columns (ṙ and r̈ of a pure
  // ramp) solvable without moving a well-posed solution.
  gram.diagonal().array() += 1e-12 * gram.diagonal().maxCoeff() + 1e-300;
  const Eigen::MatrixXd beta = gram.ldlt().solve(zty);
  Regression out;
  out.coefficients = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(use.size()), zty.cols());
  for (Eigen::Index c = 0; c < k; ++c)
    out.coefficients.row(cols[static_cast<std::size_t>(c)]) = beta.row(c) / scale[c];
  const Eigen::RowVectorXd mean = target_sum / rows;
  double residual = 0, spread = 0;
  ForBlocks(n, block, [&](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    regressors(x);
    residual += (y - z * beta).squaredNorm();
    spread += (y.rowwise() - mean).squaredNorm();
  });
  const double entries = static_cast<double>(std::max<Eigen::Index>(n * zty.cols(), 1));
  out.residual_rms = std::sqrt(residual / entries);
  out.target_variance = spread / entries;
  return out;
}

bool Varies(const Eigen::Ref<const Eigen::VectorXd>& w) {
  if (w.size() == 0) return false;
  const double mean = w.mean();
  const double spread = (w.array() - mean).abs().maxCoeff();
  return spread > kMinRelativeVariation * (std::abs(mean) + spread) && spread > 0;
}

}  // namespace

InputModel IdentifyInputModel(const Dataset& data) {
  const int m = data.axis_count();
  const int n = data.dimension();
  const Eigen::Index p = data.input.cols();
  InputModel model;
  model.names = data.input_names;
  model.gain = Eigen::MatrixXd::Zero(n, p);
  model.identified.assign(static_cast<std::size_t>(p), false);
  if (p == 0 || data.samples() == 0) return model;
  if (data.input.rows() != data.samples()) {
    throw InputError(data.source, 0, "",
                     "input has " + std::to_string(data.input.rows()) + " rows for " +
                         std::to_string(data.samples()) + " samples");
  }
  // Regressors [ξ, w], targets ë.
  const Block block = [&](Eigen::Index begin, Eigen::Index rows, Eigen::MatrixXd* x,
                          Eigen::MatrixXd* y) {
    x->resize(rows, n + p);
    x->leftCols(n) = data.xi.middleRows(begin, rows);
    x->rightCols(p) = data.input.middleRows(begin, rows);
    *y = data.xi_dot.block(begin, m, rows, m);
  };
  std::vector<bool> use(static_cast<std::size_t>(n + p), true);
  for (Eigen::Index j = 0; j < p; ++j) {
    const bool varies = Varies(data.input.col(j));
    use[static_cast<std::size_t>(n + j)] = varies;
    model.identified[static_cast<std::size_t>(j)] = varies;
  }
  const Regression full = Fit(data.samples(), block, use);
  model.gain.bottomRows(m) = full.coefficients.bottomRows(p).transpose();
  model.residual_rms = full.residual_rms;
  for (Eigen::Index j = 0; j < p; ++j) use[static_cast<std::size_t>(n + j)] = false;
  model.residual_rms_without_input = Fit(data.samples(), block, use).residual_rms;
  return model;
}

Eigen::MatrixXd InputRates(const Dataset& data, const Eigen::MatrixXd& gain) {
  if (gain.cols() == 0 || gain.cols() != data.input.cols()) return {};
  return data.input * gain.transpose();
}

AutonomousFit IdentifyAutonomous(const Dataset& data, const Eigen::MatrixXd& gain) {
  const int m = data.axis_count();
  const int n = data.dimension();
  AutonomousFit fit;
  fit.a = Eigen::MatrixXd::Zero(n, n);
  if (data.samples() < n + 2 || m == 0) return fit;
  // Regressors ξ, targets ë − B₂w (InputRates' rows m..n, block by block).
  const bool input = gain.cols() > 0 && gain.cols() == data.input.cols();
  const Block block = [&](Eigen::Index begin, Eigen::Index rows, Eigen::MatrixXd* x,
                          Eigen::MatrixXd* y) {
    *x = data.xi.middleRows(begin, rows);
    *y = data.xi_dot.block(begin, m, rows, m);
    if (input) y->noalias() -= data.input.middleRows(begin, rows) * gain.bottomRows(m).transpose();
  };
  const std::vector<bool> use(static_cast<std::size_t>(n), true);
  const Regression r = Fit(data.samples(), block, use);
  fit.a.topRightCorner(m, m).setIdentity();
  fit.a.bottomRows(m) = r.coefficients.transpose();
  fit.residual_rms = r.residual_rms;
  const double variance = r.target_variance;
  fit.r_squared = variance > 0 ? 1 - r.residual_rms * r.residual_rms / variance : 0;
  if (!fit.a.allFinite()) return fit;
  const Eigen::EigenSolver<Eigen::MatrixXd> eig(fit.a, false);
  if (eig.info() != Eigen::Success) return fit;
  Eigen::Index top = 0;
  for (Eigen::Index i = 1; i < n; ++i) {
    if (eig.eigenvalues()[i].real() > eig.eigenvalues()[top].real()) top = i;
  }
  const std::complex<double> lambda = eig.eigenvalues()[top];
  fit.spectral_abscissa = lambda.real();
  fit.damping_ratio = std::abs(lambda) > 0 ? lambda.real() / std::abs(lambda) : 0.0;
  return fit;
}

Dataset WithoutInput(const Dataset& data, const Eigen::MatrixXd& gain) {
  Dataset out = data;
  if (gain.cols() == 0 || data.samples() == 0) return out;
  if (gain.rows() != data.dimension() || gain.cols() != data.input.cols()) {
    throw InputError(data.source, 0, "",
                     "input gain is " + std::to_string(gain.rows()) + " x " +
                         std::to_string(gain.cols()) + " but the data has dimension " +
                         std::to_string(data.dimension()) + " and " +
                         std::to_string(data.input.cols()) + " inputs");
  }
  out.xi_dot -= InputRates(data, gain);
  return out;
}

}  // namespace lyapcert

namespace lyapcert {

Eigen::MatrixXd ErrorPerUnitInput(const Eigen::MatrixXd& q, const Eigen::MatrixXd& gain,
                                  double lambda) {
  const Eigen::Index n = q.rows();
  const Eigen::Index m = n / 2;
  if (gain.cols() == 0 || !(lambda > 0) || gain.rows() != n) return Eigen::MatrixXd(m, 0);
  const Eigen::MatrixXd sym = 0.5 * (q + q.transpose());
  Eigen::LLT<Eigen::MatrixXd> llt(sym);
  if (llt.info() != Eigen::Success) return Eigen::MatrixXd(m, 0);
  // ‖Q^{1/2} B e_j‖² = e_jᵀ Bᵀ Q B e_j.
  const Eigen::MatrixXd btqb = gain.transpose() * sym * gain;
  const Eigen::MatrixXd q_inv = llt.solve(Eigen::MatrixXd::Identity(n, n));
  Eigen::MatrixXd out(m, gain.cols());
  for (Eigen::Index j = 0; j < gain.cols(); ++j) {
    const double gamma = std::sqrt(std::max(0.0, btqb(j, j)));
    for (Eigen::Index k = 0; k < m; ++k)
      out(k, j) = 2.0 * gamma / lambda * std::sqrt(std::max(0.0, q_inv(k, k)));
  }
  return out;
}

}  // namespace lyapcert

namespace lyapcert {

Eigen::MatrixXd GainForInputs(const Dataset& data, const std::vector<std::string>& names,
                              const Eigen::MatrixXd& gain) {
  const Eigen::Index p = data.input.cols();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(data.dimension(), p);
  for (Eigen::Index j = 0; j < p; ++j) {
    const std::string& name = data.input_names[static_cast<std::size_t>(j)];
    for (std::size_t s = 0; s < names.size(); ++s) {
      if (names[s] == name && static_cast<Eigen::Index>(s) < gain.cols() &&
          gain.rows() == out.rows()) {
        out.col(j) = gain.col(static_cast<Eigen::Index>(s));
      }
    }
  }
  return out;
}

}  // namespace lyapcert
