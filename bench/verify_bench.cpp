// lyapcert benchmarks — the verifier: V and V̇ + λV for every sample
// (EvaluateCertificate), the verdict with the rate search (Verify) and the
// best certifiable rate alone (CertifiableRate), swept over samples N and
// dimension n, with the linear loop's own Lyapunov matrix as Q (so the rate
// search does its full bisection). They report; they never gate a test.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <map>
#include <utility>

#include "lyapcert/verify.h"
#include "synthetic.h"

namespace {

struct Case {
  lyapcert::Dataset data;
  Eigen::MatrixXd q;
};

const Case& Get(Eigen::Index samples, int axes) {
  static std::map<std::pair<Eigen::Index, int>, Case> cache;
  auto it = cache.find({samples, axes});
  if (it == cache.end()) {
    Case c{lyapcert::bench::LinearLoopDataset(samples, axes), lyapcert::bench::LyapunovQ(axes)};
    it = cache.emplace(std::make_pair(samples, axes), std::move(c)).first;
  }
  return it->second;
}

void Rate(benchmark::State& state, Eigen::Index samples) {
  state.counters["N"] = static_cast<double>(samples);
  state.counters["samples/s"] =
      benchmark::Counter(static_cast<double>(samples) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void BM_EvaluateCertificate(benchmark::State& state) {
  const Case& c = Get(state.range(0), static_cast<int>(state.range(1)));
  benchmark::DoNotOptimize(lyapcert::EvaluateCertificate(c.data, c.q, 0.5));  // warm-up
  for (auto _ : state) benchmark::DoNotOptimize(lyapcert::EvaluateCertificate(c.data, c.q, 0.5));
  Rate(state, state.range(0));
}

void BM_Verify(benchmark::State& state) {
  const Case& c = Get(state.range(0), static_cast<int>(state.range(1)));
  lyapcert::Verdict verdict = lyapcert::Verdict::kNotRun;
  benchmark::DoNotOptimize(lyapcert::Verify(c.data, c.q, 0.5).lambda_max);  // warm-up
  for (auto _ : state) {
    const lyapcert::Verification v = lyapcert::Verify(c.data, c.q, 0.5);
    verdict = v.verdict;
    benchmark::DoNotOptimize(v.lambda_max);
  }
  state.counters["certified"] = verdict == lyapcert::Verdict::kCertified ? 1 : 0;
  Rate(state, state.range(0));
}

void BM_CertifiableRate(benchmark::State& state) {
  const Case& c = Get(state.range(0), static_cast<int>(state.range(1)));
  double rate = 0;
  benchmark::DoNotOptimize(lyapcert::CertifiableRate(c.data, c.q));  // warm-up
  for (auto _ : state) {
    // A const lvalue: DoNotOptimize(double&) uses a "+r" constraint that
    // GCC 12 miscompiles for doubles.
    const double r = lyapcert::CertifiableRate(c.data, c.q);
    benchmark::DoNotOptimize(r);
    rate = r;
  }
  state.counters["lambda_max"] = rate;
  Rate(state, state.range(0));
}

void Sweep(benchmark::internal::Benchmark* b) {
  for (int axes : {1, 2, 6}) {  // n = 2, 4, 12
    for (long samples : {1000L, 10000L, 100000L, 1000000L}) b->Args({samples, axes});
  }
}

}  // namespace

BENCHMARK(BM_EvaluateCertificate)
    ->ArgNames({"N", "axes"})
    ->Apply(Sweep)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Verify)->ArgNames({"N", "axes"})->Apply(Sweep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CertifiableRate)->ArgNames({"N", "axes"})->Apply(Sweep)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
