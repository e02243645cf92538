// MakeDataset: the in-memory path shares validation, segmentation,
// differentiation and the noise estimate with LoadCsv.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "data/build.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"

namespace lyapcert {
namespace {

#define EXPECT_HAS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)

RawSeries Cubic(Eigen::Index n) {
  RawSeries s;
  s.source = "sim";
  s.axes = {"q"};
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 0.01 * static_cast<double>(n - 1));
  s.error = (s.time.array().cube() - s.time.array()).matrix();
  return s;
}

std::string ErrorOf(const RawSeries& s, const LoadOptions& o = {}) {
  try {
    (void)MakeDataset(s, o);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

TEST(MakeDataset, ErrorModeLayout) {
  const Dataset d = MakeDataset(Cubic(50));
  ASSERT_EQ(d.samples(), 50);
  ASSERT_EQ(d.dimension(), 2);
  EXPECT_EQ(d.source, "sim");
  EXPECT_EQ(d.rows_read, 50u);
  for (Eigen::Index i = 0; i < 50; ++i) {
    const double t = d.time[i];
    EXPECT_EQ(d.xi(i, 0), t * t * t - t);
    EXPECT_NEAR(d.xi(i, 1), 3 * t * t - 1, 1e-8);
    EXPECT_EQ(d.xi_dot(i, 0), d.xi(i, 1));
    EXPECT_NEAR(d.xi_dot(i, 1), 6 * t, 1e-6);
  }
  EXPECT_EQ(d.reference.size(), 0);
  EXPECT_TRUE(d.input_sha256.empty());
}

TEST(MakeDataset, PositionsModeKeepsReferenceAndState) {
  RawSeries s;
  s.time = Eigen::VectorXd::LinSpaced(30, 0, 2.9);
  s.reference = Eigen::MatrixXd::Constant(30, 2, 2.0);
  s.state.resize(30, 2);
  s.state.col(0) = s.time;
  s.state.col(1) = s.time.array().square().matrix();
  s.axes = {"a", "b"};
  const Dataset d = MakeDataset(s);
  ASSERT_EQ(d.xi.cols(), 4);
  EXPECT_EQ(d.reference, s.reference);
  EXPECT_EQ(d.state, s.state);
  EXPECT_NEAR(d.xi(10, 1), 1.0, 1e-9);       // e_b = 2 - t^2 at t = 1
  EXPECT_NEAR(d.xi(10, 3), -2.0, 1e-9);      // ė_b = -2t
  EXPECT_NEAR(d.xi_dot(10, 3), -2.0, 1e-8);  // ë_b
  EXPECT_NEAR(d.xi_dot(10, 2), 0.0, 1e-8);   // ë_a
}

TEST(MakeDataset, RowMessagesNameTheRow) {
  RawSeries s = Cubic(20);
  s.error(6, 0) = std::nan("");
  EXPECT_HAS(ErrorOf(s), "sim, column 'error q': row 7: NaN");
  s.error(6, 0) = INFINITY;
  EXPECT_HAS(ErrorOf(s), "sim, column 'error q': row 7: infinite value");
  s = Cubic(20);
  s.time[9] = s.time[8];
  EXPECT_HAS(ErrorOf(s), "sim, column 'time': row 10: repeated time stamp");
  s.time[9] = s.time[8] - 1;
  EXPECT_HAS(ErrorOf(s), "row 10: time goes backwards");
}

TEST(MakeDataset, ShapeMismatches) {
  RawSeries s = Cubic(20);
  s.error_rate = Eigen::MatrixXd::Zero(19, 1);
  EXPECT_HAS(ErrorOf(s), "error_rate is 19 x 1, expected 20 x 1");
  s = Cubic(20);
  s.reference = Eigen::MatrixXd::Zero(20, 1);
  EXPECT_HAS(ErrorOf(s), "not both");
  s = Cubic(20);
  s.axes = {"a", "b"};
  EXPECT_HAS(ErrorOf(s), "2 axis names for 1 axes");
  s = Cubic(20);
  s.error.resize(0, 0);
  EXPECT_HAS(ErrorOf(s), "no axes");
}

TEST(MakeDataset, BadOptions) {
  LoadOptions o;
  o.gap_factor = 1.0;
  EXPECT_HAS(ErrorOf(Cubic(20), o), "gap_factor must be > 1");
  o = {};
  o.smooth_seconds = -1;
  EXPECT_HAS(ErrorOf(Cubic(20), o), "smooth_seconds must be a positive time");
  o = {};
  o.axis_smooth_seconds = {0.1, -1};
  EXPECT_HAS(ErrorOf(Cubic(20), o), "every axis window must be a positive time, got -1");
  o = {};
  o.from = 2;
  o.to = 1;
  EXPECT_HAS(ErrorOf(Cubic(20), o), "empty time window");
}

TEST(MakeDataset, SkipBadRowsAndWindow) {
  RawSeries s = Cubic(100);
  s.error(3, 0) = std::nan("");
  s.time[5] = INFINITY;
  LoadOptions o;
  o.skip_bad_rows = true;
  o.from = 0.02;
  o.to = 0.9;
  const Dataset d = MakeDataset(s, o);
  EXPECT_EQ(d.rows_read, 100u);
  EXPECT_EQ(d.rows_skipped, 2u);
  EXPECT_EQ(d.rows_outside_window, 11u);  // rows 0, 1 and 91..99
  EXPECT_EQ(d.samples(), 87);
}

TEST(MakeDataset, SmoothSecondsOverrides) {
  LoadOptions o;
  o.smooth_seconds = 0.25;
  EXPECT_EQ(MakeDataset(Cubic(100), o).smoothing_window, 0.25);
}

// Errors of two axes, 50 s at 100 Hz: signal_k(t) plus white noise of std
// sigma_k.
template <typename Signal0, typename Signal1>
RawSeries TwoNoisyAxes(std::uint64_t seed, Signal0 signal0, double sigma0, Signal1 signal1,
                       double sigma1) {
  const Eigen::Index n = 5000;
  RawSeries s;
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 50);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  s.error.resize(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = s.time[i];
    s.error(i, 0) = signal0(t) + sigma0 * gauss(rng);
    s.error(i, 1) = signal1(t) + sigma1 * gauss(rng);
  }
  return s;
}

// A fast and a slow axis under the same noise.
RawSeries FastAndSlowAxes() {
  return TwoNoisyAxes(
      12, [](double t) { return std::exp(-0.5 * t) * std::cos(5 * t); }, 0.01,
      [](double t) { return std::exp(-0.05 * t) * std::cos(0.5 * t); }, 0.01);
}

// Each axis is differentiated on its own window (docs/data.md); the widest
// is the dataset's smoothing_window. smooth_seconds sets every axis's; the
// windows kept by the monitor (axis_smooth_seconds) give the same dataset.
TEST(MakeDataset, EachAxisHasItsOwnWindow) {
  const RawSeries s = FastAndSlowAxes();
  const Dataset d = MakeDataset(s);
  ASSERT_EQ(d.axis_windows.size(), 2u);
  EXPECT_GT(d.axis_windows[1], 2 * d.axis_windows[0]);
  EXPECT_EQ(d.smoothing_window, d.axis_windows[1]);

  LoadOptions kept;
  kept.axis_smooth_seconds = d.axis_windows;
  const Dataset again = MakeDataset(s, kept);
  EXPECT_EQ(again.axis_windows, d.axis_windows);
  EXPECT_EQ(again.xi, d.xi);
  EXPECT_EQ(again.xi_dot, d.xi_dot);

  LoadOptions fixed;
  fixed.smooth_seconds = 0.25;
  fixed.axis_smooth_seconds = d.axis_windows;  // smooth_seconds wins
  EXPECT_EQ(MakeDataset(s, fixed).axis_windows, std::vector<double>({0.25, 0.25}));
}

// From errors with a given input, the input is fitted on the window of the
// errors it drives: one window for all axes.
TEST(MakeDataset, GivenInputsFromErrorsShareOneWindow) {
  RawSeries s = FastAndSlowAxes();
  s.input = Eigen::MatrixXd::Zero(s.time.size(), 1);
  s.input.col(0) = s.time.array().sin().matrix();
  s.input_names = {"u"};
  const Dataset d = MakeDataset(s);
  ASSERT_EQ(d.axis_windows.size(), 2u);
  EXPECT_EQ(d.axis_windows[0], d.axis_windows[1]);
}

TEST(MakeDataset, GivenRateDifferentiatedForAccel) {
  RawSeries s = Cubic(60);
  s.error_rate = (3 * s.time.array().square() - 1).matrix();
  const Dataset d = MakeDataset(s);
  EXPECT_EQ(d.xi.col(1), s.error_rate.col(0));
  EXPECT_NEAR((d.xi_dot.col(1) - 6 * d.time).cwiseAbs().maxCoeff(), 0.0, 1e-7);
  s.error_accel = Eigen::MatrixXd::Constant(60, 1, 42.0);
  EXPECT_EQ(MakeDataset(s).xi_dot(5, 1), 42.0);
}

TEST(MakeDataset, NoiseStdEstimatesWhiteNoise) {
  const RawSeries s = TwoNoisyAxes(
      11, [](double t) { return std::exp(-0.2 * t) * std::cos(2 * t); }, 0.02,
      [](double t) { return 0.5 * std::sin(0.3 * t); }, 0.002);
  const Dataset d = MakeDataset(s);
  EXPECT_NEAR(d.noise_std[0], 0.02, 0.002);
  EXPECT_NEAR(d.noise_std[1], 0.002, 0.0002);
  EXPECT_GT(d.smoothing_window, 10 * 6 * 0.01);  // noise widens the window
}

TEST(MakeDataset, QuantisedDataHasANoiseFloor) {
  // Altitude in 25 ft steps around a constant setpoint, mostly level.
  const Eigen::Index n = 600;
  RawSeries s;
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 6000);
  s.reference = Eigen::MatrixXd::Constant(n, 1, 35000);
  s.state.resize(n, 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double alt = 35000 + 300 * std::exp(-s.time[i] / 600) * std::cos(s.time[i] / 200);
    s.state(i, 0) = 25 * std::round(alt / 25);
  }
  EXPECT_EQ(data::QuantisationStep(s.state.col(0)), 25.0);
  const Dataset d = MakeDataset(s);
  EXPECT_GE(d.noise_std[0], 25 / std::sqrt(12.0) * (1 - 1e-12));
  EXPECT_LT(d.noise_std[0], 25.0);
}

// The same sensor logged as errors e = r − x around a setpoint step that is
// not a whole number of quanta (2,412.7 ft): e's grid moves at the step, so
// the series as a whole is on no grid, but every change other than the
// step's is on x's 25 ft grid.
TEST(MakeDataset, AQuantisedErrorKeepsItsGridAcrossASetpointStep) {
  const Eigen::Index n = 80;
  RawSeries s;
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 2400);
  s.error.resize(n, 1);
  constexpr double kStep = 2412.7;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = s.time[i] - 120;
    const double r = t < 0 ? 33000 : 33000 + kStep;
    const double alt =
        t < 0 ? 33000 : 33000 + kStep * (1 - std::exp(-t / 150) * (1 + t / 150));  // critical
    s.error(i, 0) = r - 25 * std::round(alt / 25);
  }
  EXPECT_EQ(data::QuantisationStep(s.error.col(0)), 0.0);
  const Dataset d = MakeDataset(s);
  EXPECT_EQ(d.jumps, 1U);
  EXPECT_GE(d.noise_std[0], 25 / std::sqrt(12.0) * (1 - 1e-12));
  // Unquantised, with 0.5 ft of noise, the same error is on no grid: its
  // floor is the noise's.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0, 0.5);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = s.time[i] - 120;
    s.error(i, 0) = t < 0 ? 0 : kStep * std::exp(-t / 150) * (1 + t / 150);
    s.error(i, 0) += gauss(rng);
  }
  EXPECT_LT(MakeDataset(s).noise_std[0], 2.0);
}

