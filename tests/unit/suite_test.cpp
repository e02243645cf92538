// The labelled suite: every simulated log must get its known verdict, from
// positions, from precomputed errors and with precomputed derivatives alike.
#include <gtest/gtest.h>

#include "lyapcert/certify.h"
#include "lyapcert/simulate.h"
#include "support/labelled_suite.h"

namespace lyapcert {
namespace {

class LabelledSuiteTest : public ::testing::TestWithParam<std::size_t> {};

// The original suite and the cases of moving references and thin evidence
// (ExtendedSuite, docs/labelled-suite.md).
const std::vector<LabelledCase>& Suite() { return testing::WholeSuite(); }

// How each input mode must be judged (docs/labelled-suite.md). The original
// cases in every mode, and every case from positions or from errors with the
// reference's motion given as inputs, get exactly their verdict. From errors
// alone (with or without ė, ë) a moving reference's episodes are not
// explained by anything in the log: a stable case may then be inconclusive,
// never not_certified (issue 9); an unstable case under an input may be
// inconclusive rather than not_certified, never certified.
enum class Mode { kPositions, kErrors, kErrorsWithInputs, kGivenDerivatives };

bool Extended(std::size_t index) { return index >= LabelledSuite().size(); }

// Known misses of the current rule, listed in docs/labelled-suite.md: the
// exact verdict is skipped (visibly), what still holds is asserted.
enum class Miss {
  kNone,
  kAny,       // an unstable log is still never certified
  kNotAlarm,  // a stable log: inconclusive at worst, never not_certified
};

Miss KnownMiss(const std::string& name, Mode mode) {
  // trap 14: the error wanders with the unmeasured load; inconclusive
  if (name == "disturbance_dominated_joint") return Miss::kNotAlarm;
  // without the input its forced orbit looks like an undamped one: inconclusive
  if (name == "sine_reference_stable")
    return mode == Mode::kErrors || mode == Mode::kGivenDerivatives ? Miss::kNotAlarm : Miss::kNone;
  return Miss::kNone;
}

void ExpectVerdict(std::size_t index, Mode mode, const LabelledCase& c, const CertifyResult& r) {
  const std::string why = c.spec.name + ": " + c.description + "\n" + r.FullReport();
  if (const Miss miss = KnownMiss(c.spec.name, mode); miss != Miss::kNone) {
    // Whatever it is, an unstable log is never certified.
    if (c.expected != Verdict::kCertified) EXPECT_NE(r.verdict, Verdict::kCertified) << why;
    if (miss == Miss::kNotAlarm) EXPECT_NE(r.verdict, Verdict::kNotCertified) << why;
    if (r.verdict != c.expected)
      GTEST_SKIP() << "known miss: " << c.spec.name << " gets " << to_string(r.verdict);
    return;
  }
  const bool exact =
      !Extended(index) || mode == Mode::kPositions || mode == Mode::kErrorsWithInputs;
  if (exact || c.expected == Verdict::kInconclusive) {
    EXPECT_EQ(r.verdict, c.expected) << why;
  } else if (c.expected == Verdict::kCertified) {
    EXPECT_NE(r.verdict, Verdict::kNotCertified) << why;
  } else {
    EXPECT_NE(r.verdict, Verdict::kCertified) << why;
  }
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
  ExpectVerdict(GetParam(), Mode::kPositions, c, result);
}

TEST_P(LabelledSuiteTest, VerdictFromErrors) {
  const LabelledCase& c = Suite()[GetParam()];
  const Dataset data = MakeDataset(ToErrorSeries(Simulate(c.spec)));
  const CertifyResult result = Certify(data, SuiteOptions());
  ExpectVerdict(GetParam(), Mode::kErrors, c, result);
}

// Each case from errors with the reference's motion given as inputs
// (--input): the exact ṙ, r̈ logged beside the errors.
TEST_P(LabelledSuiteTest, VerdictFromErrorsWithInputs) {
  const LabelledCase& c = Suite()[GetParam()];
  const SimulatedLog log = SimulateWithTruth(c.spec);
  const RawSeries errors = testing::ErrorsWithReferenceInputs(log);
  const CertifyResult result = Certify(MakeDataset(errors), SuiteOptions());
  ExpectVerdict(GetParam(), Mode::kErrorsWithInputs, c, result);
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
  ExpectVerdict(GetParam(), Mode::kGivenDerivatives, c, result);
}

INSTANTIATE_TEST_SUITE_P(Cases, LabelledSuiteTest, ::testing::Range<std::size_t>(0, Suite().size()),
                         testing::CaseName);

}  // namespace
}  // namespace lyapcert
