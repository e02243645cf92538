// lyapcert benchmarks — the noisy-rate table of docs/verdict.md ("The
// reported rate"): linear loops ë = −K e − D ė simulated from positions
// (σ = 0.01 sensor noise, six reference steps of 1–1.5 spread over the log,
// 2,400 samples), certified with the default options; the reported
// lambda_max as a share of the best quadratic rate 2·min|Re p| of
// A = [0 I; −K −D]. Not a test: the table is measured and written down.
//
//   noisy_rate_table [SEEDS [STEP_OFFSET]]   (defaults 8 and 0.01: the first
//                                             step 1 % of a step interval in)
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "lyapcert/certify.h"
#include "lyapcert/dataset.h"
#include "lyapcert/simulate.h"

namespace {

using lyapcert::Verdict;

struct Loop {
  std::string name;
  Eigen::MatrixXd k;
  Eigen::MatrixXd d;
};

Eigen::MatrixXd Diagonal(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double e : v) x[i++] = e;
  return x.asDiagonal();
}

std::vector<Loop> Loops() {
  Eigen::MatrixXd coupled_k(2, 2);
  coupled_k << 4, 0.5, 0.5, 3;
  return {
      {"1 axis 4, 2 (zeta 0.5)", Diagonal({4}), Diagonal({2})},
      {"1 axis 100, 12", Diagonal({100}), Diagonal({12})},
      {"1 axis 0.0025, 0.05", Diagonal({0.0025}), Diagonal({0.05})},
      {"1 axis 2, 3 (real poles)", Diagonal({2}), Diagonal({3})},
      {"1 axis 1, 0.2 (zeta 0.1)", Diagonal({1}), Diagonal({0.2})},
      {"2 axes 4, 9 / 2, 1", Diagonal({4, 9}), Diagonal({2, 1})},
      {"2 axes coupled (K 4, 3, off-diagonal 0.5; D 2.5, 2)", coupled_k, Diagonal({2.5, 2})},
      {"3 axes 100, 4, 1 / 10, 2, 1.6", Diagonal({100, 4, 1}), Diagonal({10, 2, 1.6})},
  };
}

// 2·min|Re p| over the eigenvalues p of A: the best rate of any quadratic V.
double BestRate(const Loop& loop) {
  const Eigen::Index m = loop.k.rows();
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * m, 2 * m);
  a.topRightCorner(m, m).setIdentity();
  a.bottomLeftCorner(m, m) = -loop.k;
  a.bottomRightCorner(m, m) = -loop.d;
  return 2 * a.eigenvalues().real().cwiseAbs().minCoeff();
}

lyapcert::SimulationSpec Spec(const Loop& loop, double best, std::uint64_t seed, double offset) {
  const Eigen::Index m = loop.k.rows();
  lyapcert::SimulationSpec spec;
  spec.name = loop.name;
  spec.axes.clear();
  for (Eigen::Index i = 0; i < m; ++i) spec.axes.push_back("x" + std::to_string(i));
  spec.stiffness = loop.k;
  spec.damping = loop.d;
  constexpr int kSteps = 6;
  // Each step has 12/best time units (at least 3) to settle: e^{-6} of V.
  spec.duration = kSteps * std::max(12 / best, 3.0);
  spec.sample_period = spec.duration / 2400;
  spec.sensor_noise = 0.01;
  spec.seed = seed;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> size(1.0, 1.5);
  for (int j = 0; j < kSteps; ++j) {
    const double sign = j % 2 == 0 ? 1 : -1;
    spec.steps.push_back(
        {spec.duration * (j + offset) / kSteps, static_cast<int>(j % m), sign * size(rng)});
  }
  return spec;
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 8;
  const double offset = argc > 2 ? std::atof(argv[2]) : 0.01;
  std::printf("| loop (K, D per axis) | best rate | share, %d seeds | verdicts |\n", seeds);
  std::printf("|---|---:|---:|---|\n");
  for (const Loop& loop : Loops()) {
    const double best = BestRate(loop);
    double lo = 1e300;
    double hi = 0;
    int certified = 0;
    for (int s = 1; s <= seeds; ++s) {
      const lyapcert::Dataset data = lyapcert::MakeDataset(
          lyapcert::Simulate(Spec(loop, best, static_cast<std::uint64_t>(s), offset)));
      const lyapcert::CertifyResult r = lyapcert::Certify(data);
      const double share = r.verification.lambda_max / best;
      lo = std::min(lo, share);
      hi = std::max(hi, share);
      certified += r.verdict == Verdict::kCertified;
      if (std::getenv("VERBOSE"))
        std::fprintf(stderr,
                     "%s seed %d: %s, %.1f %% (trained at %.3g, level rate %.3g, convex Q's "
                     "rate %.3g, %zu samples dropped at steps)\n",
                     loop.name.c_str(), s, std::string(lyapcert::to_string(r.verdict)).c_str(),
                     100 * share, r.lambda_train / best, r.verification.lambda_level / best,
                     r.convex.lambda_max / best, data.samples_dropped_at_jumps);
    }
    std::printf("| %s | %.4g | %.0f–%.0f %% | %d of %d certified |\n", loop.name.c_str(), best,
                100 * lo, 100 * hi, certified, seeds);
  }
  return 0;
}
