// Identification of the input gain B by least squares (include/lyapcert/input_model.h).
#include "lyapcert/input_model.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <complex>

#include "lyapcert/error.h"

namespace lyapcert {
namespace {

// An input column carries information when its RMS is above round-off of
// its own scale and it is not a constant (an offset is fitted separately).
constexpr double kMinRelativeVariation = 1e-9;

struct Regression {
  Eigen::MatrixXd coefficients;  // k x m
  double residual_rms = 0;
};

// Least squares of y (N x m) on the columns of x (N x k) plus an offset,
// by normal equations on RMS-scaled columns (k is small: n + p + 1).
// Columns with mask false are left out (coefficient 0).
Regression Fit(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const std::vector<bool>& use) {
  const Eigen::Index n = x.rows();
  std::vector<Eigen::Index> cols;
  for (Eigen::Index j = 0; j < x.cols(); ++j) {
    if (use[static_cast<std::size_t>(j)]) cols.push_back(j);
  }
  const auto k = static_cast<Eigen::Index>(cols.size());
  Eigen::MatrixXd z(n, k + 1);
  Eigen::VectorXd scale(k + 1);
  for (Eigen::Index c = 0; c < k; ++c) {
    z.col(c) = x.col(cols[static_cast<std::size_t>(c)]);
    const double rms =
        std::sqrt(z.col(c).squaredNorm() / static_cast<double>(std::max<Eigen::Index>(n, 1)));
    scale[c] = rms > 0 ? rms : 1.0;
    z.col(c) /= scale[c];
  }
  z.col(k).setOnes();
  scale[k] = 1;
  Eigen::MatrixXd gram = z.transpose() * z;
  // A whisper of ridge keeps exactly collinear columns (ṙ and r̈ of a pure
  // ramp) solvable without moving a well-posed solution.
  gram.diagonal().array() += 1e-12 * gram.diagonal().maxCoeff() + 1e-300;
  const Eigen::MatrixXd beta = gram.ldlt().solve(z.transpose() * y);
  Regression out;
  out.coefficients = Eigen::MatrixXd::Zero(x.cols(), y.cols());
  for (Eigen::Index c = 0; c < k; ++c)
    out.coefficients.row(cols[static_cast<std::size_t>(c)]) = beta.row(c) / scale[c];
  const Eigen::MatrixXd residual = y - z * beta;
  out.residual_rms = std::sqrt(residual.squaredNorm() /
                               static_cast<double>(std::max<Eigen::Index>(n * y.cols(), 1)));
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
  Eigen::MatrixXd x(data.samples(), n + p);
  x.leftCols(n) = data.xi;
  x.rightCols(p) = data.input;
  std::vector<bool> use(static_cast<std::size_t>(n + p), true);
  for (Eigen::Index j = 0; j < p; ++j) {
    const bool varies = Varies(data.input.col(j));
    use[static_cast<std::size_t>(n + j)] = varies;
    model.identified[static_cast<std::size_t>(j)] = varies;
  }
  const Eigen::MatrixXd accel = data.xi_dot.rightCols(m);
  const Regression full = Fit(x, accel, use);
  model.gain.bottomRows(m) = full.coefficients.bottomRows(p).transpose();
  model.residual_rms = full.residual_rms;
  for (Eigen::Index j = 0; j < p; ++j) use[static_cast<std::size_t>(n + j)] = false;
  model.residual_rms_without_input = Fit(x, accel, use).residual_rms;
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
  Eigen::MatrixXd accel = data.xi_dot.rightCols(m);
  const Eigen::MatrixXd bw = InputRates(data, gain);
  if (bw.size() > 0) accel -= bw.rightCols(m);
  const std::vector<bool> use(static_cast<std::size_t>(n), true);
  const Regression r = Fit(data.xi, accel, use);
  fit.a.topRightCorner(m, m).setIdentity();
  fit.a.bottomRows(m) = r.coefficients.transpose();
  fit.residual_rms = r.residual_rms;
  const Eigen::RowVectorXd mean = accel.colwise().mean();
  const double variance =
      (accel.rowwise() - mean).squaredNorm() / static_cast<double>(accel.rows() * accel.cols());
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
