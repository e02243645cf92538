// The labelled suite: every simulated log must get its known verdict, from
// positions, from precomputed errors and with precomputed derivatives alike.
#include <gtest/gtest.h>

#include "lyapcert/certify.h"
#include "lyapcert/simulate.h"

namespace lyapcert {
namespace {

class LabelledSuiteTest : public ::testing::TestWithParam<std::size_t> {};

const std::vector<LabelledCase>& Suite() {
  static const std::vector<LabelledCase> suite = LabelledSuite();
  return suite;
}

CertifyOptions SuiteOptions() {
  CertifyOptions options;
  options.seed = 1;
  return options;
}

TEST_P(LabelledSuiteTest, VerdictFromPositions) {
  const LabelledCase& c = Suite()[GetParam()];
  const Dataset data = MakeDataset(Simulate(c.spec));
  const CertifyResult result = Certify(data, SuiteOptions());
  EXPECT_EQ(result.verdict, c.expected) << c.spec.name << ": " << c.description << "\n"
                                        << result.FullReport();
}

TEST_P(LabelledSuiteTest, VerdictFromErrors) {
  const LabelledCase& c = Suite()[GetParam()];
  const Dataset data = MakeDataset(ToErrorSeries(Simulate(c.spec)));
  const CertifyResult result = Certify(data, SuiteOptions());
  EXPECT_EQ(result.verdict, c.expected) << c.spec.name << ": " << c.description << "\n"
                                        << result.FullReport();
}

// Each case with ė, ë given (those the positions path estimated, as a user
// with their own differentiator would log them): the noise floor then comes
// from one fixed-window fit instead of the window ladder (docs/data.md).
TEST_P(LabelledSuiteTest, VerdictWithGivenDerivatives) {
  const LabelledCase& c = Suite()[GetParam()];
  const RawSeries positions = Simulate(c.spec);
  const Dataset estimated = MakeDataset(positions);
  const Eigen::Index m = estimated.axis_count();
  RawSeries errors = ToErrorSeries(positions);
  // Same samples as the estimated dataset (short segments may be dropped).
  ASSERT_EQ(estimated.samples(), errors.time.size());
  errors.error_rate = estimated.xi.rightCols(m);
  errors.error_accel = estimated.xi_dot.rightCols(m);
  const CertifyResult result = Certify(MakeDataset(errors), SuiteOptions());
  EXPECT_EQ(result.verdict, c.expected) << c.spec.name << ": " << c.description << "\n"
                                        << result.FullReport();
}

INSTANTIATE_TEST_SUITE_P(Cases, LabelledSuiteTest, ::testing::Range<std::size_t>(0, Suite().size()),
                         [](const ::testing::TestParamInfo<std::size_t>& info) {
                           std::string name = Suite()[info.param].spec.name;
                           for (char& ch : name) {
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           }
                           return name;
                         });

}  // namespace
}  // namespace lyapcert
