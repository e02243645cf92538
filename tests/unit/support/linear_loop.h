// Test support: exact trajectories of linear closed loops ξ̇ = Aξ and the
// solution of their Lyapunov equation, for known-answer tests.
#pragma once

#include <Eigen/Dense>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "lyapcert/dataset.h"

namespace lyapcert::testing {

// A = [0 I; −K −D] for m axes.
inline Eigen::MatrixXd ClosedLoop(const Eigen::MatrixXd& k, const Eigen::MatrixXd& d) {
  const Eigen::Index m = k.rows();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  a.topRightCorner(m, m).setIdentity();
  a.bottomLeftCorner(m, m) = -k;
  a.bottomRightCorner(m, m) = -d;
  return a;
}

// The best rate of a quadratic V for ξ̇ = Aξ (A diagonalisable, stable): the
// largest λ with AᵀQ + QA + λQ ≼ 0 for some Q ≻ 0 is 2·min|Re p| over A's
// poles.
inline double BestQuadraticRate(const Eigen::MatrixXd& a) {
  return -2 * Eigen::EigenSolver<Eigen::MatrixXd>(a, false).eigenvalues().real().maxCoeff();
}

// Solves AᵀQ + QA = −P by vectorisation (small n only).
inline Eigen::MatrixXd SolveLyapunov(const Eigen::MatrixXd& a, const Eigen::MatrixXd& p) {
  const Eigen::Index n = a.rows();
  const Eigen::MatrixXd eye = Eigen::MatrixXd::Identity(n, n);
  // vec(AᵀQ + QA) = (I⊗Aᵀ + Aᵀ⊗I) vec(Q), column-major vec.
  Eigen::MatrixXd op = Eigen::MatrixXd::Zero(n * n, n * n);
  for (Eigen::Index c = 0; c < n; ++c) {
    op.block(c * n, c * n, n, n) += a.transpose();
    for (Eigen::Index r = 0; r < n; ++r) op.block(c * n, r * n, n, n) += a(r, c) * eye;
  }
  const Eigen::VectorXd vec_p = Eigen::Map<const Eigen::VectorXd>(p.data(), n * n);
  const Eigen::VectorXd vec_q = op.fullPivLu().solve(-vec_p);
  Eigen::MatrixXd q = Eigen::Map<const Eigen::MatrixXd>(vec_q.data(), n, n);
  return 0.5 * (q + q.transpose());
}

// Exact samples of ξ(t) = e^{At}ξ0 for each initial state, dt apart,
// concatenated as segments; ξ̇ = Aξ exactly; noise_std = 0.
inline Dataset ExactLog(const Eigen::MatrixXd& a, const std::vector<Eigen::VectorXd>& initial,
                        double dt, int steps_per_run, std::vector<std::string> axes) {
  const Eigen::Index n = a.rows();
  const Eigen::Index total = static_cast<Eigen::Index>(initial.size()) * steps_per_run;
  Dataset d;
  d.source = "<exact>";
  d.axes = std::move(axes);
  d.time.resize(total);
  d.xi.resize(total, n);
  d.xi_dot.resize(total, n);
  const Eigen::MatrixXd step = (a * dt).exp();
  Eigen::Index row = 0;
  double t = 0;
  for (const auto& x0 : initial) {
    Eigen::VectorXd x = x0;
    const Eigen::Index begin = row;
    for (int s = 0; s < steps_per_run; ++s, ++row) {
      d.time[row] = t;
      d.xi.row(row) = x.transpose();
      d.xi_dot.row(row) = (a * x).transpose();
      x = step * x;
      t += dt;
    }
    t += 100 * dt;  // a gap between runs
    d.segments.push_back({begin, row});
  }
  d.noise_std = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(d.axes.size()));
  d.smoothing_window = 0;
  return d;
}

}  // namespace lyapcert::testing
