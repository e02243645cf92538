// The reported rate on noisy logs from positions (issue 10): never above the
// loop's best quadratic rate by more than 5 %, and at least half of it on
// these well-excited logs — the loops of docs/verdict.md's noisy-rate table,
// on two seeds and both step placements (the 3-axis loop's 10× spread of time
// scales included: each axis is differentiated on its own window). The ζ 0.1
// loop on seeds 5 and 7 of the table is a stated miss (48–49 %;
// docs/verdict.md).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "lyapcert/certify.h"
#include "lyapcert/dataset.h"
#include "lyapcert/simulate.h"
#include "support/noisy_loops.h"

namespace lyapcert {
namespace {

using testing::BestRate;
using testing::NoisyLoop;
using testing::NoisyLoops;
using testing::NoisyStepSpec;

class NoisyLoopRate : public ::testing::TestWithParam<int> {};

TEST_P(NoisyLoopRate, NeverAboveTheBestRateAndAtLeastHalfOfIt) {
  const NoisyLoop loop = NoisyLoops()[static_cast<std::size_t>(GetParam())];
  const double best = BestRate(loop);
  for (std::uint64_t seed : {1, 2}) {
    for (double offset : {0.01, 0.5}) {
      const Dataset data = MakeDataset(Simulate(NoisyStepSpec(loop, seed, offset)));
      const CertifyResult r = Certify(data);
      const std::string where = loop.name + ", seed " + std::to_string(seed) + ", step offset " +
                                std::to_string(offset) + "\n" + r.FullReport();
      ASSERT_EQ(r.verdict, Verdict::kCertified) << where;
      EXPECT_LE(r.verification.lambda_max, 1.05 * best) << where;
      EXPECT_GE(r.verification.lambda_max, 0.5 * best) << where;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Table, NoisyLoopRate, ::testing::Range(0, 8));

}  // namespace
}  // namespace lyapcert
