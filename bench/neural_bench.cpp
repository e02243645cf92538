// lyapcert benchmarks — the neural learner: one training epoch (forward,
// backward, hinge loss over every sample) swept over samples N, dimension n
// and network width; the hinge loss alone; the reference method's per-sample
// network epoch; a whole LearnNeural run. One thread throughout. They report;
// they never gate a test.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <map>
#include <random>
#include <utility>

#include "learn/neural/objectives.h"
#include "lyapcert/learn.h"
#include "lyapcert/scaling.h"
#include "synthetic.h"

namespace {

using lyapcert::bench::LinearLoopDataset;

constexpr double kLambdaScaled = 0.1;  // Certify's default training rate
constexpr std::uint64_t kSeed = 1;

// Scaled data, cached across benchmark repetitions of the same (N, axes).
const lyapcert::ScaledData& Scaled(Eigen::Index samples, int axes) {
  static std::map<std::pair<Eigen::Index, int>, lyapcert::ScaledData> cache;
  auto it = cache.find({samples, axes});
  if (it == cache.end()) {
    it = cache
             .emplace(std::make_pair(samples, axes),
                      lyapcert::Scale(LinearLoopDataset(samples, axes)))
             .first;
  }
  return it->second;
}

void SetCounters(benchmark::State& state, Eigen::Index samples, double epochs_per_iteration) {
  state.counters["N"] = static_cast<double>(samples);
  state.counters["sample_epochs/s"] = benchmark::Counter(
      static_cast<double>(samples) * epochs_per_iteration * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate);
}

// One epoch of the default learner: network on its 256 strided inputs, the
// constant normalised Q̃, the hinge loss and its gradient over all N samples,
// backpropagation. Args: N, axes, width (two hidden layers).
void BM_NeuralEpoch(benchmark::State& state) {
  const Eigen::Index samples = state.range(0);
  const int axes = static_cast<int>(state.range(1));
  const int width = static_cast<int>(state.range(2));
  const lyapcert::ScaledData& data = Scaled(samples, axes);
  const lyapcert::NeuralOptions defaults;
  Eigen::MatrixXd inputs(std::min<Eigen::Index>(samples, defaults.network_samples), 2 * axes);
  for (Eigen::Index r = 0; r < inputs.rows(); ++r) {
    inputs.row(r) = data.xi.row(r * samples / inputs.rows());
  }
  lyapcert::internal::NeuralObjective objective(inputs, data.xi, data.xi_dot, kLambdaScaled,
                                                defaults.gamma, {width, width},
                                                defaults.max_condition);
  std::mt19937_64 rng(kSeed);
  Eigen::VectorXd params = objective.Initialize(rng);
  Eigen::VectorXd gradient(params.size());
  Eigen::MatrixXd q;
  // Untimed warm-up: the first call touches the fresh workspace (page faults).
  benchmark::DoNotOptimize(objective.Evaluate(params, &gradient, &q));
  for (auto _ : state) {
    benchmark::DoNotOptimize(objective.Evaluate(params, &gradient, &q));
    benchmark::ClobberMemory();
  }
  SetCounters(state, samples, 1.0);
}

// The hinge loss of a constant Q and its gradient (internal::HingeLoss; includes
// building the N x n(n+1)/2 feature matrix each call). Args: N, axes.
void BM_HingeLoss(benchmark::State& state) {
  const Eigen::Index samples = state.range(0);
  const int axes = static_cast<int>(state.range(1));
  const lyapcert::ScaledData& data = Scaled(samples, axes);
  const Eigen::MatrixXd q = Eigen::MatrixXd::Identity(2 * axes, 2 * axes);
  Eigen::MatrixXd gradient;
  // Each call builds its own feature matrix: that cost is part of HingeLoss.
  benchmark::DoNotOptimize(lyapcert::internal::HingeLoss(data, q, kLambdaScaled, 1e-2, &gradient));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        lyapcert::internal::HingeLoss(data, q, kLambdaScaled, 1e-2, &gradient));
  }
  SetCounters(state, samples, 1.0);
}

// The reference method's epoch in C++: the network on every sample (per-sample
// Q_i), vectorised over samples. Args: N, axes, width. (Up to 10⁵: its
// workspace holds every layer's activations for every sample.)
void BM_PaperEpoch(benchmark::State& state) {
  const Eigen::Index samples = state.range(0);
  const int axes = static_cast<int>(state.range(1));
  const int width = static_cast<int>(state.range(2));
  const lyapcert::ScaledData& data = Scaled(samples, axes);
  lyapcert::internal::PaperObjective objective(data.xi, data.xi_dot, 0.1, 1e-4, {width, width});
  std::mt19937_64 rng(kSeed);
  Eigen::VectorXd params = objective.Initialize(rng);
  Eigen::VectorXd gradient(params.size());
  benchmark::DoNotOptimize(objective.Evaluate(params, &gradient, nullptr));  // warm-up
  for (auto _ : state) {
    benchmark::DoNotOptimize(objective.Evaluate(params, &gradient, nullptr));
    benchmark::ClobberMemory();
  }
  SetCounters(state, samples, 1.0);
}

// A whole LearnNeural run through the public API: 100 epochs, 1 restart,
// 1 thread (what `certify --epochs 100 --restarts 1 --threads 1` trains).
// Args: N, axes.
void BM_LearnNeural100(benchmark::State& state) {
  const Eigen::Index samples = state.range(0);
  const int axes = static_cast<int>(state.range(1));
  const lyapcert::ScaledData& data = Scaled(samples, axes);
  lyapcert::NeuralOptions options;
  options.epochs = 100;
  options.restarts = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(lyapcert::LearnNeural(data, kLambdaScaled, options, kSeed, 1));
  }
  SetCounters(state, samples, 100.0);
}

void SamplesByAxes(benchmark::internal::Benchmark* b, bool with_width) {
  for (int axes : {1, 2, 6}) {  // n = 2, 4, 12
    for (long samples : {1000L, 10000L, 100000L, 1000000L}) {
      if (with_width) {
        b->Args({samples, axes, 32});
      } else {
        b->Args({samples, axes});
      }
    }
  }
}

void NeuralSweep(benchmark::internal::Benchmark* b) {
  SamplesByAxes(b, true);
  // Width sweep at N = 10⁴.
  for (int axes : {1, 2, 6}) {
    for (int width : {16, 64}) b->Args({10000, axes, width});
  }
}

}  // namespace

BENCHMARK(BM_NeuralEpoch)
    ->ArgNames({"N", "axes", "width"})
    ->Apply(NeuralSweep)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HingeLoss)
    ->ArgNames({"N", "axes"})
    ->Apply([](benchmark::internal::Benchmark* b) { SamplesByAxes(b, false); })
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperEpoch)
    ->ArgNames({"N", "axes", "width"})
    ->Args({1000, 1, 32})
    ->Args({10000, 1, 32})
    ->Args({100000, 1, 32})
    ->Args({10000, 1, 16})
    ->Args({10000, 1, 64})
    ->Args({10000, 2, 32})
    ->Args({10000, 6, 32})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LearnNeural100)
    ->ArgNames({"N", "axes"})
    ->Args({2010, 1})
    ->Args({10000, 1})
    ->Args({10000, 2})
    ->Args({100000, 1})
    ->Args({1000000, 1})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
