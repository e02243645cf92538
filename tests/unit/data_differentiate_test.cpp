// Local polynomial differentiator: known answers on uneven time stamps.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "data/differentiate.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"

namespace lyapcert {
namespace {

// Uneven time stamps: steps uniform in [0.5, 1.5] x dt.
Eigen::VectorXd UnevenTime(Eigen::Index n, double dt, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(0.5, 1.5);
  Eigen::VectorXd t(n);
  t[0] = 3.0;
  for (Eigen::Index i = 1; i < n; ++i) t[i] = t[i - 1] + dt * jitter(rng);
  return t;
}

double Rms(const Eigen::VectorXd& x) { return std::sqrt(x.squaredNorm() / x.size()); }

TEST(LocalPolynomialDerivatives, RecoversCubicExactlyOnUnevenStamps) {
  const Eigen::VectorXd t = UnevenTime(200, 0.013, 1);
  // y = 2 - 3 t + 0.5 t^2 + 0.25 t^3 with a large offset.
  const Eigen::ArrayXd ta = t.array();
  const Eigen::VectorXd y = 1e4 + 2 - 3 * ta + 0.5 * ta.square() + 0.25 * ta.cube();
  const Eigen::VectorXd dy = -3 + ta + 0.75 * ta.square();
  const Eigen::VectorXd ddy = 1 + 1.5 * ta;
  for (double window : {0.05, 0.2, 1.0, 100.0}) {
    const Eigen::MatrixXd d = LocalPolynomialDerivatives(t, y, {{0, 200}}, window);
    ASSERT_EQ(d.rows(), 200);
    ASSERT_EQ(d.cols(), 3);
    // Round-off only: the fits are exact for cubics, edges included.
    EXPECT_LT((d.col(0) - y).cwiseAbs().maxCoeff(), 1e-9 * 1e4) << window;
    EXPECT_LT((d.col(1) - dy).cwiseAbs().maxCoeff(), 1e-7) << window;
    EXPECT_LT((d.col(2) - ddy).cwiseAbs().maxCoeff(), 1e-5) << window;
  }
}

TEST(LocalPolynomialDerivatives, RecoversCubicAtSparseSamples) {
  // Windows holding fewer than 2·degree+1 samples grow to the nearest ones.
  Eigen::VectorXd t(12);
  t << 0, 0.1, 0.15, 1, 3, 3.2, 7, 7.5, 8, 10, 10.01, 12;
  const Eigen::VectorXd y = (t.array().cube() - 4 * t.array()).matrix();
  const Eigen::MatrixXd d = LocalPolynomialDerivatives(t, y, {{0, 12}}, 0.01);
  const Eigen::VectorXd dy = (3 * t.array().square() - 4).matrix();
  EXPECT_LT((d.col(1) - dy).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((d.col(2) - 6 * t).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(LocalPolynomialDerivatives, NoiseErrorScalesWithNoise) {
  // A sine sampled densely; with a short window the bias is negligible and
  // the derivative error is proportional to the noise level.
  const Eigen::Index n = 4000;
  const Eigen::VectorXd t = UnevenTime(n, 0.01, 2);
  const Eigen::VectorXd clean = t.array().sin().matrix();
  const Eigen::VectorXd dclean = t.array().cos().matrix();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0, 1);
  Eigen::VectorXd noise(n);
  for (Eigen::Index i = 0; i < n; ++i) noise[i] = gauss(rng);
  auto first_error = [&](double sigma) {
    const Eigen::VectorXd y = clean + sigma * noise;
    return Rms(LocalPolynomialDerivatives(t, y, {{0, n}}, 0.2).col(1) - dclean);
  };
  const double big = first_error(1e-2);
  const double small = first_error(1e-3);
  EXPECT_GT(big / small, 9.0);
  EXPECT_LT(big / small, 11.0);
  // Theory for a cubic fit over K ~ 21 samples: error ~ sigma·sqrt(75/(K^3))/dt·2,
  // i.e. a few sigma/W; check the order of magnitude.
  EXPECT_GT(big, 1e-2);
  EXPECT_LT(big, 1.0);
}

TEST(LocalPolynomialDerivatives, BiasShrinksWithWindow) {
  const Eigen::Index n = 2000;
  const Eigen::VectorXd t = UnevenTime(n, 0.005, 4);
  const Eigen::VectorXd y = (3 * t.array()).sin().matrix();
  const Eigen::VectorXd dy = (3 * (3 * t.array()).cos()).matrix();
  const Eigen::VectorXd ddy = (-9 * (3 * t.array()).sin()).matrix();
  const Eigen::MatrixXd wide = LocalPolynomialDerivatives(t, y, {{0, n}}, 0.4);
  const Eigen::MatrixXd narrow = LocalPolynomialDerivatives(t, y, {{0, n}}, 0.2);
  // Cubic fits: slope bias O(W^3) at worst (O(W^4) on symmetric windows),
  // curvature bias O(W^2); halving W must shrink them accordingly.
  EXPECT_GT(Rms(wide.col(1) - dy) / Rms(narrow.col(1) - dy), 7.0);
  EXPECT_GT(Rms(wide.col(2) - ddy) / Rms(narrow.col(2) - ddy), 3.5);
  EXPECT_LT(Rms(narrow.col(1) - dy), 1e-3);
}

TEST(LocalPolynomialDerivatives, NeverDifferentiatesAcrossAGap) {
  // Two cubics with a jump between them: each segment recovered exactly.
  Eigen::VectorXd t(40);
  for (int i = 0; i < 20; ++i) t[i] = 0.1 * i;
  for (int i = 20; i < 40; ++i) t[i] = 10 + 0.1 * (i - 20);
  Eigen::VectorXd y(40), dy(40);
  for (int i = 0; i < 40; ++i) {
    const double x = t[i];
    y[i] = i < 20 ? x * x * x : 500 - 7 * x;
    dy[i] = i < 20 ? 3 * x * x : -7;
  }
  const Eigen::MatrixXd d = LocalPolynomialDerivatives(t, y, {{0, 20}, {20, 40}}, 1.0);
  EXPECT_LT((d.col(1) - dy).cwiseAbs().maxCoeff(), 1e-8);
  // One segment over both pieces is visibly wrong near the jump.
  const Eigen::MatrixXd across = LocalPolynomialDerivatives(t, y, {{0, 40}}, 30.0);
  EXPECT_GT((across.col(1) - dy).cwiseAbs().maxCoeff(), 1.0);
}

TEST(LocalPolynomialDerivatives, LeverageIsTheSelfWeight) {
  // For a least-squares fit over K samples, sum of leverages = parameters;
  // each h_ii here is the self-weight of one local fit, in (0, 1).
  const Eigen::VectorXd t = UnevenTime(100, 0.1, 5);
  const data::LocalFit fit =
      data::FitLocalPolynomial(t, Eigen::MatrixXd::Zero(100, 1), {{0, 100}}, 1.5, 3);
  EXPECT_GT(fit.leverage.minCoeff(), 0.0);
  EXPECT_LT(fit.leverage.maxCoeff(), 1.0);
}

TEST(LocalPolynomialDerivatives, RejectsBadArguments) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(10, 0, 1);
  const Eigen::VectorXd y = Eigen::VectorXd::Zero(10);
  EXPECT_THROW((void)LocalPolynomialDerivatives(t, y, {{0, 10}}, 0.0), InputError);
  EXPECT_THROW((void)LocalPolynomialDerivatives(t, y, {{0, 10}}, 0.5, 1), InputError);
  EXPECT_THROW((void)LocalPolynomialDerivatives(t, y, {{0, 11}}, 0.5), InputError);
  try {
    (void)LocalPolynomialDerivatives(t, y, {{0, 3}}, 0.5);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("segment [0, 3)"), std::string::npos) << e.what();
  }
}

// Damped oscillation (0.5 Hz × `speed`) with noise; the interior error of ė
// for a window.
struct DampedSine {
  Eigen::VectorXd t, y, dy;
  explicit DampedSine(double sigma, double dt, std::uint64_t seed, double speed = 1) {
    const Eigen::Index n = static_cast<Eigen::Index>(20.0 / dt);
    t = UnevenTime(n, dt, seed);
    std::mt19937_64 rng(seed + 100);
    std::normal_distribution<double> gauss(0, sigma);
    const double w = speed * M_PI * std::sqrt(0.99), decay = 0.1 * speed * M_PI;
    y.resize(n);
    dy.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double s = t[i] - t[0], ex = std::exp(-decay * s);
      y[i] = ex * std::sin(w * s) + gauss(rng);
      dy[i] = ex * (w * std::cos(w * s) - decay * std::sin(w * s));
    }
  }
  double InteriorSlopeError(double window) const {
    const Eigen::Index n = t.size(), margin = n / 10;
    const Eigen::MatrixXd d = LocalPolynomialDerivatives(t, y, {{0, n}}, window);
    return Rms((d.col(1) - dy).segment(margin, n - 2 * margin));
  }
};

TEST(SelectWindow, NoisyDataGetsANearOptimalWiderWindow) {
  const DampedSine data(1e-3, 0.01, 6);
  const Eigen::Index n = data.t.size();
  const double chosen = data::SelectWindow(data.t, data.y, {{0, n}}, 3, 0.01);
  EXPECT_GT(chosen, 0.1);  // far wider than the 0.06 s minimum
  double best = std::numeric_limits<double>::infinity();
  for (double w = 0.06; w < 3; w *= 1.25) best = std::min(best, data.InteriorSlopeError(w));
  EXPECT_LT(data.InteriorSlopeError(chosen), 2.0 * best);
}

// A slow axis beside a fast one is not held to the fast one's window: each
// column gets the window it would get alone, and the shared window is the
// narrowest of them.
TEST(SelectWindows, EachAxisGetsTheWindowOfItsOwnTimeScale) {
  const DampedSine fast(1e-3, 0.01, 6, 5.0);
  const DampedSine slow(1e-3, 0.01, 6);
  ASSERT_EQ(fast.t, slow.t);
  const Eigen::Index n = fast.t.size();
  Eigen::MatrixXd both(n, 2);
  both << fast.y, slow.y;
  const Eigen::VectorXd windows = data::SelectWindows(fast.t, both, {{0, n}}, 3, 0.01);
  ASSERT_EQ(windows.size(), 2);
  EXPECT_EQ(windows[0], data::SelectWindow(fast.t, fast.y, {{0, n}}, 3, 0.01));
  EXPECT_EQ(windows[1], data::SelectWindow(slow.t, slow.y, {{0, n}}, 3, 0.01));
  EXPECT_GT(windows[1], 2 * windows[0]);
  const double shared = data::SelectWindow(fast.t, both, {{0, n}}, 3, 0.01);
  EXPECT_EQ(shared, windows.minCoeff());
  // The slow axis's ė is better on its own window than on the shared one.
  EXPECT_LT(slow.InteriorSlopeError(windows[1]), 0.8 * slow.InteriorSlopeError(shared));
}

TEST(SelectWindow, CleanDataGetsTheNarrowestWindow) {
  const DampedSine data(0.0, 0.01, 7);
  const double chosen = data::SelectWindow(data.t, data.y, {{0, data.t.size()}}, 3, 0.01);
  EXPECT_LT(chosen, 0.061 * 1.25 * 1.25);
}

}  // namespace
}  // namespace lyapcert
