// lyapcert benchmarks — the noisy-rate table of docs/verdict.md ("The
// reported rate"): linear loops ë = −K e − D ė simulated from positions
// (σ = 0.01 sensor noise, six reference steps of 1–1.5 spread over the log,
// 2,400 samples), certified with the default options; the reported
// lambda_max as a share of the best quadratic rate 2·min|Re p| of
// A = [0 I; −K −D]. Not a test: the table is measured and written down.
//
//   noisy_rate_table [SEEDS [STEP_OFFSET]]   (defaults 8 and 0.01: the first
//                                             step 1 % of a step interval in)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "lyapcert/certify.h"
#include "lyapcert/dataset.h"
#include "lyapcert/simulate.h"
#include "support/noisy_loops.h"

using lyapcert::Verdict;
using lyapcert::testing::BestRate;
using lyapcert::testing::NoisyLoop;
using lyapcert::testing::NoisyLoops;
using lyapcert::testing::NoisyStepSpec;

int main(int argc, char** argv) {
  char* end = nullptr;
  const long seeds = argc > 1 ? std::strtol(argv[1], &end, 10) : 8;
  const bool seeds_ok = argc <= 1 || (*end == '\0' && seeds >= 1);
  const double offset = argc > 2 ? std::strtod(argv[2], &end) : 0.01;
  const bool offset_ok = argc <= 2 || (*end == '\0' && offset >= 0 && offset < 1);
  if (argc > 3 || !seeds_ok || !offset_ok) {
    std::fprintf(stderr,
                 "usage: noisy_rate_table [SEEDS [STEP_OFFSET]]\n"
                 "  SEEDS: draws per loop, >= 1 (default 8); STEP_OFFSET: the first step's\n"
                 "  place in a step interval, in [0, 1) (default 0.01)\n");
    return 2;
  }
  std::printf("| loop (K, D per axis) | best rate | share, %ld seeds | verdicts |\n", seeds);
  std::printf("|---|---:|---:|---|\n");
  for (const NoisyLoop& loop : NoisyLoops()) {
    const double best = BestRate(loop);
    double lo = 1e300;
    double hi = 0;
    int certified = 0;
    for (long s = 1; s <= seeds; ++s) {
      const lyapcert::Dataset data = lyapcert::MakeDataset(
          lyapcert::Simulate(NoisyStepSpec(loop, static_cast<std::uint64_t>(s), offset)));
      const lyapcert::CertifyResult r = lyapcert::Certify(data);
      const double share = r.verification.lambda_max / best;
      lo = std::min(lo, share);
      hi = std::max(hi, share);
      certified += r.verdict == Verdict::kCertified;
      if (std::getenv("VERBOSE"))
        std::fprintf(stderr,
                     "%s seed %ld: %s, %.1f %% (trained at %.3g, level rate %.3g, convex Q's "
                     "rate %.3g, %zu samples dropped at steps)\n",
                     loop.name.c_str(), s, std::string(lyapcert::to_string(r.verdict)).c_str(),
                     100 * share, r.lambda_train / best, r.verification.lambda_level / best,
                     r.convex.lambda_max / best, data.samples_dropped_at_jumps);
    }
    std::printf("| %s | %.4g | %.0f–%.0f %% | %d of %ld certified |\n", loop.name.c_str(), best,
                100 * lo, 100 * hi, certified, seeds);
  }
  return 0;
}
