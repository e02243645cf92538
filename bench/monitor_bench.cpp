// Latency of one re-certification of the monitor's window (docs/monitor.md):
// building the dataset from the ring buffer's rows (derivatives included),
// then the warm path (the previous Q re-verified) or a cold learn + verify.
// Windows slide over a stable log in steps of 2 s, as `--every 2` does; the
// p50/p99/max of the per-evaluation wall times are reported as counters.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "lyapcert/certify.h"
#include "lyapcert/dataset.h"
#include "lyapcert/simulate.h"
#include "lyapcert/verify.h"
#include "monitor/recertify.h"
#include "monitor/scenario.h"
#include "support/allocator.h"

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kSamplePeriod = 0.01;  // the scenario's 100 Hz
constexpr double kSlide = 2.0;          // --every 2

// A stable log long enough for many windows of `samples` rows.
const lyapcert::RawSeries& StableLog() {
  static const lyapcert::RawSeries log = [] {
    lyapcert::SimulationSpec spec = lyapcert::monitor::LosingDampingSpec(400, 1e9);
    spec.change_time = std::numeric_limits<double>::infinity();
    return lyapcert::Simulate(spec);
  }();
  return log;
}

lyapcert::RawSeries Slice(const lyapcert::RawSeries& log, Eigen::Index begin, Eigen::Index n) {
  lyapcert::RawSeries out;
  out.source = "bench";
  out.axes = log.axes;
  out.time = log.time.segment(begin, n);
  out.reference = log.reference.middleRows(begin, n);
  out.state = log.state.middleRows(begin, n);
  return out;
}

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::min<double>(
      static_cast<double>(v.size() - 1), std::ceil(p * static_cast<double>(v.size())) - 1));
  return v[i];
}

void Report(benchmark::State& state, const std::vector<double>& ms) {
  if (ms.empty()) return;
  state.counters["p50_ms"] = Percentile(ms, 0.50);
  state.counters["p99_ms"] = Percentile(ms, 0.99);
  state.counters["max_ms"] = *std::max_element(ms.begin(), ms.end());
}

// Windows of `samples` rows ending 2 s apart.
std::vector<lyapcert::RawSeries> Windows(Eigen::Index samples, int count) {
  const lyapcert::RawSeries& log = StableLog();
  const auto slide = static_cast<Eigen::Index>(kSlide / kSamplePeriod);
  std::vector<lyapcert::RawSeries> windows;
  for (int k = 0; k < count; ++k) {
    const Eigen::Index begin = 1000 + k * slide;  // after the first excursions
    if (begin + samples > log.time.size()) break;
    windows.push_back(Slice(log, begin, samples));
  }
  return windows;
}

// The steady state: the previous certificate still holds on the new window.
void BM_MonitorWarmRecertify(benchmark::State& state) {
  const auto windows = Windows(state.range(0), 100);
  lyapcert::CertifyOptions options;
  lyapcert::monitor::Recertifier recertifier(options, 0, kSlide);
  (void)recertifier.Evaluate(windows.front(), {});
  std::vector<double> ms;
  std::size_t k = 1, warm = 0, certified = 0;
  for (auto _ : state) {
    const auto start = Clock::now();
    const lyapcert::MonitorEvaluation e = recertifier.Evaluate(windows[k], {});
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    warm += e.warm ? 1 : 0;
    certified += e.status == lyapcert::Verdict::kCertified ? 1 : 0;
    k = k + 1 < windows.size() ? k + 1 : 1;
  }
  Report(state, ms);
  state.counters["warm_share"] = static_cast<double>(warm) / static_cast<double>(ms.size());
  state.counters["certified_share"] =
      static_cast<double>(certified) / static_cast<double>(ms.size());
}
BENCHMARK(BM_MonitorWarmRecertify)
    ->Arg(3000)
    ->Arg(10000)
    ->Iterations(99)
    ->Unit(benchmark::kMillisecond);

// The parts of the warm path: derivatives (MakeDataset) and one Verify.
void BM_MonitorMakeDataset(benchmark::State& state) {
  const auto windows = Windows(state.range(0), 20);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(lyapcert::MakeDataset(windows[k], {}));
    k = (k + 1) % windows.size();
  }
}
BENCHMARK(BM_MonitorMakeDataset)->Arg(3000)->Arg(10000)->Unit(benchmark::kMillisecond);

