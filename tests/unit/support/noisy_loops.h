// Test and benchmark support: the noisy linear loops of docs/verdict.md's
// rate table — ë = −K e − D ė logged from positions with σ = 0.01 sensor
// noise and six reference steps of 1–1.5 spread over 2,400 samples — and
// their best quadratic rate, the known answer the reported rate is held to.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <random>
#include <string>
#include <vector>

#include "linear_loop.h"  // this directory
#include "lyapcert/simulate.h"

namespace lyapcert::testing {

struct NoisyLoop {
  std::string name;
  Eigen::MatrixXd k;
  Eigen::MatrixXd d;
};

inline Eigen::MatrixXd DiagonalOf(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double e : v) x[i++] = e;
  return x.asDiagonal();
}

inline std::vector<NoisyLoop> NoisyLoops() {
  Eigen::MatrixXd coupled_k(2, 2);
  coupled_k << 4, 0.5, 0.5, 3;
  return {
      {"1 axis 4, 2 (zeta 0.5)", DiagonalOf({4}), DiagonalOf({2})},
      {"1 axis 100, 12", DiagonalOf({100}), DiagonalOf({12})},
      {"1 axis 0.0025, 0.05", DiagonalOf({0.0025}), DiagonalOf({0.05})},
      {"1 axis 2, 3 (real poles)", DiagonalOf({2}), DiagonalOf({3})},
      {"1 axis 1, 0.2 (zeta 0.1)", DiagonalOf({1}), DiagonalOf({0.2})},
      {"2 axes 4, 9 / 2, 1", DiagonalOf({4, 9}), DiagonalOf({2, 1})},
      {"2 axes coupled (K 4, 3, off-diagonal 0.5; D 2.5, 2)", coupled_k, DiagonalOf({2.5, 2})},
      {"3 axes 100, 4, 1 / 10, 2, 1.6", DiagonalOf({100, 4, 1}), DiagonalOf({10, 2, 1.6})},
  };
}

// The best rate of any quadratic V for the loop: 2·min|Re p| over the poles
// of A = [0 I; −K −D].
inline double BestRate(const NoisyLoop& loop) {
  return BestQuadraticRate(ClosedLoop(loop.k, loop.d));
}

// Six steps (alternating sign, axis j mod m), the first `offset` of a step
// interval after the start; each has 12/best time units (at least 3) to
// settle: e^{-6} of V.
inline SimulationSpec NoisyStepSpec(const NoisyLoop& loop, std::uint64_t seed, double offset) {
  const Eigen::Index m = loop.k.rows();
  const double best = BestRate(loop);
  SimulationSpec spec;
  spec.name = loop.name;
  spec.axes.clear();
  for (Eigen::Index i = 0; i < m; ++i) spec.axes.push_back("x" + std::to_string(i));
  spec.stiffness = loop.k;
  spec.damping = loop.d;
  constexpr int kSteps = 6;
  spec.duration = kSteps * std::max(12 / best, 3.0);
  spec.sample_period = spec.duration / 2400;
  spec.sensor_noise = 0.01;
  spec.seed = seed;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> size(1.0, 1.5);
  for (int j = 0; j < kSteps; ++j) {
    const double sign = j % 2 == 0 ? 1 : -1;
    spec.steps.push_back(
        {spec.duration * (j + offset) / kSteps, static_cast<int>(j % m), sign * size(rng)});
  }
  return spec;
}

}  // namespace lyapcert::testing