// e(τ) of a PD loop on the error (ωn, ζ) τ ≥ 0 after a setpoint step Δ from
// rest: the free response from e = Δ and, the derivative kick, ė = −kd·Δ
// (kd = 2ζωn).
double KickedStepResponse(double wn, double zeta, double step, double tau) {
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  const double rate0 = -2 * zeta * wn * step;
  const double b = (rate0 + zeta * wn * step) / wd;
  return std::exp(-zeta * wn * tau) * (step * std::cos(wd * tau) + b * std::sin(wd * tau));
}

// A stiff joint (ωn 80 rad/s, ζ 0.7) under a PD on the error, logged at
// 500 Hz as errors: at each setpoint step e jumps by Δ and the derivative
// kick sets ė = −kd·Δ at once, so e's next change is kd·h ≈ 0.2 of the
// jump. Each step is a jump, and the fit after it is the step response's.
TEST(MakeDataset, AStepFollowedByADerivativeKickIsAJump) {
  constexpr double kWn = 80;
  constexpr double kZeta = 0.7;
  constexpr double kKd = 2 * kZeta * kWn;
  constexpr double kStep = 0.06;
  const Eigen::Index n = 2000;
  RawSeries s;
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 0.002 * static_cast<double>(n - 1));
  s.error.resize(n, 1);
  const std::vector<double> steps = {0.9, 2.1, 3.3};
  // e(t) after the last step at t0: its kicked response plus what is left of
  // the earlier ones (linear: ė(t0+) = ė(t0−) − kd·Δ).
  const auto response = [&](double tau) { return KickedStepResponse(kWn, kZeta, kStep, tau); };
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0, 1e-5);
  for (Eigen::Index i = 0; i < n; ++i) {
    double e = 0;
    for (double t0 : steps) {  // linear: the sum of each step's response
      if (s.time[i] >= t0 - 1e-9) e += response(s.time[i] - t0);
    }
    s.error(i, 0) = e + gauss(rng);
  }
  const Dataset d = MakeDataset(s);
  EXPECT_EQ(d.jumps, steps.size());
  ASSERT_EQ(d.jump_starts.size(), steps.size());
  for (std::size_t j = 0; j < steps.size(); ++j) {
    EXPECT_NEAR(d.time[d.jump_starts[j]], steps[j], 1e-6);
    // Three samples on, ė is the kicked response's, not a fit across the jump.
    const Eigen::Index i = d.jump_starts[j] + 3;
    double rate = 0;
    for (double t0 : steps) {
      if (d.time[i] < t0) continue;
      const double tau = d.time[i] - t0;
      const double h = 1e-7;
      rate += (response(tau + h) - response(tau - h)) / (2 * h);
    }
    EXPECT_NEAR(d.xi(i, 1), rate, 0.05 * kKd * kStep) << "step " << j;
  }
}

