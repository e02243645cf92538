// lyapcert benchmarks — synthetic data shared by the *_bench.cpp files.
//
// Exact trajectories of a stable, decoupled linear loop ë_k = −ω_k² e_k −
// 2ζ_kω_k ė_k (closed-form solution, so derivatives are exact), restarted
// every `trajectory_seconds` from a seeded random initial condition, plus
// seeded white noise on every column. Everything is deterministic.
#pragma once

#include <Eigen/Core>
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "lyapcert/dataset.h"

namespace lyapcert::bench {

inline constexpr double kSamplePeriod = 0.01;       // s
inline constexpr double kTrajectorySeconds = 10.0;  // s between restarts
inline constexpr double kNoise = 1e-3;              // std of the added noise

struct Axis {
  double omega = 1;  // natural frequency, rad/s
  double zeta = 0.5;
};

// Axis k of m: a spread of frequencies and dampings, all underdamped.
inline Axis AxisParameters(int k) { return {2.0 + 0.7 * k, 0.3 + 0.05 * k}; }

// Box–Muller, so the data does not depend on the standard library.
inline double Normal(std::mt19937_64& rng) {
  constexpr double kUnit = 0x1.0p-53;
  const double u1 = (static_cast<double>(rng() >> 11) + 1.0) * kUnit;
  const double u2 = static_cast<double>(rng() >> 11) * kUnit;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

// e(t), ė(t), ë(t) of one underdamped axis from (e0, ė0).
inline void Exact(const Axis& a, double e0, double v0, double t, double* e, double* v,
                  double* acc) {
  const double alpha = a.zeta * a.omega;
  const double wd = a.omega * std::sqrt(1.0 - a.zeta * a.zeta);
  const double ca = e0;
  const double cb = (v0 + alpha * e0) / wd;
  const double decay = std::exp(-alpha * t);
  const double c = std::cos(wd * t);
  const double s = std::sin(wd * t);
  *e = decay * (ca * c + cb * s);
  *v = decay * ((-alpha * ca + wd * cb) * c + (-alpha * cb - wd * ca) * s);
  *acc = -a.omega * a.omega * (*e) - 2.0 * alpha * (*v);
}

// A Dataset of `samples` samples and `axes` axes (n = 2·axes) with exact
// derivatives plus noise: ready for the learner and the verifier.
inline Dataset LinearLoopDataset(Eigen::Index samples, int axes, std::uint64_t seed = 7) {
  Dataset d;
  d.source = "synthetic";
  for (int k = 0; k < axes; ++k) d.axes.push_back("axis" + std::to_string(k));
  d.time.resize(samples);
  d.xi.resize(samples, 2 * axes);
  d.xi_dot.resize(samples, 2 * axes);
  std::mt19937_64 initial_rng(seed);
  std::mt19937_64 noise_rng(seed ^ 0x9E3779B97F4A7C15ULL);
  const auto per_trajectory = static_cast<Eigen::Index>(kTrajectorySeconds / kSamplePeriod);
  std::vector<double> e0(static_cast<std::size_t>(axes)), v0(static_cast<std::size_t>(axes));
  for (Eigen::Index i = 0; i < samples; ++i) {
    const Eigen::Index local = i % per_trajectory;
    if (local == 0) {
      for (int k = 0; k < axes; ++k) {
        e0[static_cast<std::size_t>(k)] = Normal(initial_rng);
        v0[static_cast<std::size_t>(k)] = Normal(initial_rng);
      }
    }
    d.time[i] = static_cast<double>(i) * kSamplePeriod;
    const double t = static_cast<double>(local) * kSamplePeriod;
    for (int k = 0; k < axes; ++k) {
      double e, v, acc;
      Exact(AxisParameters(k), e0[static_cast<std::size_t>(k)], v0[static_cast<std::size_t>(k)], t,
            &e, &v, &acc);
      d.xi(i, k) = e + kNoise * Normal(noise_rng);
      d.xi(i, axes + k) = v + kNoise * Normal(noise_rng);
      d.xi_dot(i, k) = d.xi(i, axes + k);
      d.xi_dot(i, axes + k) = acc + kNoise * Normal(noise_rng);
    }
  }
  d.noise_std = Eigen::VectorXd::Constant(axes, kNoise);
  d.segments.push_back({0, samples});
  d.smoothing_window = 5 * kSamplePeriod;
  d.rows_read = static_cast<std::size_t>(samples);
  return d;
}

// P solving AᵀP + PA = −I for A = [0 I; −K −D] of the loop: the known
// Lyapunov certificate (Kronecker form; n ≤ 12 keeps it small).
inline Eigen::MatrixXd LyapunovQ(int axes) {
  const int n = 2 * axes;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0; k < axes; ++k) {
    const Axis p = AxisParameters(k);
    a(k, axes + k) = 1;
    a(axes + k, k) = -p.omega * p.omega;
    a(axes + k, axes + k) = -2 * p.zeta * p.omega;
  }
  const Eigen::MatrixXd id = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd system = Eigen::MatrixXd::Zero(n * n, n * n);
  // vec(AᵀP + PA) = (I⊗Aᵀ + Aᵀ⊗I) vec(P).
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      system.block(i * n, j * n, n, n) += id(i, j) * a.transpose();
      system.block(i * n, j * n, n, n) += a(j, i) * id;
    }
  }
  const Eigen::VectorXd rhs = -Eigen::Map<const Eigen::VectorXd>(id.data(), n * n);
  const Eigen::VectorXd p = system.partialPivLu().solve(rhs);
  Eigen::MatrixXd q = Eigen::Map<const Eigen::MatrixXd>(p.data(), n, n);
  return 0.5 * (q + q.transpose());
}

}  // namespace lyapcert::bench
