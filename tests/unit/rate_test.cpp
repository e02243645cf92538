// The reported rate against known answers (DESIGN.md trap 13, issue 10):
// on noise-free linear loops with exact derivatives, --method convex reports
// λ_max within 2 % of the loop's best quadratic rate and never above it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "lyapcert/certify.h"
#include "support/linear_loop.h"

namespace lyapcert {
namespace {

using testing::BestQuadraticRate;
using testing::ClosedLoop;
using testing::ExactLog;

struct LinearLoop {
  const char* name;
  std::vector<double> stiffness, damping;  // per axis (diagonal K, D)
  double coupling;                         // added to K's off-diagonal entries
  double duration;                         // of each run, time units
};

class NoiseFreeLinearLoop : public ::testing::TestWithParam<LinearLoop> {};

// Runs from 2n initial states in all directions (seeded), each long enough
// for the slowest mode to dominate its end; its best quadratic rate.
std::pair<Dataset, double> ExactRuns(const LinearLoop& loop) {
  const auto m = static_cast<Eigen::Index>(loop.stiffness.size());
  Eigen::MatrixXd k = Eigen::MatrixXd::Constant(m, m, loop.coupling);
  k.diagonal() = Eigen::Map<const Eigen::VectorXd>(loop.stiffness.data(), m);
  const Eigen::MatrixXd d = Eigen::Map<const Eigen::VectorXd>(loop.damping.data(), m).asDiagonal();
  const Eigen::MatrixXd a = ClosedLoop(k, d);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  std::vector<Eigen::VectorXd> initial;
  for (Eigen::Index i = 0; i < 2 * a.rows(); ++i) {
    Eigen::VectorXd x(a.rows());
    for (Eigen::Index j = 0; j < x.size(); ++j) x[j] = normal(rng);
    initial.push_back(x);
  }
  std::vector<std::string> axes;
  for (Eigen::Index j = 0; j < m; ++j) axes.push_back("x" + std::to_string(j));
  const int steps = 600;
  return {ExactLog(a, initial, loop.duration / steps, steps, axes), BestQuadraticRate(a)};
}

TEST_P(NoiseFreeLinearLoop, ConvexRateIsTheBestRateNeverAbove) {
  const auto [data, best] = ExactRuns(GetParam());
  ASSERT_GT(best, 0);
  CertifyOptions options;
  options.method = Method::kConvex;
  options.cross_check = false;
  const CertifyResult r = Certify(data, options);
  ASSERT_EQ(r.verdict, Verdict::kCertified) << r.FullReport();
  EXPECT_LE(r.verification.lambda_max, best * (1 + 1e-3)) << r.FullReport();
  EXPECT_GE(r.verification.lambda_max, best * 0.98) << r.FullReport();
}

// The default learner, with its second training at the fitted free motion's
// rate (docs/learner.md): never above, and most of the best rate (94–100 %
// measured; the first training alone gave 24–98 %).
TEST_P(NoiseFreeLinearLoop, NeuralRateIsNearTheBestRateNeverAbove) {
  const auto [data, best] = ExactRuns(GetParam());
  CertifyOptions options;
  options.cross_check = false;
  const CertifyResult r = Certify(data, options);
  ASSERT_EQ(r.verdict, Verdict::kCertified) << r.FullReport();
  EXPECT_LE(r.verification.lambda_max, best * (1 + 1e-3)) << r.FullReport();
  EXPECT_GE(r.verification.lambda_max, best * 0.9) << r.FullReport();
}

INSTANTIATE_TEST_SUITE_P(
    Loops, NoiseFreeLinearLoop,
    ::testing::Values(LinearLoop{"underdamped_2", {4.0}, {2.0}, 0, 8},    // −1 ± i√3: 2
                      LinearLoop{"fast_12", {100.0}, {12.0}, 0, 2},       // −6 ± 8i: 12
                      LinearLoop{"slow_0_05", {0.0025}, {0.05}, 0, 600},  // −0.025 ± ...: 0.05
                      LinearLoop{"real_poles", {2.0}, {3.0}, 0, 30},      // −1, −2: 2
                      LinearLoop{"two_axes", {4.0, 9.0}, {2.0, 1.0}, 0, 30},  // slowest −0.5: 1
                      LinearLoop{"two_coupled", {4.0, 3.0}, {2.5, 2.0}, 0.5, 30},
                      LinearLoop{"three_axes", {100.0, 4.0, 1.0}, {10.0, 2.0, 1.6}, 0, 30}),
    [](const ::testing::TestParamInfo<LinearLoop>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace lyapcert