// A loop sampled slowly against its PD's kick: ωn 0.06 rad/s, ζ 0.8, a sample
// every 5 s, so kd·h = 0.48 and e's change after a 1,000-unit step is half
// the step's. From rest (the change before is the noise's) that is a jump.
TEST(MakeDataset, AStepFromRestIsAJumpWhenTheKickHalvesTheNextChange) {
  constexpr double kWn = 0.06;
  constexpr double kZeta = 0.8;
  constexpr double kStep = 1000;
  const Eigen::Index n = 120;
  const double t0 = 200;
  RawSeries s;
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 5.0 * static_cast<double>(n - 1));
  s.error.resize(n, 1);
  std::mt19937_64 rng(2);
  std::normal_distribution<double> gauss(0, 1.0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double tau = s.time[i] - t0;
    const double e = tau < 0 ? 0.0 : KickedStepResponse(kWn, kZeta, kStep, tau);
    s.error(i, 0) = e + gauss(rng);
  }
  const Eigen::Index at = 40;                                    // t = 200
  ASSERT_GT(s.error(at + 1, 0) - s.error(at, 0), -kStep / 1.5);  // the next change: over 1/2.5
  ASSERT_LT(s.error(at + 1, 0) - s.error(at, 0), -kStep / 2.5);
  const Dataset d = MakeDataset(s);
  ASSERT_EQ(d.jump_starts.size(), 1u);
  EXPECT_EQ(d.time[d.jump_starts[0]], t0);
}

