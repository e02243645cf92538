// The input model on noise-free linear loops driven by moving references:
// B is identified exactly, and the convex learner's reported rate equals the
// loop's best quadratic rate from its Lyapunov inequality (DESIGN.md trap 10,
// docs/verdict.md).
#include "lyapcert/input_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "lyapcert/certify.h"
#include "lyapcert/simulate.h"

namespace lyapcert {
namespace {

// ë = −ω²e − 2ζω ė + r̈ + F ṙ, noise-free, with moving references on one axis.
SimulationSpec MovingLoop(double omega, double zeta, double feedthrough, MoveProfile profile) {
  SimulationSpec spec;
  spec.name = "moving_linear";
  spec.stiffness = Eigen::MatrixXd::Constant(1, 1, omega * omega);
  spec.damping = Eigen::MatrixXd::Constant(1, 1, 2 * zeta * omega);
  spec.rate_feedthrough = Eigen::MatrixXd::Constant(1, 1, feedthrough);
  const double settle = 8 / (zeta * omega);  // each move settles before the next
  spec.duration = 6 * settle;
  spec.sample_period = std::min(0.01, 0.05 / omega);
  for (int k = 0; k < 5; ++k) {
    spec.moves.push_back({(k + 0.2) * settle, 0, (k % 2 ? -1.0 : 1.5), 0.3 * settle, profile});
  }
  return spec;
}

// Errors with their exact derivatives and the reference's exact motion.
Dataset ExactErrorsWithInput(const SimulationSpec& spec) {
  const SimulatedLog log = SimulateWithTruth(spec);
  RawSeries s;
  s.source = spec.name;
  s.axes = {"x"};
  s.time = log.positions.time;
  s.error = log.error;
  s.error_rate = log.error_rate;
  s.error_accel = log.error_accel;
  s.input.resize(s.time.size(), 2);
  s.input << log.reference_rate, log.reference_accel;
  s.input_names = {"x.rate", "x.accel"};
  return MakeDataset(s);
}

struct LinearCase {
  double omega, zeta, feedthrough;
  MoveProfile profile;
};

class NoiseFreeMovingLoop : public ::testing::TestWithParam<LinearCase> {};

TEST_P(NoiseFreeMovingLoop, IdentifiesTheInputMatrix) {
  const LinearCase c = GetParam();
  const Dataset data = ExactErrorsWithInput(MovingLoop(c.omega, c.zeta, c.feedthrough, c.profile));
  const InputModel model = IdentifyInputModel(data);
  ASSERT_EQ(model.gain.rows(), 2);
  ASSERT_EQ(model.gain.cols(), 2);
  // B = [0 0; F 1] for w = (ṙ, r̈).
  EXPECT_NEAR(model.gain(0, 0), 0.0, 1e-12);
  EXPECT_NEAR(model.gain(0, 1), 0.0, 1e-12);
  EXPECT_NEAR(model.gain(1, 0), c.feedthrough, 1e-5 * (1 + c.feedthrough));
  EXPECT_NEAR(model.gain(1, 1), 1.0, 1e-5);
  // What the input does not explain is the loop's own motion.
  const AutonomousFit fit = IdentifyAutonomous(data, model.gain);
  EXPECT_NEAR(fit.a(1, 0), -c.omega * c.omega, 1e-5 * c.omega * c.omega);
  EXPECT_NEAR(fit.a(1, 1), -2 * c.zeta * c.omega, 1e-5 * c.omega);
  EXPECT_GT(fit.r_squared, 1 - 1e-9);
}

TEST_P(NoiseFreeMovingLoop, ConvexRateIsTheLyapunovRate) {
  const LinearCase c = GetParam();
  const Dataset data = ExactErrorsWithInput(MovingLoop(c.omega, c.zeta, c.feedthrough, c.profile));
  CertifyOptions options;
  options.method = Method::kConvex;
  options.cross_check = false;
  const CertifyResult r = Certify(data, options);
  ASSERT_EQ(r.verdict, Verdict::kCertified) << r.FullReport();
  // For an underdamped A the largest λ with AᵀQ + QA + λQ ≼ 0 for some Q ≻ 0
  // is −2·Re λ(A) = 2ζω (Q making A normal attains it).
  const double lyapunov_rate = 2 * c.zeta * c.omega;
  EXPECT_LE(r.verification.lambda_max, lyapunov_rate * 1.02) << r.FullReport();
  EXPECT_GE(r.verification.lambda_max, lyapunov_rate * 0.98) << r.FullReport();
  // B = Q⁻¹G is reported beside it.
  EXPECT_NEAR(r.input.gain(1, 1), 1.0, 1e-5);
}

INSTANTIATE_TEST_SUITE_P(Loops, NoiseFreeMovingLoop,
                         ::testing::Values(LinearCase{2.0, 0.3, 0.0, MoveProfile::kSmoothedStep},
                                           LinearCase{2.0, 0.3, 1.2, MoveProfile::kTrapezoid},
                                           LinearCase{0.5, 0.5, 0.0, MoveProfile::kMinimumJerk},
                                           LinearCase{12.0, 0.5, 12.0, MoveProfile::kTrapezoid},
                                           LinearCase{0.1, 0.25, 0.05,
                                                      MoveProfile::kSmoothedStep}));

TEST(InputModel, ErrorPerUnitInputFollowsTheIssBound) {
  // Q = I, B = [0; 1]: ‖Q^{1/2}B‖ = 1, (Q⁻¹)_00 = 1: 2/λ per unit input.
  const Eigen::MatrixXd q = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd b(2, 1);
  b << 0, 1;
  const Eigen::MatrixXd g = ErrorPerUnitInput(q, b, 0.5);
  ASSERT_EQ(g.rows(), 1);
  EXPECT_DOUBLE_EQ(g(0, 0), 4.0);
  // Invariant to the scale of Q.
  EXPECT_NEAR(ErrorPerUnitInput(7.0 * q, b, 0.5)(0, 0), 4.0, 1e-12);
}

TEST(InputModel, AnInputThatNeverMovesIsNotIdentified) {
  SimulationSpec spec = MovingLoop(2.0, 0.3, 0.0, MoveProfile::kSmoothedStep);
  const SimulatedLog log = SimulateWithTruth(spec);
  RawSeries s;
  s.axes = {"x"};
  s.time = log.positions.time;
  s.error = log.error;
  s.input = Eigen::MatrixXd::Constant(s.time.size(), 1, 3.0);  // a constant: an offset
  const InputModel model = IdentifyInputModel(MakeDataset(s));
  ASSERT_EQ(model.identified.size(), 1u);
  EXPECT_FALSE(model.identified[0]);
  EXPECT_EQ(model.gain(1, 0), 0.0);
}

}  // namespace
}  // namespace lyapcert
