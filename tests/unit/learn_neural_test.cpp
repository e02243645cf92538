// The neural learner: invariants of its constant Q̃, a known-answer linear
// loop, determinism across thread counts, progress and bad options.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "lyapcert/error.h"
#include "lyapcert/learn.h"
#include "lyapcert/scaling.h"

namespace lyapcert {
namespace {

// ë = −k e − d ė on each axis, integrated by RK4; ξ̇ is exact at every sample
// (ë from the state). The error is reset every `segment` samples, alternating
// sign and with a per-axis phase, so the log holds several transients.
Dataset LinearLoop(int samples, const std::vector<double>& k, const std::vector<double>& d,
                   double dt, int segment) {
  const int m = static_cast<int>(k.size());
  Dataset data;
  data.source = "linear loop";
  for (int a = 0; a < m; ++a) data.axes.push_back("axis" + std::to_string(a));
  data.time.resize(samples);
  data.xi.resize(samples, 2 * m);
  data.xi_dot.resize(samples, 2 * m);
  for (int i = 0; i < samples; ++i) data.time(i) = i * dt;
  for (int a = 0; a < m; ++a) {
    auto accel = [&](double e, double v) { return -k[a] * e - d[a] * v; };
    double e = 0, v = 0;
    for (int i = 0; i < samples; ++i) {
      if (i % segment == 0) {
        const int s = i / segment;
        e = (s % 2 == 0 ? 1.0 : -1.0) * (1.0 + 0.5 * a);
        v = (a % 2 == 0 ? 0.5 : -1.0) * e;
      }
      data.xi(i, a) = e;
      data.xi(i, m + a) = v;
      data.xi_dot(i, a) = v;
      data.xi_dot(i, m + a) = accel(e, v);
      const double k1e = v, k1v = accel(e, v);
      const double k2e = v + dt / 2 * k1v, k2v = accel(e + dt / 2 * k1e, v + dt / 2 * k1v);
      const double k3e = v + dt / 2 * k2v, k3v = accel(e + dt / 2 * k2e, v + dt / 2 * k2v);
      const double k4e = v + dt * k3v, k4v = accel(e + dt * k3e, v + dt * k3v);
      e += dt / 6 * (k1e + 2 * k2e + 2 * k3e + k4e);
      v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    }
  }
  return data;
}

// Physical c_i = 2ξᵀQξ̇ + λξᵀQξ for all samples.
Eigen::VectorXd PhysicalC(const Dataset& data, const Eigen::MatrixXd& q, double lambda) {
  const Eigen::MatrixXd w = 2 * data.xi_dot + lambda * data.xi;
  return ((data.xi * q).array() * w.array()).rowwise().sum();
}

NeuralOptions SmallOptions() {
  NeuralOptions options;
  options.hidden = {16, 16};
  options.epochs = 60;
  options.restarts = 3;
  options.network_samples = 64;
  return options;
}

void ExpectInvariants(const Eigen::MatrixXd& q, double max_condition) {
  const Eigen::Index n = q.rows();
  ASSERT_EQ(q.cols(), n);
  ASSERT_TRUE(q.allFinite());
  // Symmetric up to rounding of the product L̄L̄ᵀ, trace n up to rounding.
  EXPECT_LE((q - q.transpose()).cwiseAbs().maxCoeff(),
            4 * std::numeric_limits<double>::epsilon() * n);
  EXPECT_NEAR(q.trace(), static_cast<double>(n), 16 * std::numeric_limits<double>::epsilon() * n);
  const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(q).eigenvalues();
  const double delta = n / max_condition;
  constexpr double kRounding = 1e-12;
  EXPECT_GE(eig.minCoeff(), delta * (1 - kRounding));
  EXPECT_LE(eig.maxCoeff() / eig.minCoeff(), max_condition * (1 + kRounding));
}

TEST(LearnNeural, EveryRunGivesASymmetricNormalisedWellConditionedQ) {
  for (int axes : {1, 2}) {
    for (double max_condition : {4.0, 100.0}) {
      SCOPED_TRACE("axes " + std::to_string(axes) + ", max_condition " +
                   std::to_string(max_condition));
      const Dataset data = LinearLoop(1500, std::vector<double>(axes, 4.0),
                                      std::vector<double>(axes, 0.4), 0.01, 500);
      const ScaledData scaled = Scale(data);
      NeuralOptions options = SmallOptions();
      options.max_condition = max_condition;
      const LearnResult result = LearnNeural(scaled, 0.1 / scaled.rate_scale, options, 3, 1);
      ASSERT_EQ(result.runs.size(), 3u);
      for (const TrainingRun& run : result.runs) {
        EXPECT_FALSE(run.diverged);
        EXPECT_TRUE(run.accepted);
        EXPECT_EQ(run.loss.size(), static_cast<std::size_t>(options.epochs) + 1);
        ExpectInvariants(run.q_scaled, max_condition);
        EXPECT_LE((run.q_physical - ToPhysical(scaled, run.q_scaled)).norm(),
                  1e-15 * run.q_physical.norm());
      }
    }
  }
}

TEST(LearnNeural, CertifiesANoiseFreeStableLinearLoop) {
  // ë = −4e − 2ė: poles −1 ± 1.73i, so V = ξᵀQξ can decay at any λ < 2.
  for (int axes : {1, 2}) {
    SCOPED_TRACE("axes " + std::to_string(axes));
    const Dataset data =
        LinearLoop(3000, axes == 1 ? std::vector<double>{4.0} : std::vector<double>{4.0, 9.0},
                   std::vector<double>(axes, 2.0), 0.01, 500);
    const ScaledData scaled = Scale(data);
    constexpr double kLambda = 0.5;  // 1/s, a quarter of the loop's best rate
    NeuralOptions options;
    options.restarts = 2;
    const LearnResult result = LearnNeural(scaled, kLambda / scaled.rate_scale, options, 1, 0);
    for (const TrainingRun& run : result.runs) {
      ASSERT_FALSE(run.diverged);
      // The loss fell: the learner improved on its initialisation.
      EXPECT_LT(run.loss.back(), 0.5 * run.loss.front());
      const Eigen::VectorXd c = PhysicalC(data, run.q_physical, kLambda);
      const double negative = static_cast<double>((c.array() < 0).count()) / c.size();
      EXPECT_GE(negative, 0.99);
    }
  }
}

TEST(LearnNeural, SameSeedGivesIdenticalRunsWhateverTheThreadCount) {
  const Dataset data = LinearLoop(1200, {4.0, 2.0}, {1.0, 1.5}, 0.01, 400);
  const ScaledData scaled = Scale(data);
  NeuralOptions options = SmallOptions();
  options.restarts = 5;
  const LearnResult one = LearnNeural(scaled, 0.2, options, 77, 1);
  const LearnResult four = LearnNeural(scaled, 0.2, options, 77, 4);
  ASSERT_EQ(one.runs.size(), four.runs.size());
  for (std::size_t r = 0; r < one.runs.size(); ++r) {
    EXPECT_EQ(one.runs[r].seed, four.runs[r].seed);
    EXPECT_EQ(one.runs[r].loss, four.runs[r].loss);
    EXPECT_EQ(one.runs[r].q_scaled, four.runs[r].q_scaled);
  }
  // Restarts differ from one another, and another seed gives other runs.
  EXPECT_NE(one.runs[0].q_scaled, one.runs[1].q_scaled);
  const LearnResult other = LearnNeural(scaled, 0.2, options, 78, 2);
  for (std::size_t r = 0; r < one.runs.size(); ++r) {
    EXPECT_NE(one.runs[r].seed, other.runs[r].seed);
    EXPECT_NE(one.runs[r].q_scaled, other.runs[r].q_scaled);
  }
}

TEST(LearnNeural, PlainGradientDescentAlsoTrains) {
  const Dataset data = LinearLoop(1500, {4.0}, {2.0}, 0.01, 500);
  const ScaledData scaled = Scale(data);
  NeuralOptions options = SmallOptions();
  options.optimizer = Optimizer::kGradientDescent;
  options.learning_rate = 0.5;
  const LearnResult result = LearnNeural(scaled, 0.2, options, 5, 1);
  for (const TrainingRun& run : result.runs) {
    ASSERT_FALSE(run.diverged);
    EXPECT_LT(run.loss.back(), run.loss.front());
    ExpectInvariants(run.q_scaled, options.max_condition);
  }
}

TEST(LearnNeural, ReportsProgressFromTheCallingThreadOnly) {
  const Dataset data = LinearLoop(800, {4.0}, {2.0}, 0.01, 400);
  const ScaledData scaled = Scale(data);
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<double> seen;
  bool other_thread = false;
  const LearnResult result = LearnNeural(scaled, 0.2, SmallOptions(), 1, 2, [&](double fraction) {
    other_thread = other_thread || std::this_thread::get_id() != caller;
    seen.push_back(fraction);
  });
  EXPECT_EQ(result.runs.size(), 3u);
  EXPECT_FALSE(other_thread);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 1.0);
  for (std::size_t i = 1; i < seen.size(); ++i) EXPECT_GE(seen[i], seen[i - 1]);
  EXPECT_GE(seen.front(), 0.0);
}

void ExpectRejected(const NeuralOptions& options, double lambda, int threads,
                    const std::string& message) {
  const ScaledData scaled = Scale(LinearLoop(100, {4.0}, {2.0}, 0.01, 100));
  try {
    (void)LearnNeural(scaled, lambda, options, 1, threads);
    ADD_FAILURE() << "expected InputError: " << message;
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
}

TEST(LearnNeural, RejectsBadOptionsNamingTheFieldAndValue) {
  NeuralOptions o;
  o.epochs = 0;
  ExpectRejected(o, 0.1, 1, "column 'neural.epochs': must be >= 1, got 0");
  o = {};
  o.restarts = -2;
  ExpectRejected(o, 0.1, 1, "column 'neural.restarts': must be >= 1, got -2");
  o = {};
  o.hidden = {32, 0};
  ExpectRejected(o, 0.1, 1, "column 'neural.hidden[1]': must be >= 1 (a layer width), got 0");
  o = {};
  o.learning_rate = -1;
  ExpectRejected(o, 0.1, 1, "column 'neural.learning_rate': must be finite and > 0, got -1");
  o = {};
  o.gamma = std::numeric_limits<double>::quiet_NaN();
  ExpectRejected(o, 0.1, 1, "column 'neural.gamma': must be finite and >= 0, got nan");
  o = {};
  o.network_samples = 0;
  ExpectRejected(o, 0.1, 1, "column 'neural.network_samples': must be >= 1, got 0");
  o = {};
  o.max_condition = 1.5;
  ExpectRejected(o, 0.1, 1,
                 "column 'neural.max_condition': must be finite and >= n = 2 (tr Q = n, Q >= "
                 "(n/max_condition) I), got 1.5");
  ExpectRejected({}, -0.5, 1, "column 'lambda (scaled)': must be finite and >= 0, got -0.5");
  ExpectRejected({}, 0.1, -1, "column 'threads': must be >= 0 (0: all cores), got -1");
}

TEST(LearnNeural, RejectsEmptyOrMismatchedData) {
  ScaledData empty;
  empty.xi.resize(0, 2);
  empty.xi_dot.resize(0, 2);
  empty.scale = Eigen::VectorXd::Ones(2);
  try {
    (void)LearnNeural(empty, 0.1, {}, 1, 1);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "scaled data: no samples to learn from (0 x 2)");
  }
  ScaledData mismatched;
  mismatched.xi = Eigen::MatrixXd::Ones(4, 2);
  mismatched.xi_dot = Eigen::MatrixXd::Ones(3, 2);
  mismatched.scale = Eigen::VectorXd::Ones(2);
  try {
    (void)LearnNeural(mismatched, 0.1, {}, 1, 1);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "scaled data: xi is 4 x 2 but xi_dot is 3 x 2");
  }
}

}  // namespace
}  // namespace lyapcert