// A slow altitude hold (1 Hz, ωn 0.03 rad/s) logged as errors under 3 ft of
// noise, its setpoint stepping by 30 ft: about 6 × the typical change of e
// (mostly noise), not 20 ×. Each step is still a jump; the noise alone, with
// its changes as large as 20 ft here and there, makes none.
TEST(MakeDataset, ASmallStepUnderNoiseIsAJump) {
  constexpr double kWn = 0.03;
  constexpr double kZeta = 0.8;
  const Eigen::Index n = 3600;
  const std::vector<double> steps = {900, 2100};
  constexpr double kStep = -30;
  RawSeries s;
  s.time = Eigen::VectorXd::LinSpaced(n, 0, static_cast<double>(n - 1));
  s.error.resize(n, 1);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0, 3.0);
  for (Eigen::Index i = 0; i < n; ++i) {
    double e = 0;
    for (double t0 : steps) {
      const double tau = s.time[i] - t0;
      if (tau >= 0) e += KickedStepResponse(kWn, kZeta, kStep, tau);
    }
    s.error(i, 0) = e + gauss(rng);
  }
  const Dataset d = MakeDataset(s);
  ASSERT_EQ(d.jump_starts.size(), steps.size());
  for (std::size_t j = 0; j < steps.size(); ++j) EXPECT_EQ(d.time[d.jump_starts[j]], steps[j]);
  for (Eigen::Index i = 0; i < n; ++i) s.error(i, 0) = gauss(rng);
  EXPECT_EQ(MakeDataset(s).jumps, 0u);
}

