// The labelled suite on fresh draws: every case again with three other seeds
// (sensor noise, gusts, sparse sampling and jitter all redrawn), so that a
// verdict right on the suite's own draw is not an accident of one instance.
// What must hold on every draw (docs/labelled-suite.md, "Seed sweep"):
// no unstable, undamped, limit-cycle or noise-floor log is certified in any
// mode, no stable log is called not_certified from positions or from errors
// with their inputs, and the original 18 cases get exactly their verdict.
#include <gtest/gtest.h>

#include <iostream>
#include <sstream>
#include <string>

#include "lyapcert/certify.h"
#include "lyapcert/simulate.h"
#include "support/labelled_suite.h"

namespace lyapcert {
namespace {

const std::vector<LabelledCase>& Suite() { return testing::WholeSuite(); }

// Seed offsets of the redraws; each stream of the simulator derives from the
// seed, so every random input changes.
constexpr std::uint64_t kRedraws[] = {1000, 2000, 3000};

class SuiteSeedsTest : public ::testing::TestWithParam<std::size_t> {};

TEST_P(SuiteSeedsTest, SafeOnEveryDraw) {
  const std::size_t index = GetParam();
  const bool original = index < LabelledSuite().size();
  std::ostringstream verdicts;
  for (const std::uint64_t offset : kRedraws) {
    LabelledCase c = Suite()[index];
    c.spec.seed += offset;
    const SimulatedLog log = SimulateWithTruth(c.spec);
    const RawSeries errors = ToErrorSeries(log.positions);
    const RawSeries with_input = testing::ErrorsWithReferenceInputs(log);
    CertifyOptions options;
    options.seed = 1;
    options.cross_check = false;
    const struct {
      const char* mode;
      CertifyResult result;
    } runs[] = {{"positions", Certify(MakeDataset(log.positions), options)},
                {"errors", Certify(MakeDataset(errors), options)},
                {"errors with inputs", Certify(MakeDataset(with_input), options)}};
    for (const auto& run : runs) {
      const std::string why = c.spec.name + " (seed +" + std::to_string(offset) + ", " + run.mode +
                              "): " + run.result.FullReport();
      if (c.expected != Verdict::kCertified) {
        EXPECT_NE(run.result.verdict, Verdict::kCertified) << why;
      } else if (std::string(run.mode) != "errors") {
        EXPECT_NE(run.result.verdict, Verdict::kNotCertified) << why;
      }
      if (original) EXPECT_EQ(run.result.verdict, c.expected) << why;
      verdicts << " " << to_string(run.result.verdict);
    }
    verdicts << " |";
  }
  // The sweep's figures in docs/labelled-suite.md are read from these lines.
  std::cout << "[ measured ] " << Suite()[index].spec.name << " (expected "
            << to_string(Suite()[index].expected)
            << "), per draw positions / errors / with inputs:" << verdicts.str() << "\n";
}

INSTANTIATE_TEST_SUITE_P(Cases, SuiteSeedsTest, ::testing::Range<std::size_t>(0, Suite().size()),
                         testing::CaseName);

}  // namespace
}  // namespace lyapcert