// The same with the differentiator window given (as the monitor does once
// the first window has chosen it).
void BM_MonitorMakeDatasetFixedWindow(benchmark::State& state) {
  const auto windows = Windows(state.range(0), 20);
  lyapcert::LoadOptions load;
  load.smooth_seconds = lyapcert::MakeDataset(windows.front(), {}).smoothing_window;
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(lyapcert::MakeDataset(windows[k], load));
    k = (k + 1) % windows.size();
  }
}
BENCHMARK(BM_MonitorMakeDatasetFixedWindow)->Arg(3000)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_MonitorVerifyOnce(benchmark::State& state) {
  const auto windows = Windows(state.range(0), 2);
  const lyapcert::Dataset data = lyapcert::MakeDataset(windows.front(), {});
  const lyapcert::CertifyResult learned = lyapcert::Certify(data);
  for (auto _ : state) {
    benchmark::DoNotOptimize(lyapcert::Verify(data, learned.q, learned.lambda));
  }
}
BENCHMARK(BM_MonitorVerifyOnce)->Arg(3000)->Arg(10000)->Unit(benchmark::kMillisecond);

// No usable previous certificate: learn afresh (the default neural learner).
void BM_MonitorColdRecertify(benchmark::State& state) {
  const auto windows = Windows(state.range(0), 10);
  lyapcert::CertifyOptions options;
  std::vector<double> ms;
  std::size_t k = 0;
  for (auto _ : state) {
    lyapcert::monitor::Recertifier recertifier(options, 0, kSlide);
    const auto start = Clock::now();
    benchmark::DoNotOptimize(recertifier.Evaluate(windows[k], {}));
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    k = (k + 1) % windows.size();
  }
  Report(state, ms);
}
BENCHMARK(BM_MonitorColdRecertify)
    ->Arg(3000)
    ->Arg(10000)
    ->Iterations(10)
    ->Unit(benchmark::kMillisecond);

// Every evaluation of a replay at 10⁴ samples per window, learning ones
// included (issue 11): a 100 Hz loop with moving references (a window of
// 100 s) that loses its damping at t = 250 s, evaluated every 2 s of log
// time from t = 100 s. The evaluations run as live: the Q of a background
// learning is adopted when it is ready, with `gap` ms of wall time between
// two evaluations (range(1); the log's 2 s would be 2000 ms) during which
// the learner runs on the other core. Counters: p50/p99/max over all
// evaluations, the share that adopted a learned Q, started a learning, or
// were certified.
const lyapcert::RawSeries& ChangingLog() {
  static const lyapcert::RawSeries log = [] {
    lyapcert::SimulationSpec spec = lyapcert::monitor::MovingReferenceSpec(1, 100, 400, 7);
    spec.change_time = 250;
    spec.damping_after = Eigen::MatrixXd::Constant(1, 1, -0.4);
    return lyapcert::Simulate(spec);
  }();
  return log;
}

void BM_MonitorEveryEvaluation(benchmark::State& state) {
  const lyapcert::RawSeries& log = ChangingLog();
  const Eigen::Index samples = state.range(0);
  const auto gap = std::chrono::milliseconds(state.range(1));
  const auto slide = static_cast<Eigen::Index>(kSlide / kSamplePeriod);
  std::vector<double> ms;
  std::size_t adopted = 0, started = 0, certified = 0, not_certified = 0;
  for (auto _ : state) {
    lyapcert::monitor::Recertifier recertifier(lyapcert::CertifyOptions{}, 0, kSlide);
    bool learning = false;
    for (Eigen::Index end = samples; end <= log.time.size(); end += slide) {
      const lyapcert::RawSeries window = Slice(log, end - samples, samples);
      const auto start = Clock::now();
      const lyapcert::MonitorEvaluation e = recertifier.Evaluate(window, {});
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
      adopted += !e.warm && e.status != lyapcert::Verdict::kInconclusive ? 1 : 0;
      started += e.learning && !learning ? 1 : 0;
      learning = e.learning;
      certified += e.status == lyapcert::Verdict::kCertified ? 1 : 0;
      not_certified += e.status == lyapcert::Verdict::kNotCertified ? 1 : 0;
      state.PauseTiming();
      std::this_thread::sleep_for(gap);
      state.ResumeTiming();
    }
  }
  Report(state, ms);
  const auto n = static_cast<double>(ms.size());
  state.counters["evaluations"] = n;
  state.counters["learned_share"] = static_cast<double>(adopted) / n;
  state.counters["learning_started"] = static_cast<double>(started);
  state.counters["certified_share"] = static_cast<double>(certified) / n;
  state.counters["not_certified_share"] = static_cast<double>(not_certified) / n;
}
BENCHMARK(BM_MonitorEveryEvaluation)
    ->Args({10000, 200})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace

// With the CLI's allocator settings: the benchmark measures what `lyapcert
// monitor` does.
int main(int argc, char** argv) {
  lyapcert::support::TuneAllocator();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
