// lyapcert benchmarks — data ingestion: CSV parse throughput of LoadCsv
// (rows/s, bytes/s) on generated files, with precomputed derivatives (parse
// only) and from positions (parse + local-polynomial differentiation), the
// 10^5-row convex-benchmark log (e, ė, ë given), and MakeDataset on in-memory
// positions (differentiation alone), also of a 3-axis loop whose axes' time
// scales spread 10× (each axis climbs its own window ladder). They report;
// they never gate a test.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

#include "lyapcert/dataset.h"
#include "lyapcert/simulate.h"
#include "synthetic.h"

namespace {

namespace fs = std::filesystem;

// The synthetic loop as positions (r = 0 steps, x = r − e) or errors.
lyapcert::RawSeries Series(Eigen::Index samples, int axes, bool positions) {
  const lyapcert::Dataset d = lyapcert::bench::LinearLoopDataset(samples, axes);
  lyapcert::RawSeries s;
  s.source = "synthetic";
  s.axes = d.axes;
  s.time = d.time;
  const Eigen::MatrixXd e = d.xi.leftCols(axes);
  if (positions) {
    s.reference = Eigen::MatrixXd::Constant(samples, axes, 10.0);
    s.state = s.reference - e;
  } else {
    s.error = e;
    s.error_rate = d.xi.rightCols(axes);
    s.error_accel = d.xi_dot.rightCols(axes);
  }
  return s;
}

lyapcert::ColumnSpec Columns(const std::vector<std::string>& axes, bool positions) {
  lyapcert::ColumnSpec c;
  c.time = "time";
  for (const std::string& a : axes) {
    if (positions) {
      c.reference.push_back(a + "_ref");
      c.state.push_back(a);
    } else {
      c.error.push_back(a + "_err");
      c.error_rate.push_back(a + "_err_rate");
      c.error_accel.push_back(a + "_err_accel");
    }
  }
  return c;
}

// Bytes the dataset's arrays hold per sample: the floor under the peak
// memory of a certify of it (docs/performance.md, "Memory at scale").
double DatasetBytesPerRow(const lyapcert::Dataset& d) {
  const Eigen::Index doubles = d.time.size() + d.xi.size() + d.xi_dot.size() + d.reference.size() +
                               d.state.size() + d.input.size();
  return static_cast<double>(sizeof(double)) * static_cast<double>(doubles) /
         static_cast<double>(std::max<Eigen::Index>(d.samples(), 1));
}

// Args: rows, axes, positions (0: e, ė, ë columns given; 1: r and x only).
// Times LoadCsv of `path` (one untimed warm-up), reports rows/s and MB/s,
// and removes the file.
void TimeLoadCsv(benchmark::State& state, const fs::path& path, const lyapcert::ColumnSpec& columns,
                 Eigen::Index rows) {
  const auto bytes = static_cast<double>(fs::file_size(path));
  const double dataset_bytes = DatasetBytesPerRow(lyapcert::LoadCsv(path.string(), columns));
  for (auto _ : state) {
    const lyapcert::Dataset d = lyapcert::LoadCsv(path.string(), columns);
    benchmark::DoNotOptimize(d.xi.data());
  }
  const auto iterations = static_cast<double>(state.iterations());
  state.counters["rows/s"] =
      benchmark::Counter(static_cast<double>(rows) * iterations, benchmark::Counter::kIsRate);
  state.counters["MB/s"] =
      benchmark::Counter(bytes * iterations / 1e6, benchmark::Counter::kIsRate);
  state.counters["file_MB"] = bytes / 1e6;
  state.counters["dataset_B/row"] = dataset_bytes;
  std::error_code ec;
  fs::remove(path, ec);
}

void BM_LoadCsv(benchmark::State& state) {
  const Eigen::Index rows = state.range(0);
  const int axes = static_cast<int>(state.range(1));
  const bool positions = state.range(2) != 0;
  const lyapcert::RawSeries series = Series(rows, axes, positions);
  const fs::path path =
      fs::temp_directory_path() / ("lyapcert_data_bench_" + std::to_string(rows) + "_" +
                                   std::to_string(axes) + (positions ? "_pos" : "_err") + ".csv");
  lyapcert::WriteCsv(series, path.string());
  TimeLoadCsv(state, path, Columns(series.axes, positions), rows);
}

// The log of `lyapcert certify --method convex` in docs/data.md: the data of
// bench/convex_bench.cpp's BenchData(rows, 1) (cvxopt_baseline.py's
// bench_data) in physical units, columns time,e,de,dde, numbers as %.17g
// (make_logs.py --mode convex-bench writes the same rows, equal up to the
// last digit: libm and NumPy round exp/cos differently).
std::string WriteConvexLog(Eigen::Index rows, const fs::path& path) {
  std::FILE* out = std::fopen(path.string().c_str(), "w");
  if (out == nullptr) throw std::runtime_error("cannot write " + path.string());
  std::fputs("time,e,de,dde\n", out);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const Eigen::Index run = i / 1000;
    const double t = 0.01 * static_cast<double>(i % 1000);
    const double amplitude = 1.0 + static_cast<double>(run % 7) / 3.0;
    const double a = 0.3, w = 2.0, phase = 0.7 * static_cast<double>(run);
    const double decay = amplitude * std::exp(-a * t);
    const double c = std::cos(w * t + phase), s = std::sin(w * t + phase);
    const double noise = 0.01 * std::sin(0.7071 * static_cast<double>(i + 1));
    std::fprintf(out, "%.17g,%.17g,%.17g,%.17g\n", 0.01 * static_cast<double>(i), decay * c + noise,
                 decay * (-a * c - w * s),
                 decay * ((a * a - w * w) * c + 2 * a * w * s) + 10 * noise);
  }
  std::fclose(out);
  return path.string();
}

