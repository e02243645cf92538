// Error mode with ė and ë given: nothing is differentiated, and the noise
// floor comes from one local fit at the narrowest window (docs/data.md,
// "Noise floor"). The labelled suite in this mode: suite_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "data/differentiate.h"
#include "lyapcert/dataset.h"

namespace lyapcert {
namespace {

// A damped oscillation and a slow sine with white noise of std 0.02 and
// 0.002 on e; exact ė and ë (noise-free), as from an observer.
RawSeries NoisyWithDerivatives(Eigen::Index n, std::uint64_t seed) {
  RawSeries s;
  s.source = "sim";
  s.axes = {"a", "b"};
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 0.01 * static_cast<double>(n - 1));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0, 0.02);
  s.error.resize(n, 2);
  s.error_rate.resize(n, 2);
  s.error_accel.resize(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = s.time[i];
    const double decay = std::exp(-0.2 * t), c = std::cos(2 * t), sn = std::sin(2 * t);
    s.error(i, 0) = decay * c + gauss(rng);
    s.error_rate(i, 0) = decay * (-0.2 * c - 2 * sn);
    s.error_accel(i, 0) = decay * ((0.04 - 4) * c + 0.8 * sn);
    s.error(i, 1) = 0.5 * std::sin(0.3 * t) + 0.1 * gauss(rng);
    s.error_rate(i, 1) = 0.15 * std::cos(0.3 * t);
    s.error_accel(i, 1) = -0.045 * std::sin(0.3 * t);
  }
  return s;
}

TEST(GivenDerivatives, TakenAsGivenWithTheNarrowestWindow) {
  const RawSeries s = NoisyWithDerivatives(5000, 11);
  const Dataset d = MakeDataset(s);
  EXPECT_EQ(d.xi.leftCols(2), s.error);
  EXPECT_EQ(d.xi.rightCols(2), s.error_rate);
  EXPECT_EQ(d.xi_dot.leftCols(2), s.error_rate);
  EXPECT_EQ(d.xi_dot.rightCols(2), s.error_accel);
  // W0 = 2·degree·h = 6 median steps.
  EXPECT_NEAR(d.smoothing_window, 6 * 0.01, 1e-12);
  LoadOptions o;
  o.smooth_seconds = 0.25;
  EXPECT_EQ(MakeDataset(s, o).smoothing_window, 0.25);
}

TEST(GivenDerivatives, NoiseStdEstimatesWhiteNoise) {
  // Below kNoiseCentres samples every sample is used; above, strided ones.
  for (const Eigen::Index n : {Eigen::Index{3000}, Eigen::Index{60000}}) {
    const Dataset d = MakeDataset(NoisyWithDerivatives(n, 12));
    EXPECT_NEAR(d.noise_std[0], 0.02, 0.002) << n;
    EXPECT_NEAR(d.noise_std[1], 0.002, 0.0002) << n;
  }
}

TEST(GivenDerivatives, NoiseStdAgreesWithTheDifferentiatingPath) {
  // The same e without ė, ë: the window ladder picks a wider window; both
  // residual estimates measure the same σ.
  const RawSeries given = NoisyWithDerivatives(5000, 13);
  RawSeries only_e = given;
  only_e.error_rate.resize(0, 0);
  only_e.error_accel.resize(0, 0);
  const Dataset a = MakeDataset(given);
  const Dataset b = MakeDataset(only_e);
  EXPECT_GT(b.smoothing_window, a.smoothing_window);
  for (Eigen::Index k = 0; k < 2; ++k) {
    EXPECT_NEAR(a.noise_std[k] / b.noise_std[k], 1.0, 0.05) << k;
  }
}

TEST(GivenDerivatives, QuantisedErrorKeepsItsFloor) {
  // An error logged on a 0.5 grid, mostly at rest: the residuals are zero,
  // the floor is the grid's q/sqrt(12).
  const Eigen::Index n = 2000;
  RawSeries s;
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 200);
  s.error.resize(n, 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    s.error(i, 0) = 0.5 * std::round(20 * std::exp(-s.time[i] / 20) * std::cos(s.time[i] / 3));
  }
  s.error_rate = Eigen::MatrixXd::Zero(n, 1);
  s.error_accel = Eigen::MatrixXd::Zero(n, 1);
  const Dataset d = MakeDataset(s);
  EXPECT_GE(d.noise_std[0], 0.5 / std::sqrt(12.0) * (1 - 1e-12));
  EXPECT_LT(d.noise_std[0], 0.5);
}

TEST(ResidualNoiseStd, CubicsHaveNoResidual) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(300, 0, 3).array().square();
  const Eigen::MatrixXd y = (t.array().cube() - 2 * t.array() + 1).matrix();
  const Eigen::VectorXd sigma = data::ResidualNoiseStd(t, y, {{0, 300}}, 0.5, 3, 100);
  EXPECT_LT(sigma[0], 1e-9);
}

TEST(StridedCentres, EvenlySpreadInsideSegments) {
  const std::vector<Eigen::Index> all = data::StridedCentres({{0, 10}, {20, 30}}, 100);
  ASSERT_EQ(all.size(), 20u);
  EXPECT_EQ(all.front(), 0);
  EXPECT_EQ(all[10], 20);
  const std::vector<Eigen::Index> some = data::StridedCentres({{0, 1000}}, 100);
  ASSERT_EQ(some.size(), 100u);
  EXPECT_EQ(some[1] - some[0], 10);
}

}  // namespace
}  // namespace lyapcert