// A setpoint through a first-order filter starts at its full rate: r is
// continuous but ṙ jumps from 0 to Δ/τ. The reference's fit is split at each
// start, so its rate is 0 up to it and the filter's after it (a fit across
// it showed a rising rate before the reference moved).
TEST(MakeDataset, AFilteredStepsRateJumpIsAKinkNoFitStraddles) {
  constexpr double kTau = 0.4;
  constexpr double kStep = 1.5;
  const Eigen::Index n = 1200;
  const std::vector<double> starts = {2, 6, 9.5};
  RawSeries s;
  s.axes = {"x"};
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 0.01 * static_cast<double>(n - 1));
  s.reference.resize(n, 1);
  s.state.resize(n, 1);
  const auto filtered = [&](double t, bool rate) {
    double value = 0;
    for (std::size_t j = 0; j < starts.size(); ++j) {
      const double sign = j % 2 == 0 ? 1 : -1;
      if (t < starts[j]) continue;
      const double decay = std::exp(-(t - starts[j]) / kTau);
      value += sign * kStep * (rate ? decay / kTau : 1 - decay);
    }
    return value;
  };
  std::mt19937_64 rng(9);
  std::normal_distribution<double> gauss(0, 1e-3);
  for (Eigen::Index i = 0; i < n; ++i) {
    s.reference(i, 0) = filtered(s.time[i], false);
    s.state(i, 0) = 0.5 * std::sin(0.7 * s.time[i]) + gauss(rng);
  }
  const Dataset d = MakeDataset(s);
  EXPECT_EQ(d.jumps, 0U);
  EXPECT_EQ(d.kinks, starts.size());
  ASSERT_EQ(d.input_names.front(), "x.rate");
  for (const double t0 : starts) {
    const auto i0 = static_cast<Eigen::Index>(std::lround(t0 / 0.01));
    for (Eigen::Index i = i0 - 3; i <= i0 + 3; ++i) {
      if (i == i0) continue;  // the vertex: either side's rate
      EXPECT_NEAR(d.input(i, 0), filtered(d.time[i], true), 0.01 * kStep / kTau)
          << "t = " << d.time[i];
    }
  }
}

