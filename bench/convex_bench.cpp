// Benchmarks of the exact convex learner (docs/convex.md): SolveConvex
// (kMax, kCvar, kHinge) and SolveConvexRate (lambda_max), over N samples and
// dimension n (wall time and the CPU time of the whole process, OpenBLAS
// threads included). The data come from a seed-free formula shared
// with bench/reference/cvxopt_baseline.py, so both solve the same programme.
#include <benchmark/benchmark.h>

#include <cmath>

#include "lyapcert/convex.h"

namespace lyapcert {
namespace {

// Runs of 1000 samples (dt = 0.01 s) of m damped oscillations with a
// deterministic "noise"; axis k: e = A·exp(−a t)·cos(w t + φ) + noise.
// Learning coordinates as lyapcert's Scale (unit RMS, time unit 1/rate_scale).
ScaledData BenchData(Eigen::Index count, int m) {
  const int n = 2 * m;
  Eigen::MatrixXd xi(count, n), xi_dot(count, n);
  for (Eigen::Index i = 0; i < count; ++i) {
    const Eigen::Index run = i / 1000;
    const double t = 0.01 * static_cast<double>(i % 1000);
    const double amplitude = 1.0 + static_cast<double>(run % 7) / 3.0;
    for (int k = 0; k < m; ++k) {
      const double a = 0.3 + 0.1 * k, w = 2.0 + 0.5 * k, phase = 0.7 * static_cast<double>(run + k);
      const double decay = amplitude * std::exp(-a * t);
      const double c = std::cos(w * t + phase), s = std::sin(w * t + phase);
      const double noise = 0.01 * std::sin(0.7071 * static_cast<double>((i + 1) * (k + 1)));
      const double e = decay * c + noise;
      const double e_dot = decay * (-a * c - w * s);
      const double e_ddot = decay * ((a * a - w * w) * c + 2 * a * w * s) + 10 * noise;
      xi(i, k) = e;
      xi(i, m + k) = e_dot;
      xi_dot(i, k) = e_dot;
      xi_dot(i, m + k) = e_ddot;
    }
  }
  ScaledData data;
  data.scale = (xi.colwise().squaredNorm() / static_cast<double>(count)).cwiseSqrt().transpose();
  data.rate_scale = 0;
  for (int k = 0; k < m; ++k) data.rate_scale += data.scale(m + k) / data.scale(k) / m;
  data.xi = xi * data.scale.cwiseInverse().asDiagonal();
  data.xi_dot = xi_dot * data.scale.cwiseInverse().asDiagonal() / data.rate_scale;
  return data;
}

void BM_SolveConvex(benchmark::State& state) {
  const Eigen::Index count = state.range(0);
  const int n = static_cast<int>(state.range(1));
  const ScaledData data = BenchData(count, n / 2);
  const double lambda = 0.5 / data.rate_scale;  // λ = 0.5 1/s
  ConvexResult result;
  for (auto _ : state) {
    result = SolveConvex(data, lambda);
    // Not DoNotOptimize(double&): its "+r" constraint corrupts doubles on GCC 12.
    benchmark::DoNotOptimize(result.q_scaled.data());
  }
  state.counters["epsilon"] = result.epsilon_scaled;
  state.counters["gap"] = result.epsilon_scaled - result.lower_bound;
  state.counters["rounds"] = result.rounds;
  state.counters["working_set"] = static_cast<double>(result.working_set);
  state.counters["optimal"] = result.status == ConvexStatus::kOptimal;
}
BENCHMARK(BM_SolveConvex)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {2, 4, 12}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->MeasureProcessCPUTime();

// kCvar (β = 0.05) and kHinge (γ = 0.01): working-set LPs with one slack per
// member, by the interior point.
void SolveSlacked(benchmark::State& state, ConvexObjective objective) {
  const ScaledData data = BenchData(state.range(0), static_cast<int>(state.range(1)) / 2);
  ConvexOptions options;
  options.objective = objective;
  ConvexResult result;
  for (auto _ : state) {
    result = SolveConvex(data, 0.5 / data.rate_scale, options);
    benchmark::DoNotOptimize(result.q_scaled.data());
  }
  state.counters["objective"] = result.objective_scaled;
  state.counters["gap"] = result.objective_scaled - result.lower_bound;
  state.counters["rounds"] = result.rounds;
  state.counters["iterations"] = result.iterations;
  state.counters["working_set"] = static_cast<double>(result.working_set);
  state.counters["optimal"] = result.status == ConvexStatus::kOptimal;
}
void BM_SolveConvexCvar(benchmark::State& state) { SolveSlacked(state, ConvexObjective::kCvar); }
void BM_SolveConvexHinge(benchmark::State& state) { SolveSlacked(state, ConvexObjective::kHinge); }
BENCHMARK(BM_SolveConvexCvar)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {2, 4, 12}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->MeasureProcessCPUTime();
BENCHMARK(BM_SolveConvexHinge)
    ->ArgsProduct({{1000, 10000, 100000}, {2, 4, 12}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->MeasureProcessCPUTime();

void BM_ConvexLambdaMax(benchmark::State& state) {
  const ScaledData data = BenchData(state.range(0), static_cast<int>(state.range(1)) / 2);
  ConvexRate rate;
  for (auto _ : state) {
    rate = SolveConvexRate(data);
    benchmark::DoNotOptimize(rate.q_scaled.data());
  }
  state.counters["lambda_max"] = rate.lambda_scaled * data.rate_scale;
  state.counters["steps"] = rate.steps;
}
BENCHMARK(BM_ConvexLambdaMax)
    ->ArgsProduct({{100000}, {2, 12}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace lyapcert

BENCHMARK_MAIN();
