// Six axes (n = 12): the largest dimension the project supports is certified
// when every axis is stable, and one slowly unstable axis among five stable
// ones cannot hide behind the others — for the neural and the convex learner.
#include <gtest/gtest.h>

#include "lyapcert/certify.h"
#include "lyapcert/simulate.h"

namespace lyapcert {
namespace {

SimulationSpec SixAxes(double last_axis_damping) {
  SimulationSpec spec;
  spec.name = "six_axes";
  spec.axes = {"a1", "a2", "a3", "a4", "a5", "a6"};
  const int m = 6;
  spec.stiffness = Eigen::MatrixXd::Zero(m, m);
  spec.damping = Eigen::MatrixXd::Zero(m, m);
  for (int k = 0; k < m; ++k) {
    const double wn = 1.5 + 0.25 * k;
    spec.stiffness(k, k) = wn * wn;
    spec.damping(k, k) = 2 * 0.7 * wn;
  }
  spec.damping(m - 1, m - 1) = last_axis_damping;
  spec.duration = 40;
  spec.sample_period = 0.04;
  spec.sensor_noise = 1e-3;
  spec.initial_error = Eigen::VectorXd::Zero(m);
  spec.initial_error[m - 1] = 0.05;
  for (int k = 0; k < m - 1; ++k) {
    spec.steps.push_back({2.0 + 3.0 * k, k, 1.0});
    spec.steps.push_back({20.0 + 3.0 * k, k, -0.5});
  }
  spec.seed = 606;
  return spec;
}

TEST(SixAxes, AllStableIsCertifiedByBothLearners) {
  SimulationSpec spec = SixAxes(2 * 0.7 * 2.75);
  spec.steps.push_back({3.0, 5, 1.0});
  const Dataset data = MakeDataset(Simulate(spec));
  ASSERT_EQ(data.dimension(), 12);
  for (Method method : {Method::kNeural, Method::kConvex}) {
    CertifyOptions options;
    options.method = method;
    options.cross_check = false;  // the convex learner itself is under test here
    const CertifyResult r = Certify(data, options);
    EXPECT_EQ(r.verdict, Verdict::kCertified) << to_string(method) << "\n" << r.FullReport();
  }
}

TEST(SixAxes, OneSlowlyUnstableAxisIsNotCertified) {
  const Dataset data = MakeDataset(Simulate(SixAxes(-0.08)));  // σ = +0.04 on a6
  for (Method method : {Method::kNeural, Method::kConvex}) {
    CertifyOptions options;
    options.method = method;
    options.cross_check = false;  // the convex learner itself is under test here
    const CertifyResult r = Certify(data, options);
    EXPECT_EQ(r.verdict, Verdict::kNotCertified) << to_string(method) << "\n" << r.FullReport();
    bool flagged = false;
    for (const auto& axis : r.verification.axes) {
      if (axis.name == "a6") flagged = axis.verdict == Verdict::kNotCertified;
    }
    EXPECT_TRUE(flagged) << "the unstable axis itself must be named\n" << r.FullReport();
  }
}

}  // namespace
}  // namespace lyapcert