// Acceleration-limited moves (ṙ continuous, r̈ stepping between ±a and 0),
// logged with ten digits, and a slow ramp on a 0.01 grid have no kink.
TEST(MakeDataset, SmoothOrQuantisedMovesHaveNoKink) {
  const Eigen::Index n = 2000;
  RawSeries s;
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 0.02 * static_cast<double>(n - 1));
  s.reference.resize(n, 1);
  s.state.resize(n, 1);
  const auto trapezoid = [](double t) {  // 1.5 in 2 s: a = 1 for 0.5 s, v = 0.5 ... up to 3.5 s
    const double tau = std::clamp(t - 5, 0.0, 3.5);
    if (tau < 0.5) return 0.5 * tau * tau;
    if (tau < 3) return 0.125 + 0.5 * (tau - 0.5);
    return 1.5 - 0.5 * (3.5 - tau) * (3.5 - tau);
  };
  for (Eigen::Index i = 0; i < n; ++i) {
    std::array<char, 32> text{};
    std::snprintf(text.data(), text.size(), "%.10g", trapezoid(s.time[i]));  // a CSV's digits
    const double rounded = std::strtod(text.data(), nullptr);
    s.reference(i, 0) = rounded;
    s.state(i, 0) = rounded * 0.9;
  }
  EXPECT_EQ(MakeDataset(s).kinks, 0U);
  for (Eigen::Index i = 0; i < n; ++i) {
    s.reference(i, 0) = 0.01 * std::round(0.3 * s.time[i] / 0.01);
    s.state(i, 0) = 0.3 * s.time[i];
  }
  EXPECT_EQ(MakeDataset(s).kinks, 0U);
}

TEST(MakeDataset, SetpointStepsAreNotANoiseFloor) {
  // A reference with three unit steps; the state tracks it smoothly with
  // tiny noise. The steps must not become a 1/sqrt(12) noise floor.
  const Eigen::Index n = 3000;
  RawSeries s;
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 30);
  s.reference.resize(n, 1);
  s.state.resize(n, 1);
  std::mt19937_64 rng(13);
  std::normal_distribution<double> gauss(0, 1e-4);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = s.time[i];
    const double level = std::floor(t / 10);
    s.reference(i, 0) = level;
    s.state(i, 0) = level - std::exp(-(t - 10 * level)) * (level > 0 ? 1 : 0) + gauss(rng);
  }
  // The grid is the state's (a reference steps by command); the state moves.
  EXPECT_EQ(data::QuantisationStep(s.state.col(0)), 0.0);
  const Dataset d = MakeDataset(s);
  EXPECT_LT(d.noise_std[0], 1e-3);
}

// A window of an ADS-B-like log that sat on one 25 ft level but for a single
// one-level change: no grid shows, so the floor is 0 — unless the resolution
// is given (the monitor passes the one its stream has shown).
TEST(MakeDataset, AGivenResolutionIsTheNoiseFloorsLeastValue) {
  const Eigen::Index n = 20;
  RawSeries s;
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 900);
  s.reference = Eigen::MatrixXd::Constant(n, 1, 36000);
  s.state = Eigen::MatrixXd::Constant(n, 1, 36000);
  s.state(n - 1, 0) = 35975;
  EXPECT_EQ(data::QuantisationStep(s.state.col(0)), 0.0);
  EXPECT_EQ(MakeDataset(s).noise_std[0], 0.0);
  LoadOptions given;
  given.resolution = {25};
  EXPECT_NEAR(MakeDataset(s, given).noise_std[0], 25 / std::sqrt(12.0), 1e-12);
  // One value per axis is accepted; others are errors naming the option.
  given.resolution = {25, 25};
  EXPECT_NE(ErrorOf(s, given).find("expected one value or one per axis (1), got 2"),
            std::string::npos);
  given.resolution = {-1};
  EXPECT_NE(ErrorOf(s, given).find("column 'resolution'"), std::string::npos) << ErrorOf(s, given);
  given.resolution = {std::numeric_limits<double>::quiet_NaN()};
  EXPECT_NE(ErrorOf(s, given).find("must be a finite step >= 0"), std::string::npos);
}

