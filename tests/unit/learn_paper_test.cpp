// The reference method (`--method paper`): it overflows on raw flight units
// (reported as diverged, not a crash), passes its own acceptance test on a
// tame log, and reports the last sample's Q.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "lyapcert/error.h"
#include "lyapcert/learn.h"

namespace lyapcert {
namespace {

// ë = −k e − d ė, RK4, exact ξ̇ at each sample; one reset half way through.
Dataset DampedLoop(int samples, double amplitude, double k, double d, double dt) {
  Dataset data;
  data.source = "damped loop";
  data.axes = {"x"};
  data.time.resize(samples);
  data.xi.resize(samples, 2);
  data.xi_dot.resize(samples, 2);
  auto accel = [&](double e, double v) { return -k * e - d * v; };
  double e = 0, v = 0;
  for (int i = 0; i < samples; ++i) {
    if (i % (samples / 2) == 0) {
      e = i == 0 ? amplitude : -amplitude;
      v = 0;
    }
    data.time(i) = i * dt;
    data.xi.row(i) << e, v;
    data.xi_dot.row(i) << v, accel(e, v);
    const double k1e = v, k1v = accel(e, v);
    const double k2e = v + dt / 2 * k1v, k2v = accel(e + dt / 2 * k1e, v + dt / 2 * k1v);
    const double k3e = v + dt / 2 * k2v, k3v = accel(e + dt / 2 * k2e, v + dt / 2 * k2v);
    const double k4e = v + dt * k3v, k4v = accel(e + dt * k3e, v + dt * k3v);
    e += dt / 6 * (k1e + 2 * k2e + 2 * k3e + k4e);
    v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
  return data;
}

// The acceptance test, restated independently of the implementation.
bool Accepted(const std::vector<double>& loss) {
  const std::size_t epochs = loss.size();
  if (!(loss.back() <= 0.01 * loss.front() && loss.back() <= 1.0)) return false;
  for (int k = 1; k < 10; ++k) {
    const auto i = static_cast<std::size_t>(std::lround(k * (epochs - 1) / 9.0));
    const auto j = static_cast<std::size_t>(std::lround((k - 1) * (epochs - 1) / 9.0));
    if (loss[i] > loss[j]) return false;
  }
  return true;
}

TEST(LearnPaper, OnRawFlightUnitsReportsDivergedOnEveryRestart) {
  // Errors of a thousand units (feet): the N(0,1) network's Q_i ~ 1e8·ξ²
  // and the plain gradient step overflow within a few epochs.
  Dataset data = DampedLoop(600, 1.0, 4.0, 2.0, 0.01);
  data.xi *= 1000;
  data.xi_dot *= 1000;
  PaperOptions options;
  options.max_restarts = 4;
  const LearnResult result = LearnPaper(data, options, 1);
  ASSERT_EQ(result.runs.size(), 4u);
  for (const TrainingRun& run : result.runs) {
    EXPECT_TRUE(run.diverged);
    EXPECT_FALSE(run.accepted);
    EXPECT_FALSE(run.q_scaled.allFinite());  // no Q to report
    EXPECT_LT(run.loss.size(), static_cast<std::size_t>(options.epochs));
    EXPECT_FALSE(std::isfinite(run.loss.back()));
  }
}

TEST(LearnPaper, OnATameLogSomeRestartPassesItsAcceptanceTest) {
  const Dataset data = DampedLoop(1000, 1.0, 4.0, 2.0, 0.01);
  PaperOptions options;
  const LearnResult result = LearnPaper(data, options, 3);
  ASSERT_FALSE(result.runs.empty());
  ASSERT_LE(result.runs.size(), static_cast<std::size_t>(options.max_restarts));
  const TrainingRun& last = result.runs.back();
  ASSERT_TRUE(last.accepted) << result.runs.size() << " restarts, none accepted";
  EXPECT_FALSE(last.diverged);
  ASSERT_EQ(last.loss.size(), static_cast<std::size_t>(options.epochs));
  EXPECT_TRUE(Accepted(last.loss));
  // Runs stop at the first accepted one; earlier ones failed the test.
  for (std::size_t r = 0; r + 1 < result.runs.size(); ++r) {
    EXPECT_FALSE(result.runs[r].accepted);
  }
  // The reported Q is physical, L Lᵀ of the last sample: symmetric PSD.
  EXPECT_EQ(last.q_scaled, last.q_physical);
  ASSERT_EQ(last.q_scaled.rows(), 2);
  EXPECT_LE((last.q_scaled - last.q_scaled.transpose()).norm(), 1e-12 * last.q_scaled.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(last.q_scaled).eigenvalues().minCoeff(),
            -1e-12 * last.q_scaled.norm());
}

TEST(LearnPaper, SameSeedSameRunsAndRestartsAreSubSeeded) {
  const Dataset data = DampedLoop(300, 0.1, 1.0, 1.0, 0.02);
  PaperOptions options;
  options.max_restarts = 3;
  options.epochs = 20;
  const LearnResult a = LearnPaper(data, options, 9);
  const LearnResult b = LearnPaper(data, options, 9);
  ASSERT_EQ(a.runs.size(), b.runs.size());
  for (std::size_t r = 0; r < a.runs.size(); ++r) {
    EXPECT_EQ(a.runs[r].loss, b.runs[r].loss);
    EXPECT_EQ(a.runs[r].q_scaled, b.runs[r].q_scaled);
  }
  if (a.runs.size() > 1) {
    EXPECT_NE(a.runs[0].seed, a.runs[1].seed);
  }
}

TEST(LearnPaper, RejectsBadOptionsNamingTheFieldAndValue) {
  const Dataset data = DampedLoop(100, 1.0, 4.0, 2.0, 0.01);
  auto expect = [&](const PaperOptions& options, const std::string& message) {
    try {
      (void)LearnPaper(data, options, 1);
      ADD_FAILURE() << "expected InputError: " << message;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  };
  PaperOptions o;
  o.epochs = 0;
  expect(o, "column 'paper.epochs': must be >= 1, got 0");
  o = {};
  o.max_restarts = 0;
  expect(o, "column 'paper.max_restarts': must be >= 1, got 0");
  o = {};
  o.lambda = -1;
  expect(o, "column 'paper.lambda': must be finite and >= 0, got -1");
  o = {};
  o.learning_rate = 0;
  expect(o, "column 'paper.learning_rate': must be finite and > 0, got 0");
  o = {};
  o.hidden = {0};
  expect(o, "column 'paper.hidden[0]': must be >= 1 (a layer width), got 0");
}

TEST(LearnPaper, RejectsNonFiniteData) {
  Dataset data = DampedLoop(100, 1.0, 4.0, 2.0, 0.01);
  data.xi(5, 1) = std::nan("");
  try {
    (void)LearnPaper(data, {}, 1);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "damped loop: xi or xi_dot holds NaN or Inf");
  }
}

}  // namespace
}  // namespace lyapcert