// LoadCsv of that log (e, ė, ë given: parse, hash, noise floor). Args: rows.
void BM_LoadCsvConvexLog(benchmark::State& state) {
  const Eigen::Index rows = state.range(0);
  const fs::path path =
      fs::temp_directory_path() / ("lyapcert_data_bench_convex_" + std::to_string(rows) + ".csv");
  WriteConvexLog(rows, path);
  lyapcert::ColumnSpec columns;
  columns.time = "time";
  columns.error = {"e"};
  columns.error_rate = {"de"};
  columns.error_accel = {"dde"};
  TimeLoadCsv(state, path, columns, rows);
}

// Differentiation and segmentation of in-memory positions. Args: rows, axes.
void BM_MakeDataset(benchmark::State& state) {
  const Eigen::Index rows = state.range(0);
  const int axes = static_cast<int>(state.range(1));
  const lyapcert::RawSeries series = Series(rows, axes, true);
  const double dataset_bytes = DatasetBytesPerRow(lyapcert::MakeDataset(series));  // warm-up
  for (auto _ : state) {
    const lyapcert::Dataset d = lyapcert::MakeDataset(series);
    benchmark::DoNotOptimize(d.xi.data());
  }
  state.counters["dataset_B/row"] = dataset_bytes;
  state.counters["rows/s"] =
      benchmark::Counter(static_cast<double>(rows) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

// A 3-axis loop (ωn 10, 2, 1 rad/s, docs/verdict.md's noisy-rate table) at
// 100 Hz with 1 % noise and a step on each axis every 10 s: the slow axes'
// own windows are 4–6× the fast one's. Args: rows.
void BM_MakeDatasetSpreadTimeScales(benchmark::State& state) {
  const Eigen::Index rows = state.range(0);
  lyapcert::SimulationSpec spec;
  spec.axes = {"x", "y", "z"};
  spec.stiffness = Eigen::Vector3d(100, 4, 1).asDiagonal();
  spec.damping = Eigen::Vector3d(10, 2, 1.6).asDiagonal();
  spec.sample_period = 0.01;
  spec.duration = static_cast<double>(rows - 1) * spec.sample_period;
  spec.sensor_noise = 0.01;
  for (int k = 0; 10.0 * (k + 1) < spec.duration; ++k)
    spec.steps.push_back({10.0 * (k + 1), k % 3, k % 2 == 0 ? 1.0 : -1.0});
  const lyapcert::RawSeries series = lyapcert::Simulate(spec);
  const lyapcert::Dataset warm = lyapcert::MakeDataset(series);
  for (auto _ : state) {
    const lyapcert::Dataset d = lyapcert::MakeDataset(series);
    benchmark::DoNotOptimize(d.xi.data());
  }
  for (std::size_t k = 0; k < warm.axis_windows.size(); ++k)
    state.counters["window_" + spec.axes[k]] = warm.axis_windows[k];
  state.counters["rows/s"] =
      benchmark::Counter(static_cast<double>(rows) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_LoadCsv)
    ->ArgNames({"rows", "axes", "positions"})
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LoadCsvConvexLog)->ArgNames({"rows"})->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MakeDataset)
    ->ArgNames({"rows", "axes"})
    ->ArgsProduct({{10000, 1000000}, {1, 2}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MakeDatasetSpreadTimeScales)
    ->ArgNames({"rows"})
    ->Arg(100000)
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