// The rule on kept changes is the rule on the series they came from.
TEST(QuantisationStep, TheRuleOnChangesIsTheRuleOnTheSeries) {
  std::mt19937_64 rng(14);
  std::uniform_int_distribution<int> level(-3, 3);
  Eigen::VectorXd x(400);
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = 0.5 * level(rng);
  std::vector<double> changes;
  for (Eigen::Index i = 1; i < x.size(); ++i) {
    if (x[i] != x[i - 1]) changes.push_back(std::abs(x[i] - x[i - 1]));
  }
  const auto each = [&](const auto& visit) {
    for (double d : changes) visit(d);
  };
  EXPECT_EQ(data::QuantisationStep(x), 0.5);
  EXPECT_EQ(data::QuantumOfChanges(each, static_cast<std::size_t>(x.size() - 1)), 0.5);
}

// An altitude descending through 25 ft levels at 50-350 ft per position has
// no change of one level: the step is the largest fraction of the smallest
// change that every change is a multiple of.
TEST(QuantisationStep, AGridFinerThanEveryChangeIsFound) {
  std::mt19937_64 rng(15);
  std::uniform_int_distribution<int> levels(2, 14);
  Eigen::VectorXd x(200);
  x[0] = 36000;
  for (Eigen::Index i = 1; i < x.size(); ++i) x[i] = x[i - 1] - 25.0 * levels(rng);
  EXPECT_EQ(data::QuantisationStep(x), 25.0);
  // Every change a multiple of 50: the log cannot tell a 25 ft grid from 50.
  for (Eigen::Index i = 1; i < x.size(); ++i) x[i] = x[i - 1] - 50.0 * levels(rng);
  EXPECT_EQ(data::QuantisationStep(x), 50.0);
  // Changes of 5/7 of each other: no fraction up to a quarter fits.
  for (Eigen::Index i = 1; i < x.size(); ++i) x[i] = x[i - 1] - (i % 2 == 0 ? 5.0 : 7.0);
  EXPECT_EQ(data::QuantisationStep(x), 0.0);
}

TEST(QuantisationStep, ContinuousDataIsNotQuantised) {
  std::mt19937_64 rng(12);
  std::normal_distribution<double> gauss(0, 1);
  Eigen::VectorXd x(1000);
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = gauss(rng);
  EXPECT_EQ(data::QuantisationStep(x), 0.0);
  EXPECT_EQ(data::QuantisationStep(Eigen::VectorXd::Constant(10, 3.0)), 0.0);
}

TEST(MakeDataset, GapsSplitAndShortSegmentsAreDropped) {
  RawSeries s = Cubic(60);
  // Gaps after rows 19 and 24: the 5-sample piece between them is dropped.
  for (Eigen::Index i = 20; i < 60; ++i) s.time[i] += 1.0;
  for (Eigen::Index i = 25; i < 60; ++i) s.time[i] += 1.0;
  const Dataset d = MakeDataset(s);
  ASSERT_EQ(d.segments.size(), 2u);
  EXPECT_EQ(d.segments[0].end, 20);
  EXPECT_EQ(d.segments[1].begin, 20);
  EXPECT_EQ(d.segments[1].end, 55);
  EXPECT_EQ(d.samples_dropped_short_segments, 5u);
  // No fit spans a gap: e = t^3 - t sampled on the shifted times is not a
  // cubic of the new time, but each piece is exact for its own stamps only
  // if no fit mixes pieces; check ė against the values on each side.
  const Eigen::Index last = d.segments[0].end - 1;
  EXPECT_NEAR(d.xi(last, 1), 3 * d.time[last] * d.time[last] - 1, 1e-7);
}

TEST(MakeDataset, TooFewAfterDroppingShortSegments) {
  RawSeries s = Cubic(21);
  for (Eigen::Index i = 7; i < 21; ++i) s.time[i] += 1.0;
  for (Eigen::Index i = 14; i < 21; ++i) s.time[i] += 1.0;
  EXPECT_HAS(ErrorOf(s), "too few samples: 0 in segments of at least 8 samples");
}

// A stable loop whose log starts `lead` samples before a unit setpoint step:
// e = r − x with x = 1 − e^{−t}(1 + t) after the step, white noise on x.
RawSeries StepShortlyAfterTheStart(Eigen::Index lead, bool errors) {
  const Eigen::Index n = 1000;
  const double dt = 0.01;
  RawSeries s;
  s.source = "sim";
  s.axes = {"x"};
  s.time = Eigen::VectorXd::LinSpaced(n, 0, dt * static_cast<double>(n - 1));
  Eigen::MatrixXd r(n, 1);
  Eigen::MatrixXd x(n, 1);
  std::mt19937_64 rng(21);
  std::normal_distribution<double> gauss(0, 1e-3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = static_cast<double>(i - lead) * dt;
    r(i, 0) = i >= lead ? 1 : 0;
    x(i, 0) = (i >= lead ? 1 - std::exp(-t) * (1 + t) : 0) + gauss(rng);
  }
  if (errors) {
    s.error = r - x;
  } else {
    s.reference = r;
    s.state = x;
  }
  return s;
}

TEST(MakeDataset, APieceBeforeAStepNearTheStartIsDropped) {
  for (const bool errors : {false, true}) {
    for (const Eigen::Index lead : {4, 9}) {
      SCOPED_TRACE(testing::Message() << (errors ? "errors" : "positions") << ", lead " << lead);
      const Dataset d = MakeDataset(StepShortlyAfterTheStart(lead, errors));
      EXPECT_EQ(d.jumps, 1u);
      EXPECT_EQ(d.samples_dropped_at_jumps, static_cast<std::size_t>(lead));
      ASSERT_EQ(d.samples(), 1000 - lead);
      EXPECT_DOUBLE_EQ(d.time[0], 0.01 * static_cast<double>(lead));
      // Every estimate is the step response's: ė = −t e^{−t}, ë = (t − 1)e^{−t}
      // for e = e^{−t}(1 + t) (a one-sided fit at the step's own side only).
      double worst_rate = 0;
      double worst_accel = 0;
      for (Eigen::Index i = 0; i < d.samples(); ++i) {
        const double t = d.time[i] - d.time[0];
        worst_rate = std::max(worst_rate, std::abs(d.xi(i, 1) + t * std::exp(-t)));
        worst_accel = std::max(worst_accel, std::abs(d.xi_dot(i, 1) - (t - 1) * std::exp(-t)));
      }
      EXPECT_LT(worst_rate, 0.05);
      EXPECT_LT(worst_accel, 1.0);
    }
  }
}

TEST(MakeDataset, AStepFarFromTheEdgesDropsNothing) {
  const Dataset d = MakeDataset(StepShortlyAfterTheStart(300, false));
  EXPECT_EQ(d.jumps, 1u);
  EXPECT_EQ(d.samples_dropped_at_jumps, 0u);
  EXPECT_EQ(d.samples(), 1000);
}

TEST(MakeDataset, AStaircaseReferenceIsNotDroppedAtTheEdges) {
  // A reference from a slower planner: a new level every other sample. No
  // piece between its steps can be fitted wherever the log starts, so none
  // is dropped (the fits are merged across them, as before).
  RawSeries s;
  const Eigen::Index n = 200;
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 0.01 * static_cast<double>(n - 1));
  s.reference.resize(n, 1);
  s.state.resize(n, 1);
  for (Eigen::Index i = 0; i < n; ++i) {
    s.reference(i, 0) = i < 40 ? static_cast<double>(i / 2) : 20.0;
    s.state(i, 0) = 0.5 * static_cast<double>(std::min<Eigen::Index>(i, 40));
  }
  const Dataset d = MakeDataset(s);
  EXPECT_EQ(d.samples_dropped_at_jumps, 0u);
  EXPECT_EQ(d.samples(), n);
}

}  // namespace
}  // namespace lyapcert
