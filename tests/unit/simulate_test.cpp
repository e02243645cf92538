#include "lyapcert/simulate.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <system_error>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "lyapcert/error.h"
#include "simulate/fixtures.h"

namespace lyapcert {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// ---- helpers ---------------------------------------------------------------

MatrixXd ClosedLoop(const MatrixXd& stiffness, const MatrixXd& damping) {
  const Index m = stiffness.rows();
  MatrixXd a = MatrixXd::Zero(2 * m, 2 * m);
  a.topRightCorner(m, m).setIdentity();
  a.bottomLeftCorner(m, m) = -stiffness;
  a.bottomRightCorner(m, m) = -damping;
  return a;
}

// Largest real part of the eigenvalues of [0 I; −K −D] (< 0: Hurwitz).
double SpectralAbscissa(const MatrixXd& stiffness, const MatrixXd& damping) {
  Eigen::EigenSolver<MatrixXd> solver(ClosedLoop(stiffness, damping), false);
  return solver.eigenvalues().real().maxCoeff();
}

SimulationSpec Oscillator(double omega, double zeta) {
  SimulationSpec spec;
  spec.name = "oscillator";
  spec.axes = {"x"};
  spec.stiffness = MatrixXd::Constant(1, 1, omega * omega);
  spec.damping = MatrixXd::Constant(1, 1, 2 * zeta * omega);
  return spec;
}

// Underdamped solution of ë = −ω² e − 2ζω ė from (e0, v0) after time t.
double DampedSolution(double omega, double zeta, double e0, double v0, double t) {
  const double sigma = zeta * omega;
  const double omega_d = omega * std::sqrt(1 - zeta * zeta);
  return std::exp(-sigma * t) *
         (e0 * std::cos(omega_d * t) + (v0 + sigma * e0) / omega_d * std::sin(omega_d * t));
}

double DampedRate(double omega, double zeta, double e0, double v0, double t) {
  const double h = 1e-6;  // central difference: O(h²) ≈ 1e-12, enough here
  return (DampedSolution(omega, zeta, e0, v0, t + h) - DampedSolution(omega, zeta, e0, v0, t - h)) /
         (2 * h);
}

MatrixXd Errors(const RawSeries& series) { return series.reference - series.state; }

double StdDev(const VectorXd& values) {
  const double mean = values.mean();
  return std::sqrt((values.array() - mean).square().sum() / static_cast<double>(values.size() - 1));
}

// Expects `statement` to throw InputError whose message contains `needle`.
#define EXPECT_INPUT_ERROR(statement, needle)                              \
  do {                                                                     \
    try {                                                                  \
      statement;                                                           \
      ADD_FAILURE() << "no InputError thrown";                             \
    } catch (const InputError& error) {                                    \
      EXPECT_NE(std::string(error.what()).find(needle), std::string::npos) \
          << "message: " << error.what();                                  \
    }                                                                      \
  } while (false)

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream stream(line);
  while (std::getline(stream, cell, ',')) cells.push_back(cell);
  return cells;
}

Csv ReadCsv(const std::string& path) {
  Csv csv;
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  std::string line;
  std::getline(in, line);
  csv.header = Split(line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    for (const std::string& cell : Split(line)) {
      double value = std::numeric_limits<double>::quiet_NaN();
      const auto result = std::from_chars(cell.data(), cell.data() + cell.size(), value);
      EXPECT_TRUE(result.ec == std::errc() && result.ptr == cell.data() + cell.size())
          << "cell '" << cell << "' in " << path;
      row.push_back(value);
    }
    EXPECT_EQ(row.size(), csv.header.size()) << path;
    csv.rows.push_back(row);
  }
  return csv;
}

SimulationSpec SuiteSpec(const std::string& name) {
  for (const LabelledCase& c : LabelledSuite()) {
    if (c.spec.name == name) return c.spec;
  }
  ADD_FAILURE() << "no suite case " << name;
  return SimulationSpec{};
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("lyapcert_simulate_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

// ---- the integrator ----------------------------------------------------------

TEST(SimulateTest, DampedOscillatorMatchesAnalyticSolution) {
  const double omega = 2.0, zeta = 0.3, e0 = 1.0, v0 = 0.5;
  SimulationSpec spec = Oscillator(omega, zeta);
  spec.duration = 10;
  spec.sample_period = 0.01;
  spec.initial_error = VectorXd::Constant(1, e0);
  spec.initial_error_rate = VectorXd::Constant(1, v0);
  const RawSeries series = Simulate(spec);
  ASSERT_EQ(series.time.size(), 1001);
  EXPECT_DOUBLE_EQ(series.time(1000), 10.0);
  const MatrixXd e = Errors(series);
  double worst = 0;
  for (Index k = 0; k < series.time.size(); ++k) {
    worst =
        std::max(worst, std::abs(e(k, 0) - DampedSolution(omega, zeta, e0, v0, series.time(k))));
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(SimulateTest, StepBetweenSamplesIsIntegratedAtItsOwnTime) {
  // The step at t = 3.3337 lies between samples; e jumps by the step, ė is
  // continuous; a reference offset of 100 shifts r and x alike.
  const double omega = 3.0, zeta = 0.5, e0 = 0.4, t_step = 3.3337, jump = -1.25;
  SimulationSpec spec = Oscillator(omega, zeta);
  spec.duration = 8;
  spec.sample_period = 0.01;
  spec.reference_offset = 100;
  spec.initial_error = VectorXd::Constant(1, e0);
  spec.steps = {{t_step, 0, jump}};
  const RawSeries series = Simulate(spec);
  const double e_before = DampedSolution(omega, zeta, e0, 0, t_step);
  const double v_before = DampedRate(omega, zeta, e0, 0, t_step);
  const MatrixXd e = Errors(series);
  double worst = 0;
  for (Index k = 0; k < series.time.size(); ++k) {
    const double t = series.time(k);
    const double expected =
        t < t_step ? DampedSolution(omega, zeta, e0, 0, t)
                   : DampedSolution(omega, zeta, e_before + jump, v_before, t - t_step);
    worst = std::max(worst, std::abs(e(k, 0) - expected));
    EXPECT_EQ(series.reference(k, 0), t < t_step ? 100.0 : 100.0 + jump) << "t = " << t;
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(SimulateTest, CoupledAxesMatchMatrixExponential) {
  SimulationSpec spec;
  spec.axes = {"x", "y"};
  spec.stiffness = (MatrixXd(2, 2) << 4.0, 1.0, 0.5, 3.0).finished();
  spec.damping = (MatrixXd(2, 2) << 2.6, 0.4, 0.2, 2.2).finished();
  spec.duration = 5;
  spec.sample_period = 0.05;
  spec.initial_error = (VectorXd(2) << 1.0, -0.5).finished();
  spec.initial_error_rate = (VectorXd(2) << 0.0, 2.0).finished();
  const RawSeries series = Simulate(spec);
  const MatrixXd a = ClosedLoop(spec.stiffness, spec.damping);
  VectorXd xi0(4);
  xi0 << spec.initial_error, spec.initial_error_rate;
  const MatrixXd e = Errors(series);
  for (Index k = 0; k < series.time.size(); ++k) {
    const MatrixXd at = a * series.time(k);
    const VectorXd xi = at.exp() * xi0;
    EXPECT_NEAR(e(k, 0), xi(0), 1e-8);
    EXPECT_NEAR(e(k, 1), xi(1), 1e-8);
  }
}

TEST(SimulateTest, DampingChangesAtChangeTime) {
  SimulationSpec spec = Oscillator(2.0, 0.7);
  spec.duration = 30;
  spec.sample_period = 0.01;
  spec.initial_error = VectorXd::Constant(1, 1.0);
  spec.steps = {{12, 0, 1.0}};
  const RawSeries before = Simulate(spec);
  spec.change_time = 15.005;  // between two samples
  spec.damping_after = MatrixXd::Constant(1, 1, -0.4);
  const RawSeries after = Simulate(spec);
  const MatrixXd e_before = Errors(before), e_after = Errors(after);
  for (Index k = 0; k <= 1500; ++k) ASSERT_EQ(e_before(k, 0), e_after(k, 0)) << k;
  // From 15.005 s on, ë = −4e + 0.4ė grows like e^{0.2 t}: 20 fold in 15 s.
  const double late = e_after.col(0).tail(500).cwiseAbs().maxCoeff();
  const double at_change = e_after.col(0).segment(1400, 200).cwiseAbs().maxCoeff();
  EXPECT_GT(late, 5 * at_change);
  EXPECT_LT(e_before.col(0).tail(500).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(SimulateTest, SaturationBoundsTheAcceleration) {
  SimulationSpec spec = Oscillator(2.0, 0.7);
  spec.duration = 30;
  spec.sample_period = 0.001;
  spec.control_limit = 1.5;
  spec.steps = {{1.0, 0, 4.0}, {10.0, 0, -6.0}};
  const RawSeries series = Simulate(spec);
  const MatrixXd e = Errors(series);
  const double h = spec.sample_period;
  double peak = 0;
  for (Index k = 1; k + 1 < series.time.size(); ++k) {
    const double t = series.time(k);
    if (std::abs(t - 1.0) < 3 * h || std::abs(t - 10.0) < 3 * h) continue;  // the jumps
    const double accel = (e(k + 1, 0) - 2 * e(k, 0) + e(k - 1, 0)) / (h * h);
    peak = std::max(peak, std::abs(accel));
  }
  // Second differences see ë to O(h²); the loop does saturate (demand 16, 24).
  EXPECT_LT(peak, spec.control_limit * (1 + 1e-3));
  EXPECT_GT(peak, spec.control_limit * (1 - 1e-3));
  // ... and still settles.
  EXPECT_LT(std::abs(e(series.time.size() - 1, 0)), 1e-3);
}

TEST(SimulateTest, VanDerPolSettlesToTwiceTheAmplitudeParameter) {
  SimulationSpec spec = Oscillator(2.0, 0.0);
  spec.limit_cycle_amplitude = 0.5;
  spec.limit_cycle_gain = 0.4;
  spec.duration = 80;
  spec.sample_period = 0.005;
  spec.initial_error = VectorXd::Constant(1, 0.05);
  const RawSeries series = Simulate(spec);
  const VectorXd e = Errors(series).col(0);
  const double late_amplitude = e.tail(4000).cwiseAbs().maxCoeff();  // last 20 s
  EXPECT_NEAR(late_amplitude, 2 * spec.limit_cycle_amplitude, 0.01);
  // From a start outside the cycle it shrinks to the same amplitude.
  spec.initial_error = VectorXd::Constant(1, 2.5);
  const VectorXd outside = Errors(Simulate(spec)).col(0);
  EXPECT_NEAR(outside.tail(4000).cwiseAbs().maxCoeff(), 2 * spec.limit_cycle_amplitude, 0.01);
}

// ---- noise, quantisation, jitter, seeds ------------------------------------

TEST(SimulateTest, SensorNoiseHasTheStatedStandardDeviation) {
  SimulationSpec spec = Oscillator(2.0, 0.7);
  spec.duration = 100;
  spec.sample_period = 0.01;
  spec.reference_offset = 5;
  spec.sensor_noise = 0.03;
  const RawSeries series = Simulate(spec);
  const VectorXd noise = series.state.col(0).array() - 5.0;  // the loop rests at r
  const double n = static_cast<double>(noise.size());
  // Sample std has relative std 1/sqrt(2N) ≈ 0.7 %; allow 5 of those.
  EXPECT_NEAR(StdDev(noise), spec.sensor_noise, spec.sensor_noise * 5 / std::sqrt(2 * n));
  EXPECT_NEAR(noise.mean(), 0.0, 5 * spec.sensor_noise / std::sqrt(n));
  // White: lag-1 autocorrelation within 5/sqrt(N) of zero.
  const VectorXd centred = noise.array() - noise.mean();
  const double lag1 =
      centred.head(noise.size() - 1).dot(centred.tail(noise.size() - 1)) / centred.squaredNorm();
  EXPECT_LT(std::abs(lag1), 5 / std::sqrt(n));
}

TEST(SimulateTest, DisturbanceIsBandLimitedWithTheStatedStd) {
  // A stiff loop follows the gust quasi-statically: e ≈ −w/ω².
  const double omega = 20;
  SimulationSpec spec = Oscillator(omega, 1.0);
  spec.duration = 800;
  spec.sample_period = 0.05;
  spec.disturbance = 2.0;
  spec.disturbance_bandwidth = 0.5;
  const RawSeries series = Simulate(spec);
  const VectorXd w = -Errors(series).col(0) * omega * omega;
  // About duration·β/2 = 200 independent values: the std is known to ~5 %.
  EXPECT_NEAR(StdDev(w), spec.disturbance, 0.15 * spec.disturbance);
  // Autocorrelation at lag 1/β is e^{-1}.
  const Index lag = static_cast<Index>(std::round(1 / (spec.disturbance_bandwidth * 0.05)));
  const VectorXd c = w.array() - w.mean();
  const double rho = c.head(c.size() - lag).dot(c.tail(c.size() - lag)) / c.squaredNorm();
  EXPECT_NEAR(rho, std::exp(-1.0), 0.15);
}

TEST(SimulateTest, QuantisedStateIsAMultipleOfTheStep) {
  SimulationSpec spec = Oscillator(0.05, 0.7);
  spec.duration = 1200;
  spec.sample_period = 5;
  spec.reference_offset = 30000;
  spec.steps = {{50, 0, 1000}};
  spec.sensor_noise = 4;
  spec.quantization = 25;
  const RawSeries series = Simulate(spec);
  std::set<double> distinct;
  for (Index k = 0; k < series.time.size(); ++k) {
    const double units = series.state(k, 0) / spec.quantization;
    EXPECT_NEAR(units, std::round(units), 1e-9) << series.state(k, 0);
    distinct.insert(series.state(k, 0));
  }
  EXPECT_GT(distinct.size(), 12u);  // the step is visible through the quantiser
}

TEST(SimulateTest, JitterKeepsTimeStrictlyIncreasing) {
  SimulationSpec spec = Oscillator(0.05, 0.7);
  spec.duration = 3600;
  spec.sample_period = 7;
  spec.sample_jitter = 0.9;
  const RawSeries series = Simulate(spec);
  const VectorXd& t = series.time;
  ASSERT_EQ(t.size(), 515);
  EXPECT_EQ(t(0), 0.0);
  double smallest = std::numeric_limits<double>::infinity(), largest = 0;
  for (Index k = 1; k < t.size(); ++k) {
    const double dt = t(k) - t(k - 1);
    ASSERT_GT(dt, 0) << k;
    smallest = std::min(smallest, dt);
    largest = std::max(largest, dt);
    EXPECT_LE(std::abs(t(k) - static_cast<double>(k) * 7), 0.5 * 0.9 * 7 + 1e-9);
  }
  EXPECT_GE(smallest, 7 * (1 - 0.9) - 1e-9);
  EXPECT_GT(largest - smallest, 7.0);  // the jitter is real
}

TEST(SimulateTest, SameSeedSameLogOtherSeedOtherLog) {
  SimulationSpec spec = SuiteSpec("well_damped");
  spec.sample_jitter = 0.2;
  const RawSeries a = Simulate(spec), b = Simulate(spec);
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.reference, b.reference);
  spec.seed += 1;
  const RawSeries c = Simulate(spec);
  EXPECT_NE(a.state, c.state);
  EXPECT_NE(a.time, c.time);
}

TEST(SimulateTest, StreamsAreIndependent) {
  // Gusts alone, noise alone, and both: the noise sequence of "both" is
  // exactly the noise of "noise alone", the dynamics those of "gusts alone".
  SimulationSpec gusts = Oscillator(2.0, 0.7);
  gusts.duration = 20;
  gusts.disturbance = 0.5;
  SimulationSpec noise = Oscillator(2.0, 0.7);
  noise.duration = 20;
  noise.sensor_noise = 0.01;
  SimulationSpec both = gusts;
  both.sensor_noise = 0.01;
  const MatrixXd added = Simulate(both).state - Simulate(gusts).state;
  const MatrixXd alone = Simulate(noise).state;  // r = 0 and e = 0: x is the noise
  EXPECT_LT((added - alone).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_GT(alone.cwiseAbs().maxCoeff(), 0.02);
}

// ---- bad specs -------------------------------------------------------------

TEST(SimulateTest, BadSpecsAreInputErrors) {
  SimulationSpec spec = Oscillator(2.0, 0.7);
  spec.name = "bad";
  {
    SimulationSpec s = spec;
    s.axes = {};
    EXPECT_INPUT_ERROR((void)Simulate(s), "simulation spec 'bad': axes must name at least one");
  }
  {
    SimulationSpec s = spec;
    s.axes = {"x", "x"};
    s.stiffness = MatrixXd::Identity(2, 2);
    s.damping = MatrixXd::Identity(2, 2);
    EXPECT_INPUT_ERROR((void)Simulate(s), "axis name 'x' repeats");
  }
  {
    SimulationSpec s = spec;
    s.stiffness = MatrixXd::Identity(2, 3);
    EXPECT_INPUT_ERROR((void)Simulate(s), "stiffness must be 1 x 1 (one row per axis), got 2 x 3");
  }
  {
    SimulationSpec s = spec;
    s.damping(0, 0) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_INPUT_ERROR((void)Simulate(s), "damping(0,0) must be finite, got nan");
  }
  {
    SimulationSpec s = spec;
    s.change_time = 10;
    EXPECT_INPUT_ERROR((void)Simulate(s), "damping_after must be 1 x 1");
  }
  {
    SimulationSpec s = spec;
    s.sample_period = -0.5;
    EXPECT_INPUT_ERROR((void)Simulate(s), "sample_period must be finite and > 0, got -0.5");
  }
  {
    SimulationSpec s = spec;
    s.duration = 0.001;
    EXPECT_INPUT_ERROR((void)Simulate(s), "duration 0.001 is shorter than one sample_period 0.01");
  }
  {
    SimulationSpec s = spec;
    s.sample_jitter = 1.0;
    EXPECT_INPUT_ERROR((void)Simulate(s), "sample_jitter must be in [0, 1)");
  }
  {
    SimulationSpec s = spec;
    s.sensor_noise = -1;
    EXPECT_INPUT_ERROR((void)Simulate(s), "sensor_noise must be finite and >= 0, got -1");
  }
  {
    SimulationSpec s = spec;
    s.control_limit = 0;
    EXPECT_INPUT_ERROR((void)Simulate(s), "control_limit must be > 0");
  }
  {
    SimulationSpec s = spec;
    s.disturbance = 1;
    s.disturbance_bandwidth = 0;
    EXPECT_INPUT_ERROR((void)Simulate(s), "disturbance_bandwidth must be finite and > 0, got 0");
  }
  {
    SimulationSpec s = spec;
    s.initial_error = VectorXd::Zero(2);
    EXPECT_INPUT_ERROR((void)Simulate(s),
                       "initial_error must have 1 entries (one per axis), got 2");
  }
  {
    SimulationSpec s = spec;
    s.steps = {{1.0, 3, 1.0}};
    EXPECT_INPUT_ERROR((void)Simulate(s), "steps[0].axis must be in [0, 1), got 3");
  }
  {
    SimulationSpec s = spec;
    s.steps = {{-1.0, 0, 1.0}};
    EXPECT_INPUT_ERROR((void)Simulate(s), "steps[0].time must be finite and >= 0, got -1");
  }
  {
    SimulationSpec s = Oscillator(0.0, 0.0);
    s.damping = MatrixXd::Constant(1, 1, -50.0);  // ė grows like e^{50 t}: inf after ~14 s
    s.duration = 30;
    s.initial_error_rate = VectorXd::Constant(1, 1.0);
    EXPECT_INPUT_ERROR((void)Simulate(s), "is no longer finite at t = ");
  }
}

// ---- CSV and error series ----------------------------------------------------

TEST(SimulateTest, WriteCsvRoundTripsPositions) {
  SimulationSpec spec = SuiteSpec("coupled_2axis");
  spec.duration = 2;
  const RawSeries series = Simulate(spec);
  const std::string path = TempPath("positions.csv");
  WriteCsv(series, path);
  const Csv csv = ReadCsv(path);
  std::filesystem::remove(path);
  EXPECT_EQ(csv.header, (std::vector<std::string>{"time", "x_ref", "x", "y_ref", "y"}));
  ASSERT_EQ(csv.rows.size(), static_cast<std::size_t>(series.time.size()));
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    const Index i = static_cast<Index>(k);
    // to_chars is shortest round-trip: the values come back bit for bit.
    EXPECT_EQ(csv.rows[k][0], series.time(i));
    EXPECT_EQ(csv.rows[k][1], series.reference(i, 0));
    EXPECT_EQ(csv.rows[k][2], series.state(i, 0));
    EXPECT_EQ(csv.rows[k][3], series.reference(i, 1));
    EXPECT_EQ(csv.rows[k][4], series.state(i, 1));
  }
}

TEST(SimulateTest, WriteCsvRoundTripsErrors) {
  SimulationSpec spec = Oscillator(2.0, 0.7);
  spec.duration = 1;
  spec.sensor_noise = 0.01;
  spec.reference_offset = 3;
  const RawSeries positions = Simulate(spec);
  RawSeries errors = ToErrorSeries(positions);
  EXPECT_EQ(errors.reference.size(), 0);
  EXPECT_EQ(errors.state.size(), 0);
  EXPECT_EQ(errors.error, positions.reference - positions.state);
  const std::string path = TempPath("errors.csv");
  WriteCsv(errors, path);
  Csv csv = ReadCsv(path);
  EXPECT_EQ(csv.header, (std::vector<std::string>{"time", "x_err"}));
  ASSERT_EQ(csv.rows.size(), 101u);
  for (std::size_t k = 0; k < csv.rows.size(); ++k) {
    EXPECT_EQ(csv.rows[k][1], errors.error(static_cast<Index>(k), 0));
  }
  // Optional rates and accelerations get their own columns.
  errors.error_rate = errors.error * 2;
  errors.error_accel = errors.error * 3;
  WriteCsv(errors, path);
  csv = ReadCsv(path);
  std::filesystem::remove(path);
  EXPECT_EQ(csv.header, (std::vector<std::string>{"time", "x_err", "x_err_rate", "x_err_accel"}));
  EXPECT_EQ(csv.rows[7][2], errors.error_rate(7, 0));
  EXPECT_EQ(csv.rows[7][3], errors.error_accel(7, 0));
}

TEST(SimulateTest, WriteCsvAndToErrorSeriesRejectBadSeries) {
  RawSeries series;
  series.source = "mem";
  series.axes = {"x"};
  series.time = VectorXd::LinSpaced(3, 0, 2);
  series.reference = MatrixXd::Zero(3, 1);
  series.state = MatrixXd::Zero(2, 1);
  const std::string path = TempPath("bad.csv");
  EXPECT_INPUT_ERROR(WriteCsv(series, path),
                     "positions-mode series need reference and state 3 x 1");
  EXPECT_INPUT_ERROR((void)ToErrorSeries(series), "mem: ToErrorSeries needs positions-mode series");
  series.state = MatrixXd::Zero(3, 1);
  EXPECT_INPUT_ERROR(WriteCsv(series, "/nonexistent-dir/x.csv"),
                     "/nonexistent-dir/x.csv: cannot open the file for writing");
  RawSeries errors;
  errors.axes = {"x"};
  errors.time = VectorXd::LinSpaced(3, 0, 2);
  errors.error = MatrixXd::Zero(3, 2);
  EXPECT_INPUT_ERROR(WriteCsv(errors, path), "error-mode series need error 3 x 1");
  errors.axes = {};
  EXPECT_INPUT_ERROR(WriteCsv(errors, path), "cannot write series without axes");
  EXPECT_FALSE(std::filesystem::exists(path));
}

// ---- the labelled suite --------------------------------------------------------

TEST(LabelledSuiteTest, CoversEveryKindOfLogOnce) {
  const std::vector<LabelledCase> suite = LabelledSuite();
  ASSERT_GE(suite.size(), 16u);
  std::set<std::string> names;
  int certified = 0, not_certified = 0, inconclusive = 0, multi_axis_unstable = 0;
  for (const LabelledCase& c : suite) {
    EXPECT_TRUE(names.insert(c.spec.name).second) << "repeated name " << c.spec.name;
    EXPECT_FALSE(c.description.empty()) << c.spec.name;
    EXPECT_NE(c.expected, Verdict::kNotRun) << c.spec.name;
    certified += c.expected == Verdict::kCertified;
    not_certified += c.expected == Verdict::kNotCertified;
    inconclusive += c.expected == Verdict::kInconclusive;
    if (c.expected == Verdict::kNotCertified && c.spec.axes.size() > 1) ++multi_axis_unstable;
  }
  EXPECT_GE(certified, 8);
  EXPECT_GE(not_certified, 6);
  EXPECT_GE(inconclusive, 1);
  EXPECT_GE(multi_axis_unstable, 1);
}

TEST(LabelledSuiteTest, EveryCaseIsSmallFiniteAndDeterministic) {
  for (const LabelledCase& c : LabelledSuite()) {
    const RawSeries series = Simulate(c.spec);
    EXPECT_LE(series.time.size(), 20000) << c.spec.name;
    EXPECT_GE(series.time.size(), 500) << c.spec.name;
    EXPECT_TRUE(series.state.allFinite()) << c.spec.name;
    EXPECT_EQ(series.axes, c.spec.axes);
    EXPECT_EQ(series.state.cols(), static_cast<Index>(c.spec.axes.size()));
    EXPECT_EQ(Simulate(c.spec).state, series.state) << c.spec.name;
  }
}

TEST(LabelledSuiteTest, StableCasesAreHurwitzAndLeaveTheNoiseFloor) {
  for (const LabelledCase& c : LabelledSuite()) {
    if (c.expected != Verdict::kCertified) continue;
    const SimulationSpec& s = c.spec;
    EXPECT_LT(SpectralAbscissa(s.stiffness, s.damping), -0.01) << s.name;
    EXPECT_FALSE(std::isfinite(s.change_time)) << s.name;
    EXPECT_EQ(s.limit_cycle_amplitude, 0) << s.name;
    // Every axis visits errors far above the noise floor and the quantiser.
    const MatrixXd e = Errors(Simulate(s));
    const double floor = std::max(s.sensor_noise, s.quantization);
    for (Index i = 0; i < e.cols(); ++i) {
      EXPECT_GT(e.col(i).cwiseAbs().maxCoeff(), 20 * floor) << s.name << " axis " << i;
    }
  }
}

TEST(LabelledSuiteTest, UnstableCasesAreNotHurwitzOrHaveALimitCycle) {
  for (const LabelledCase& c : LabelledSuite()) {
    if (c.expected != Verdict::kNotCertified) continue;
    const SimulationSpec& s = c.spec;
    const MatrixXd& final_damping = std::isfinite(s.change_time) ? s.damping_after : s.damping;
    // Near the origin the van der Pol term adds damping −μ.
    const MatrixXd linearised =
        final_damping - s.limit_cycle_gain * (s.limit_cycle_amplitude > 0 ? 1.0 : 0.0) *
                            MatrixXd::Identity(s.damping.rows(), s.damping.cols());
    EXPECT_GE(SpectralAbscissa(s.stiffness, linearised), -1e-12) << s.name;
    // The noise-free log does not decay: its last tenth is at least as large
    // as its first tenth (undamped: equal), after any change of damping.
    SimulationSpec clean = s;
    clean.sensor_noise = 0;
    clean.disturbance = 0;
    const MatrixXd e = Errors(Simulate(clean));
    const Index tenth = e.rows() / 10;
    double first = 0, last = 0;
    for (Index i = 0; i < e.cols(); ++i) {
      // The axis that grows the most, relative to its start.
      const double a = e.col(i).head(tenth).cwiseAbs().maxCoeff();
      const double b = e.col(i).tail(tenth).cwiseAbs().maxCoeff();
      if (a > 0 && b / a > (first > 0 ? last / first : 0)) {
        first = a;
        last = b;
      }
    }
    EXPECT_GE(last, 0.98 * first) << s.name;
  }
}

TEST(LabelledSuiteTest, SpecialCasesHaveTheirStatedFeatures) {
  const std::vector<LabelledCase> suite = LabelledSuite();
  const auto find = [&](const std::string& name) -> const SimulationSpec& {
    for (const LabelledCase& c : suite) {
      if (c.spec.name == name) return c.spec;
    }
    ADD_FAILURE() << "no case " << name;
    return suite.front().spec;
  };
  {
    const SimulationSpec& s = find("saturating_actuator");
    double demand = 0;
    for (const ReferenceStep& step : s.steps)
      demand = std::max(demand, std::abs(s.stiffness(0, 0) * step.value));
    EXPECT_GT(demand, 3 * s.control_limit);
  }
  {
    const SimulationSpec& s = find("sparse_quantised_adsb");
    EXPECT_EQ(s.quantization, 25.0);
    EXPECT_GE(s.sample_period * (1 - s.sample_jitter / 2), 4.0);
    EXPECT_LE(s.sample_period * (1 + s.sample_jitter / 2), 10.0);
  }
  {
    const SimulationSpec& s = find("robot_joint_fast");
    EXPECT_NEAR(std::sqrt(s.stiffness(0, 0)), 60, 1e-9);
    EXPECT_EQ(s.sample_period, 0.001);
  }
  {
    const SimulationSpec& s = find("aircraft_altitude_slow");
    EXPECT_NEAR(std::sqrt(s.stiffness(0, 0)), 0.15, 1e-9);
    EXPECT_EQ(s.reference_offset, 10000);
    EXPECT_GE(s.duration, 900);
  }
  {
    // Growth rate σ = 0.02 ω: slow.
    const SimulationSpec& s = find("negative_damping_slow");
    EXPECT_NEAR(SpectralAbscissa(s.stiffness, s.damping), 0.02 * 2.0, 1e-9);
  }
  {
    const SimulationSpec& s = find("one_unstable_axis");
    EXPECT_EQ(s.axes.size(), 3u);
    EXPECT_TRUE(s.damping.isDiagonal() && s.stiffness.isDiagonal());
    int unstable = 0;
    for (Index i = 0; i < 3; ++i) unstable += s.damping(i, i) < 0;
    EXPECT_EQ(unstable, 1);
  }
  {
    const SimulationSpec& s = find("loses_damping");
    EXPECT_LT(SpectralAbscissa(s.stiffness, s.damping), 0);
    EXPECT_GT(SpectralAbscissa(s.stiffness, s.damping_after), 0);
    EXPECT_EQ(s.change_time, 120);
  }
  {
    const SimulationSpec& s = find("limit_cycle");
    SimulationSpec clean = s;
    clean.sensor_noise = 0;
    const VectorXd e = Errors(Simulate(clean)).col(0);
    EXPECT_NEAR(e.tail(2000).cwiseAbs().maxCoeff(), 2 * s.limit_cycle_amplitude, 0.02);
  }
  {
    const SimulationSpec& s = find("noise_floor");
    EXPECT_TRUE(s.steps.empty());
    EXPECT_EQ(s.disturbance, 0);
    EXPECT_EQ(s.initial_error.size() == 0 || s.initial_error.isZero(), true);
    EXPECT_EQ(s.initial_error_rate.size() == 0 || s.initial_error_rate.isZero(), true);
    EXPECT_GT(s.sensor_noise, 0);
  }
}

TEST(DemoSpecTest, IsAStableDroneAltitudeLoop) {
  const SimulationSpec s = DemoSpec();
  EXPECT_EQ(s.axes, std::vector<std::string>{"altitude"});
  const double omega = std::sqrt(s.stiffness(0, 0));
  EXPECT_NEAR(omega, 2.0, 0.3);
  EXPECT_NEAR(s.damping(0, 0) / (2 * omega), 0.6, 0.1);
  EXPECT_EQ(s.sample_period, 0.01);
  EXPECT_EQ(s.duration, 60);
  EXPECT_LT(SpectralAbscissa(s.stiffness, s.damping), 0);
  EXPECT_GT(s.sensor_noise, 0);
  EXPECT_GT(s.disturbance, 0);
  const RawSeries series = Simulate(s);
  EXPECT_EQ(series.time.size(), 6001);
  const MatrixXd e = Errors(series);
  // Rate-limited moves keep the error small, but well above the noise.
  EXPECT_GT(e.cwiseAbs().maxCoeff(), 20 * s.sensor_noise);
  EXPECT_FALSE(s.moves.empty());
}

// ---- moving references, truths, sparse sampling ------------------------------

// Samples of an existing suite case, recorded before moving references,
// sparse sampling and the *_after fields existed; a spec that uses none of
// them must simulate exactly as it did. Noise and gusts off: RK4, the
// jitter and the quantiser are plain IEEE arithmetic, so these are exact on
// any libm.
struct RecordedSample {
  const char* name;
  Index row;
  Index axis;
  double time, reference, state;
};
constexpr RecordedSample kRecordedClean[] = {
    {"coupled_3axis", 1333, 2, 0x1.aa8f5c28f5c29p+4, 0x1p-1, 0x1.fdc4a58901051p-2},
    {"coupled_3axis", 4000, 2, 0x1.4p+6, -0x1.9999999999998p-4, -0x1.999993758ee77p-4},
    {"saturating_actuator", 2667, 0, 0x1.aab851eb851ecp+4, 0x0p+0, 0x1.5f764cbaeb672p-1},
    {"saturating_actuator", 8000, 0, 0x1.4p+6, 0x0p+0, -0x1.d41ed9c77c527p-35},
    {"sparse_quantised_adsb", 171, 0, 0x1.2aece64fe4044p+10, 0x1.e46p+14, 0x1.e46p+14},
    {"sparse_quantised_adsb", 514, 0, 0x1.c1bfdce4bbf91p+11, 0x1.dc9p+14, 0x1.dc9p+14},
    {"limit_cycle", 2000, 0, 0x1.4p+4, 0x0p+0, 0x1.49fcef95a9204p-1},
    {"limit_cycle", 6000, 0, 0x1.ep+5, 0x0p+0, -0x1.f38d158dc6638p-1},
    {"loses_damping", 6000, 0, 0x1.ep+5, -0x1p-1, -0x1.0000000002d3bp-1},
    {"loses_damping", 18000, 0, 0x1.68p+7, 0x1p-1, 0x1.c1dd592b68da2p+3},
};
// The same with noise and gusts (the cases as they are): exact here, but
// another libm may round the log/cos of Box–Muller differently, hence the
// relative 1e-12.
constexpr RecordedSample kRecordedNoisy[] = {
    {"well_damped", 1, 0, 0x1.47ae147ae147bp-7, 0, -0x1.0217d10c7343cp-1},
    {"well_damped", 2000, 0, 0x1.4p+4, 0, 0x1.01f1cae4a7d49p+0},
    {"well_damped", 6000, 0, 0x1.ep+5, 0, -0x1.cf794c9392b85p-7},
    {"robot_joint_fast", 5000, 0, 0x1.4p+2, 0, 0x1.99dc0d4975088p-2},
    {"gusty_noisy", 2000, 0, 0x1.4p+5, 0, 0x1.0d6b826580827p+1},
    {"loses_damping", 18000, 0, 0x1.68p+7, 0, 0x1.fce3d57ed87dfp+3},
    {"coupled_3axis", 1333, 2, 0x1.aa8f5c28f5c29p+4, 0, 0x1.fd8575a354c81p-2},
};

TEST(SimulateTest, ExistingSpecsSimulateAsBefore) {
  for (const RecordedSample& sample : kRecordedClean) {
    SimulationSpec spec = SuiteSpec(sample.name);
    spec.sensor_noise = 0;
    spec.disturbance = 0;
    const RawSeries series = Simulate(spec);
    EXPECT_EQ(series.time(sample.row), sample.time) << sample.name << " " << sample.row;
    EXPECT_EQ(series.reference(sample.row, sample.axis), sample.reference) << sample.name;
    EXPECT_EQ(series.state(sample.row, sample.axis), sample.state) << sample.name;
  }
  for (const RecordedSample& sample : kRecordedNoisy) {
    const RawSeries series = Simulate(SuiteSpec(sample.name));
    EXPECT_EQ(series.time(sample.row), sample.time) << sample.name;
    EXPECT_NEAR(series.state(sample.row, sample.axis), sample.state, 1e-12 * std::abs(sample.state))
        << sample.name << " " << sample.row;
  }
  // (The demo itself moved to rate-limited setpoint moves since: not recorded.)
}

TEST(SimulateTest, SimulateIsThePositionsOfSimulateWithTruth) {
  const SimulationSpec spec = SuiteSpec("coupled_2axis");
  const RawSeries series = Simulate(spec);
  const SimulatedLog log = SimulateWithTruth(spec);
  EXPECT_EQ(series.time, log.positions.time);
  EXPECT_EQ(series.reference, log.positions.reference);
  EXPECT_EQ(series.state, log.positions.state);
  // The caller decides whether a certifier is told the reference's motion.
  EXPECT_EQ(series.reference_rate.size(), 0);
  EXPECT_EQ(series.reference_accel.size(), 0);
  EXPECT_EQ(series.input.size(), 0);
  EXPECT_TRUE(series.input_names.empty());
  EXPECT_EQ(series.error.size(), 0);
  // Without moves or sines the reference's rate and acceleration are zero.
  EXPECT_TRUE(log.reference_rate.isZero());
  EXPECT_TRUE(log.reference_accel.isZero());
  // The true error is the measured one without its sensor noise.
  const double noise = (Errors(series) - log.error).cwiseAbs().maxCoeff();
  EXPECT_GT(noise, spec.sensor_noise);
  EXPECT_LT(noise, 6 * spec.sensor_noise);
}

// One move of each profile, started between two samples.
struct ProfileCase {
  MoveProfile profile;
  const char* name;
};
constexpr ProfileCase kProfiles[] = {{MoveProfile::kSmoothedStep, "smoothed step"},
                                     {MoveProfile::kTrapezoid, "trapezoid"},
                                     {MoveProfile::kMinimumJerk, "minimum jerk"}};

SimulatedLog OneMove(MoveProfile profile, double start, double value, double length) {
  SimulationSpec spec = Oscillator(2.0, 0.7);
  spec.duration = 8;
  spec.sample_period = 0.001;
  spec.reference_offset = 5;
  spec.moves = {{start, 0, value, length, profile}};
  return SimulateWithTruth(spec);
}

// The instants where r̈ of a move jumps or has a kink.
std::vector<double> Breaks(MoveProfile profile, double start, double length) {
  switch (profile) {
    case MoveProfile::kSmoothedStep:
      return {start};
    case MoveProfile::kTrapezoid:
      return {start, start + length / 4, start + 3 * length / 4, start + length};
    case MoveProfile::kMinimumJerk:
      return {start, start + length};
  }
  return {};
}

TEST(ReferenceMoveTest, ProfilesAreConsistentWithTheirFiniteDifferences) {
  const double start = 1.2345, value = -2.0, length = 2.0, h = 0.001;
  for (const ProfileCase& c : kProfiles) {
    const SimulatedLog log = OneMove(c.profile, start, value, length);
    const VectorXd& t = log.positions.time;
    const VectorXd r = log.positions.reference.col(0).array() - 5.0;
    const VectorXd rate = log.reference_rate.col(0), accel = log.reference_accel.col(0);
    const std::vector<double> breaks = Breaks(c.profile, start, length);
    double worst_rate = 0, worst_accel = 0;
    for (Index k = 1; k + 1 < t.size(); ++k) {
      // Central differences: O(h²) where the profile is smooth; skip the
      // samples next to a jump (or kink) of r̈.
      if (std::any_of(breaks.begin(), breaks.end(),
                      [&](double b) { return std::abs(t(k) - b) < 2 * h; })) {
        continue;
      }
      worst_rate = std::max(worst_rate, std::abs((r(k + 1) - r(k - 1)) / (2 * h) - rate(k)));
      worst_accel =
          std::max(worst_accel, std::abs((rate(k + 1) - rate(k - 1)) / (2 * h) - accel(k)));
    }
    EXPECT_LT(worst_rate, 1e-5 * std::abs(value)) << c.name;
    EXPECT_LT(worst_accel, 1e-4 * std::abs(value)) << c.name;
    // At rest before the start, r continuous throughout (e has no jump).
    for (Index k = 0; t(k) < start; ++k) {
      ASSERT_EQ(r(k), 0.0) << c.name;
      ASSERT_EQ(rate(k), 0.0) << c.name;
      ASSERT_EQ(accel(k), 0.0) << c.name;
    }
    double largest_jump = 0;
    for (Index k = 1; k < t.size(); ++k)
      largest_jump = std::max(largest_jump, std::abs(r(k) - r(k - 1)));
    EXPECT_LT(largest_jump, 0.01 * std::abs(value)) << c.name;
  }
}

TEST(ReferenceMoveTest, ProfilesEndWhereTheyShould) {
  const double start = 1.2345, value = 1.5, length = 2.0;
  const auto row = [](const SimulatedLog& log, double time) {
    const VectorXd& t = log.positions.time;
    return static_cast<Index>(std::lower_bound(t.data(), t.data() + t.size(), time) - t.data());
  };
  {
    // Trapezoid: constant acceleration 16A/(3T²) for T/4, cruise at 4A/(3T),
    // exactly A from T on.
    const SimulatedLog log = OneMove(MoveProfile::kTrapezoid, start, value, length);
    const double accel = 16 * value / (3 * length * length), peak = 4 * value / (3 * length);
    EXPECT_NEAR(log.reference_accel(row(log, start + 0.1), 0), accel, 1e-12);
    EXPECT_NEAR(log.reference_accel(row(log, start + length / 2), 0), 0, 1e-12);
    EXPECT_NEAR(log.reference_accel(row(log, start + 0.9 * length), 0), -accel, 1e-12);
    EXPECT_NEAR(log.reference_rate.col(0).maxCoeff(), peak, 1e-12);
    EXPECT_NEAR(log.reference_rate(row(log, start + length / 2), 0), peak, 1e-12);
    const Index after = row(log, start + length);
    EXPECT_NEAR(log.positions.reference(after, 0) - 5, value, 1e-12);
    EXPECT_EQ(log.reference_rate(after + 1, 0), 0.0);
    EXPECT_EQ(log.reference_accel(after + 1, 0), 0.0);
    EXPECT_EQ(log.positions.reference(log.positions.time.size() - 1, 0) - 5, value);
  }
  {
    // Minimum jerk: rest to rest (ṙ = r̈ = 0 at both ends), peak speed
    // 1.875A/T at the midpoint.
    const SimulatedLog log = OneMove(MoveProfile::kMinimumJerk, start, value, length);
    const Index first = row(log, start), last = row(log, start + length) - 1;
    const double dt = log.positions.time(first) - start;  // < 1 ms after the start
    EXPECT_NEAR(log.reference_rate(first, 0), 0, 30 * value / length * dt * dt / (length * length));
    EXPECT_NEAR(log.reference_accel(first, 0), 0, 60 * value / (length * length) * dt / length);
    EXPECT_LT(std::abs(log.reference_rate(last, 0)), 1e-5);
    EXPECT_LT(std::abs(log.reference_accel(last, 0)), 0.01);
    EXPECT_NEAR(log.reference_rate.col(0).maxCoeff(), 1.875 * value / length, 1e-6);
    EXPECT_NEAR(log.reference_rate(row(log, start + length / 2), 0), 1.875 * value / length, 1e-6);
    EXPECT_NEAR(log.positions.reference(last + 1, 0) - 5, value, 1e-12);
    EXPECT_EQ(log.reference_rate(last + 1, 0), 0.0);
    EXPECT_EQ(log.reference_accel(last + 1, 0), 0.0);
  }
  {
    // Smoothed step: r̈ jumps to Aω_f² at the start; within 2 % of A after
    // the duration, and it keeps approaching A.
    const SimulatedLog log = OneMove(MoveProfile::kSmoothedStep, start, value, length);
    const double omega = 5.834 / length;
    const Index first = row(log, start);
    EXPECT_EQ(log.reference_accel(first - 1, 0), 0.0);
    EXPECT_NEAR(log.reference_accel(first, 0), value * omega * omega, 0.01 * value * omega * omega);
    const double settled = log.positions.reference(row(log, start + length), 0) - 5;
    EXPECT_NEAR(settled, 0.98 * value, 0.001 * value);
    EXPECT_NEAR(log.positions.reference(log.positions.time.size() - 1, 0) - 5, value, 1e-4 * value);
    EXPECT_GE(log.reference_rate.col(0).minCoeff(), 0.0);  // monotone: no overshoot
  }
}

TEST(ReferenceMoveTest, SinesAreAnalytic) {
  SimulationSpec spec = Oscillator(3.0, 0.5);
  spec.duration = 5;
  spec.sample_period = 0.01;
  spec.sines = {{0, 1.0, 0.2, 0.3}, {0, 0.3, 0.7, 0.0}};
  const SimulatedLog log = SimulateWithTruth(spec);
  for (Index k = 0; k < log.positions.time.size(); k += 37) {
    const double t = log.positions.time(k);
    const double w1 = 2 * std::numbers::pi * 0.2, w2 = 2 * std::numbers::pi * 0.7;
    EXPECT_NEAR(log.positions.reference(k, 0), std::sin(w1 * t + 0.3) + 0.3 * std::sin(w2 * t),
                1e-12);
    EXPECT_NEAR(log.reference_rate(k, 0), w1 * std::cos(w1 * t + 0.3) + 0.3 * w2 * std::cos(w2 * t),
                1e-12);
    EXPECT_NEAR(log.reference_accel(k, 0),
                -w1 * w1 * std::sin(w1 * t + 0.3) - 0.3 * w2 * w2 * std::sin(w2 * t), 1e-12);
  }
}

// Two coupled axes with every kind of motion, F ≠ 0, noise and gusts off.
SimulationSpec MovingReferenceSpec() {
  SimulationSpec spec;
  spec.name = "moving";
  spec.axes = {"x", "y"};
  spec.stiffness = (MatrixXd(2, 2) << 4.0, 1.0, 0.5, 3.0).finished();
  spec.damping = (MatrixXd(2, 2) << 2.6, 0.4, 0.2, 2.2).finished();
  spec.rate_feedthrough = (MatrixXd(2, 2) << 2.6, 0.0, 0.3, 1.0).finished();
  spec.duration = 12;
  spec.sample_period = 0.01;
  spec.initial_error = (VectorXd(2) << 0.2, -0.1).finished();
  spec.moves = {{1.0037, 0, 1.5, 1.5, MoveProfile::kSmoothedStep},
                {3.2051, 1, -2.0, 2.0, MoveProfile::kTrapezoid},
                {6.1113, 0, 0.8, 1.0, MoveProfile::kMinimumJerk},
                {6.5, 1, 0.5, 1.2, MoveProfile::kMinimumJerk}};
  spec.sines = {{1, 0.3, 0.4, 0.5}};
  spec.steps = {{9.00005, 0, 0.5}};
  return spec;
}

TEST(SimulateWithTruthTest, TruthsSatisfyTheOde) {
  const SimulationSpec spec = MovingReferenceSpec();
  const SimulatedLog log = SimulateWithTruth(spec);
  const Index count = log.positions.time.size();
  ASSERT_EQ(log.error.rows(), count);
  ASSERT_EQ(log.error_accel.cols(), 2);
  const MatrixXd& f = spec.rate_feedthrough;
  double worst = 0, scale = 0;
  for (Index k = 0; k < count; ++k) {
    const VectorXd e = log.error.row(k).transpose(), rate = log.error_rate.row(k).transpose();
    const VectorXd expected = -spec.stiffness * e - spec.damping * rate +
                              log.reference_accel.row(k).transpose() +
                              f * log.reference_rate.row(k).transpose();
    worst = std::max(worst, (log.error_accel.row(k).transpose() - expected).cwiseAbs().maxCoeff());
    scale = std::max(scale, expected.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-6 * scale);
  // Without noise, measured e = r − x is the true e.
  EXPECT_LT((Errors(log.positions) - log.error).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SimulateWithTruthTest, RatesAreTheDerivativesOfTheIntegratedError) {
  // ė and ë are the derivatives of the integrated e and ė: central
  // differences at 1 kHz (O(h²) ≈ 1e-7 relative to the jerk of the smoothed
  // step), away from the step at 9.00005 and the jumps of r̈.
  SimulationSpec spec = MovingReferenceSpec();
  spec.sample_period = 0.001;
  const SimulatedLog log = SimulateWithTruth(spec);
  const Index count = log.positions.time.size();
  const double h = spec.sample_period;
  double rate_error = 0, accel_error = 0;
  for (Index k = 1; k + 1 < count; ++k) {
    const double t = log.positions.time(k);
    bool near_jump = std::abs(t - 9.00005) < 2 * h;
    for (const ReferenceMove& move : spec.moves) {
      for (double b : Breaks(move.profile, move.time, move.duration)) {
        near_jump = near_jump || std::abs(t - b) < 2 * h;
      }
    }
    if (near_jump) continue;
    const auto diff = [&](const MatrixXd& m) {
      return ((m.row(k + 1) - m.row(k - 1)) / (2 * h)).transpose().eval();
    };
    rate_error = std::max(
        rate_error, (diff(log.error) - log.error_rate.row(k).transpose()).cwiseAbs().maxCoeff());
    accel_error =
        std::max(accel_error,
                 (diff(log.error_rate) - log.error_accel.row(k).transpose()).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(rate_error, 1e-4 * log.error_rate.cwiseAbs().maxCoeff());
  EXPECT_LT(accel_error, 1e-4 * log.error_accel.cwiseAbs().maxCoeff());
}

TEST(SimulateWithTruthTest, TrapezoidMoveMatchesTheExactSolution) {
  // Within each phase of a trapezoid r̈ = c is constant and ṙ linear, so the
  // forcing u = r̈ + F ṙ is u0 + u1 (t − a): with z = [e, ė, u, u1],
  // ż = M z exactly. Phase boundaries lie between samples.
  const double k = 4.0, d = 1.2, f = d, start = 0.50037, value = 1.5, length = 1.3;
  SimulationSpec spec = Oscillator(2.0, 0.3);
  spec.rate_feedthrough = MatrixXd::Constant(1, 1, f);
  spec.duration = 5;
  spec.sample_period = 0.01;
  spec.initial_error = VectorXd::Constant(1, 0.3);
  spec.moves = {{start, 0, value, length, MoveProfile::kTrapezoid}};
  const SimulatedLog log = SimulateWithTruth(spec);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 1) = 1;
  m(1, 0) = -k;
  m(1, 1) = -d;
  m(1, 2) = 1;
  m(2, 3) = 1;
  const double q = length / 4, accel = value / (3 * q * q), peak = accel * q;
  // Phases: [begin, end), r̈ and ṙ at their start.
  struct Phase {
    double begin, end, accel, rate;
  };
  const std::vector<Phase> phases = {{0, start, 0, 0},
                                     {start, start + q, accel, 0},
                                     {start + q, start + 3 * q, 0, peak},
                                     {start + 3 * q, start + length, -accel, peak},
                                     {start + length, 10, 0, 0}};
  Eigen::Vector2d xi(0.3, 0.0);
  double worst = 0;
  Index row = 0;
  for (const Phase& phase : phases) {
    Eigen::Vector4d z(xi(0), xi(1), phase.accel + f * phase.rate, f * phase.accel);
    for (; row < log.positions.time.size() && log.positions.time(row) < phase.end; ++row) {
      const Eigen::Matrix4d step = m * (log.positions.time(row) - phase.begin);
      const Eigen::Vector4d exact = step.exp() * z;
      worst = std::max(worst, std::abs(log.error(row, 0) - exact(0)));
      worst = std::max(worst, std::abs(log.error_rate(row, 0) - exact(1)));
    }
    const Eigen::Matrix4d whole = m * (phase.end - phase.begin);
    const Eigen::Vector4d at_end = whole.exp() * z;
    xi = at_end.head<2>();
  }
  EXPECT_EQ(row, log.positions.time.size());
  EXPECT_LT(worst, 1e-8);
}

TEST(SimulateWithTruthTest, SmoothedStepConvergesWithTheStep) {
  // r̈ jumps at a smoothed step's start (between samples here): integrated
  // to its own time, a 10× finer sampling (and internal step) agrees to
  // RK4's accuracy, not to O(h) of a misplaced jump.
  SimulationSpec spec = Oscillator(2.0, 0.7);
  spec.duration = 6;
  spec.sample_period = 0.01;
  spec.moves = {{1.00037, 0, 2.0, 0.8, MoveProfile::kSmoothedStep}};
  const SimulatedLog coarse = SimulateWithTruth(spec);
  spec.sample_period = 0.001;
  const SimulatedLog fine = SimulateWithTruth(spec);
  double worst = 0;
  for (Index k = 0; k < coarse.positions.time.size(); ++k) {
    worst = std::max(worst, std::abs(coarse.error(k, 0) - fine.error(10 * k, 0)));
  }
  EXPECT_GT(coarse.error.cwiseAbs().maxCoeff(), 0.1);
  EXPECT_LT(worst, 1e-9);
}

TEST(SimulateTest, ChangeOfStiffnessAndPush) {
  // At change_time the loop loses its stiffness and damping and a constant
  // push starts: from there e = e_c + ė_c τ + ½ p τ² (RK4 is exact on it).
  SimulationSpec spec = Oscillator(2.0, 0.7);
  spec.duration = 20;
  spec.sample_period = 0.1;
  spec.initial_error = VectorXd::Constant(1, 1.0);
  spec.change_time = 10.05;
  spec.stiffness_after = MatrixXd::Zero(1, 1);
  spec.damping_after = MatrixXd::Zero(1, 1);
  spec.push_after = VectorXd::Constant(1, 0.3);
  const SimulatedLog log = SimulateWithTruth(spec);
  // The sample before the change, integrated on to the change.
  SimulationSpec before = spec;
  before.change_time = std::numeric_limits<double>::infinity();
  before.duration = 10.05;
  before.sample_period = 10.05;
  const SimulatedLog at_change = SimulateWithTruth(before);
  const double e_c = at_change.error(1, 0), v_c = at_change.error_rate(1, 0);
  for (Index k = 0; k < log.positions.time.size(); ++k) {
    const double t = log.positions.time(k);
    if (t < 10.05) continue;
    const double tau = t - 10.05;
    EXPECT_NEAR(log.error(k, 0), e_c + v_c * tau + 0.15 * tau * tau, 1e-9) << t;
    EXPECT_NEAR(log.error_accel(k, 0), 0.3, 1e-12) << t;
  }
  // Stiffness alone may change (damping_after empty: the damping stays).
  spec.damping_after.resize(0, 0);
  spec.push_after.resize(0);
  const SimulatedLog stiffness_only = SimulateWithTruth(spec);
  const Index last = stiffness_only.positions.time.size() - 1;
  EXPECT_NEAR(stiffness_only.error_accel(last, 0), -2.8 * stiffness_only.error_rate(last, 0),
              1e-12);
}

TEST(SimulateTest, SparseSamplingStaysWithinItsPeriods) {
  SimulationSpec spec = Oscillator(0.01, 0.8);
  spec.duration = 36000;
  spec.sample_period = 20;
  spec.sample_period_max = 70;
  spec.sensor_noise = 3;
  const RawSeries series = Simulate(spec);
  const VectorXd& t = series.time;
  EXPECT_EQ(t(0), 0.0);
  EXPECT_LE(t(t.size() - 1), spec.duration);
  EXPECT_GT(t(t.size() - 1), spec.duration - 70);
  double smallest = std::numeric_limits<double>::infinity(), largest = 0, mean = 0;
  for (Index k = 1; k < t.size(); ++k) {
    const double dt = t(k) - t(k - 1);
    smallest = std::min(smallest, dt);
    largest = std::max(largest, dt);
    mean += dt / static_cast<double>(t.size() - 1);
  }
  EXPECT_GE(smallest, 20.0);
  EXPECT_LE(largest, 70.0);
  EXPECT_LT(smallest, 21.0);  // ~800 intervals cover the range
  EXPECT_GT(largest, 69.0);
  EXPECT_NEAR(mean, 45.0, 2.5);  // uniform: std 14.4/√800 ≈ 0.5; 5 of those
  // Intervals have their own stream: the sensor noise (the state of a loop
  // at rest) is the same sequence as with regular sampling.
  SimulationSpec regular = spec;
  regular.sample_period_max = 0;
  regular.duration = 2000;
  const RawSeries dense = Simulate(regular);
  for (Index k = 0; k < dense.time.size(); ++k) ASSERT_EQ(dense.state(k, 0), series.state(k, 0));
  // And sample_period_max == sample_period is plain regular sampling.
  regular.sample_period_max = regular.sample_period;
  EXPECT_EQ(Simulate(regular).time, dense.time);
}

TEST(SimulateTest, BadMovingReferenceFieldsAreInputErrors) {
  SimulationSpec spec = Oscillator(2.0, 0.7);
  spec.name = "bad";
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const auto with_move = [&](ReferenceMove move) {
    SimulationSpec s = spec;
    s.moves = {{1, 0, 1, 1, MoveProfile::kTrapezoid}, move};
    return s;
  };
  EXPECT_INPUT_ERROR((void)Simulate(with_move({-1, 0, 1, 1, MoveProfile::kTrapezoid})),
                     "simulation spec 'bad': moves[1].time must be finite and >= 0, got -1");
  EXPECT_INPUT_ERROR((void)Simulate(with_move({1, 2, 1, 1, MoveProfile::kTrapezoid})),
                     "moves[1].axis must be in [0, 1), got 2");
  EXPECT_INPUT_ERROR((void)Simulate(with_move({1, 0, nan, 1, MoveProfile::kTrapezoid})),
                     "moves[1].value must be finite, got nan");
  EXPECT_INPUT_ERROR((void)Simulate(with_move({1, 0, 1, 0, MoveProfile::kMinimumJerk})),
                     "moves[1].duration must be finite and > 0, got 0");
  EXPECT_INPUT_ERROR((void)Simulate(with_move({1, 0, 1, inf, MoveProfile::kSmoothedStep})),
                     "moves[1].duration must be finite and > 0, got inf");
  EXPECT_INPUT_ERROR((void)Simulate(with_move({1, 0, 1, 1, static_cast<MoveProfile>(7)})),
                     "moves[1].profile is not a MoveProfile, got 7");
  {
    SimulationSpec s = spec;
    s.sines = {{0, 1, 0, 0}};
    EXPECT_INPUT_ERROR((void)Simulate(s), "sines[0].frequency_hz must be finite and > 0, got 0");
    s.sines = {{-1, 1, 1, 0}};
    EXPECT_INPUT_ERROR((void)Simulate(s), "sines[0].axis must be in [0, 1), got -1");
    s.sines = {{0, inf, 1, 0}};
    EXPECT_INPUT_ERROR((void)Simulate(s), "sines[0].amplitude must be finite, got inf");
    s.sines = {{0, 1, 1, nan}};
    EXPECT_INPUT_ERROR((void)Simulate(s), "sines[0].phase must be finite, got nan");
  }
  {
    SimulationSpec s = spec;
    s.rate_feedthrough = MatrixXd::Identity(2, 2);
    EXPECT_INPUT_ERROR((void)Simulate(s),
                       "rate_feedthrough must be 1 x 1 (one row per axis), got 2 x 2");
    s.rate_feedthrough = MatrixXd::Constant(1, 1, nan);
    EXPECT_INPUT_ERROR((void)Simulate(s), "rate_feedthrough(0,0) must be finite, got nan");
  }
  {
    SimulationSpec s = spec;
    s.change_time = 5;
    s.stiffness_after = MatrixXd::Zero(1, 2);
    EXPECT_INPUT_ERROR((void)Simulate(s),
                       "stiffness_after must be 1 x 1 (one row per axis), got 1 x 2");
    s.stiffness_after = MatrixXd::Zero(1, 1);
    s.push_after = VectorXd::Zero(3);
    EXPECT_INPUT_ERROR((void)Simulate(s), "push_after must have 1 entries (one per axis), got 3");
    s.push_after = VectorXd::Constant(1, inf);
    EXPECT_INPUT_ERROR((void)Simulate(s), "push_after(0) must be finite, got inf");
    s.push_after.resize(0);
    EXPECT_NO_THROW((void)Simulate(s));  // stiffness alone may change
  }
  {
    SimulationSpec s = spec;
    s.sample_period_max = 0.005;
    EXPECT_INPUT_ERROR(
        (void)Simulate(s),
        "sample_period_max must be 0 (regular sampling) or finite and >= sample_period 0.01, "
        "got 0.005");
    s.sample_period_max = inf;
    EXPECT_INPUT_ERROR((void)Simulate(s), "sample_period_max must be 0");
    s.sample_period_max = nan;
    EXPECT_INPUT_ERROR((void)Simulate(s), "got nan");
    s.sample_period_max = 0.05;
    s.sample_jitter = 0.2;
    EXPECT_INPUT_ERROR((void)Simulate(s),
                       "sample_jitter must be 0 with sparse sampling (sample_period_max 0.05), "
                       "got 0.2");
  }
}

// ---- the extended suite ------------------------------------------------------

const LabelledCase& ExtendedCase(const std::vector<LabelledCase>& suite, const std::string& name) {
  for (const LabelledCase& c : suite) {
    if (c.spec.name == name) return c;
  }
  ADD_FAILURE() << "no extended case " << name;
  return suite.front();
}

TEST(ExtendedSuiteTest, HasTheListedCasesWithDistinctSeeds) {
  const std::vector<std::pair<std::string, Verdict>> expected = {
      {"smoothed_steps_stable", Verdict::kCertified},
      {"smoothed_steps_negative_damping", Verdict::kNotCertified},
      {"trapezoid_moves_stable", Verdict::kCertified},
      {"trapezoid_moves_undamped", Verdict::kNotCertified},
      {"minjerk_2joint_stable", Verdict::kCertified},
      {"minjerk_2joint_one_unstable", Verdict::kNotCertified},
      {"sine_reference_stable", Verdict::kCertified},
      {"sine_reference_undamped", Verdict::kNotCertified},
      {"sine_reference_limit_cycle", Verdict::kNotCertified},
      {"pd_20hz_eight_moves", Verdict::kCertified},
      {"altitude_1hz_hour", Verdict::kCertified},
      {"adsb_capture_sparse", Verdict::kCertified},
      {"adsb_cruise_quantised", Verdict::kInconclusive},
      {"adsb_loss_of_altitude", Verdict::kNotCertified},
      {"disturbance_dominated_joint", Verdict::kCertified},
      {"coupled_weak_axis", Verdict::kCertified},
      {"growing_oscillation_slow", Verdict::kNotCertified},
      {"disturbance_dominated_joint_stepped", Verdict::kCertified},
  };
  const std::vector<LabelledCase> suite = ExtendedSuite();
  ASSERT_EQ(suite.size(), expected.size());
  std::set<std::uint64_t> seeds;
  std::set<std::string> names;
  for (const LabelledCase& c : LabelledSuite()) {
    seeds.insert(c.spec.seed);
    names.insert(c.spec.name);
  }
  for (std::size_t i = 0; i < suite.size(); ++i) {
    EXPECT_EQ(suite[i].spec.name, expected[i].first);
    EXPECT_EQ(suite[i].expected, expected[i].second) << suite[i].spec.name;
    EXPECT_FALSE(suite[i].description.empty()) << suite[i].spec.name;
    EXPECT_TRUE(seeds.insert(suite[i].spec.seed).second) << suite[i].spec.name;
    EXPECT_TRUE(names.insert(suite[i].spec.name).second) << suite[i].spec.name;
  }
}

TEST(ExtendedSuiteTest, EveryCaseIsSmallFiniteAndDeterministic) {
  for (const LabelledCase& c : ExtendedSuite()) {
    const SimulatedLog log = SimulateWithTruth(c.spec);
    const RawSeries& series = log.positions;
    EXPECT_LE(series.time.size(), 20000) << c.spec.name;
    EXPECT_GE(series.time.size(), 40) << c.spec.name;
    EXPECT_TRUE(series.state.allFinite() && series.reference.allFinite()) << c.spec.name;
    EXPECT_TRUE(log.error.allFinite() && log.error_rate.allFinite() && log.error_accel.allFinite())
        << c.spec.name;
    EXPECT_EQ(series.axes, c.spec.axes);
    EXPECT_EQ(Simulate(c.spec).state, series.state) << c.spec.name;
  }
}

TEST(ExtendedSuiteTest, StableCasesAreHurwitzAndVisiblyExcited) {
  for (const LabelledCase& c : ExtendedSuite()) {
    if (c.expected != Verdict::kCertified) continue;
    const SimulationSpec& s = c.spec;
    EXPECT_LT(SpectralAbscissa(s.stiffness, s.damping), -0.005) << s.name;
    EXPECT_FALSE(std::isfinite(s.change_time)) << s.name;
    EXPECT_EQ(s.limit_cycle_amplitude, 0) << s.name;
    const MatrixXd e = SimulateWithTruth(s).error;
    const double floor = std::max(s.sensor_noise, s.quantization);
    for (Index i = 0; i < e.cols(); ++i) {
      EXPECT_GT(e.col(i).cwiseAbs().maxCoeff(), 20 * floor) << s.name << " axis " << i;
    }
  }
}

TEST(ExtendedSuiteTest, UnstableCasesDoNotDecay) {
  for (const LabelledCase& c : ExtendedSuite()) {
    if (c.expected != Verdict::kNotCertified) continue;
    const SimulationSpec& s = c.spec;
    const MatrixXd& k = s.stiffness_after.size() > 0 ? s.stiffness_after : s.stiffness;
    const MatrixXd& d =
        std::isfinite(s.change_time) && s.damping_after.size() > 0 ? s.damping_after : s.damping;
    const MatrixXd linearised = d - s.limit_cycle_gain * (s.limit_cycle_amplitude > 0 ? 1.0 : 0.0) *
                                        MatrixXd::Identity(d.rows(), d.cols());
    EXPECT_GE(SpectralAbscissa(k, linearised), -1e-12) << s.name;
    // As LabelledSuiteTest checks: the noise-free log's last tenth is not
    // smaller than its first on the most-growing axis (a forced loop too).
    SimulationSpec clean = s;
    clean.sensor_noise = 0;
    clean.disturbance = 0;
    clean.quantization = 0;
    const MatrixXd e = SimulateWithTruth(clean).error;
    const Index tenth = e.rows() / 10;
    double ratio = 0;
    for (Index i = 0; i < e.cols(); ++i) {
      const double a = e.col(i).head(tenth).cwiseAbs().maxCoeff();
      const double b = e.col(i).tail(tenth).cwiseAbs().maxCoeff();
      ratio = std::max(ratio, a > 0 ? b / a : (b > 0 ? 1e9 : 1.0));
    }
    EXPECT_GE(ratio, 0.98) << s.name;
  }
}

TEST(ExtendedSuiteTest, CasesHaveTheirStatedFeatures) {
  const std::vector<LabelledCase> suite = ExtendedSuite();
  const auto spec = [&](const std::string& name) -> const SimulationSpec& {
    return ExtendedCase(suite, name).spec;
  };
  for (const char* name : {"smoothed_steps_stable", "trapezoid_moves_stable",
                           "minjerk_2joint_stable", "pd_20hz_eight_moves", "altitude_1hz_hour"}) {
    EXPECT_FALSE(spec(name).moves.empty()) << name;
    EXPECT_TRUE(spec(name).steps.empty()) << name;
  }
  EXPECT_EQ(spec("trapezoid_moves_stable").rate_feedthrough,
            spec("trapezoid_moves_stable").damping);
  EXPECT_EQ(spec("altitude_1hz_hour").rate_feedthrough, spec("altitude_1hz_hour").damping);
  EXPECT_EQ(spec("pd_20hz_eight_moves").moves.size(), 8u);
  EXPECT_EQ(spec("sine_reference_stable").sines.size(), 2u);
  {
    // Both joints move; the stable pair's K and D are coupled.
    const SimulationSpec& s = spec("minjerk_2joint_stable");
    std::set<int> axes;
    for (const ReferenceMove& move : s.moves) axes.insert(move.axis);
    EXPECT_EQ(axes.size(), 2u);
    EXPECT_NE(s.stiffness(0, 1), 0);
    EXPECT_NE(s.damping(0, 1), 0);
  }
  for (const char* name :
       {"adsb_capture_sparse", "adsb_cruise_quantised", "adsb_loss_of_altitude"}) {
    const SimulationSpec& s = spec(name);
    EXPECT_EQ(s.sample_period, 20) << name;
    EXPECT_EQ(s.sample_period_max, 70) << name;
    EXPECT_EQ(s.quantization, 25) << name;
    EXPECT_EQ(s.reference_offset, 36000) << name;
    EXPECT_TRUE(s.moves.empty() && s.steps.empty() && s.sines.empty()) << name;
  }
  {
    // Cruise: the true altitude stays within a quantum, the log on one or
    // two levels.
    const SimulatedLog log = SimulateWithTruth(spec("adsb_cruise_quantised"));
    EXPECT_LT(log.error.cwiseAbs().maxCoeff(), 25.0);
    std::set<double> levels(log.positions.state.data(),
                            log.positions.state.data() + log.positions.state.size());
    EXPECT_LE(levels.size(), 3u);
  }
  {
    // The loss: about 4000 ft in 10-15 samples after the failure, and the
    // log ends while it goes on.
    const SimulationSpec& s = spec("adsb_loss_of_altitude");
    const SimulatedLog log = SimulateWithTruth(s);
    const Index n = log.positions.time.size();
    Index after = 0;
    for (Index k = 0; k < n; ++k) after += log.positions.time(k) >= s.change_time;
    EXPECT_GE(after, 10);
    EXPECT_LE(after, 15);
    const double drop = s.reference_offset - log.positions.state(n - 1, 0);
    EXPECT_GT(drop, 3500);
    EXPECT_LT(drop, 4500);
    EXPECT_GT(log.error_rate(n - 1, 0), 5.0);  // still sinking at the end
    EXPECT_LT(log.error.topRows(n - after).cwiseAbs().maxCoeff(), 25.0);
  }
  {
    // Disturbance-dominated: the wander is larger than the steps.
    const SimulationSpec& s = spec("disturbance_dominated_joint");
    SimulationSpec quiet = s;
    quiet.steps.clear();
    const double wander = SimulateWithTruth(quiet).error.cwiseAbs().maxCoeff();
    for (const ReferenceStep& step : s.steps) EXPECT_LT(std::abs(step.value), wander) << step.time;
  }
  {
    // The weak axis: lightly excited, far less than the other.
    const MatrixXd e = SimulateWithTruth(spec("coupled_weak_axis")).error;
    EXPECT_LT(e.col(1).cwiseAbs().maxCoeff(), 0.1 * e.col(0).cwiseAbs().maxCoeff());
  }
  EXPECT_NEAR(SpectralAbscissa(spec("growing_oscillation_slow").stiffness,
                               spec("growing_oscillation_slow").damping),
              0.01, 1e-9);
}

// ---- the checked-in fixtures -------------------------------------------------

TEST(FixturesTest, CheckedInFilesMatchTheGenerator) {
  const std::string directory = std::string(LYAPCERT_TEST_DATA_DIR) + "/suite";
  const std::vector<internal::Fixture> fixtures = internal::Fixtures();
  for (const internal::Fixture& fixture : fixtures) {
    const std::string path = directory + "/" + fixture.file;
    ASSERT_TRUE(std::filesystem::exists(path)) << path << ": run make_fixtures";
    EXPECT_LT(std::filesystem::file_size(path), 100u * 1024u) << path;
    const RawSeries positions = Simulate(fixture.spec);
    const Csv csv = ReadCsv(path);
    ASSERT_EQ(csv.rows.size(), static_cast<std::size_t>(positions.time.size())) << path;
    const MatrixXd expected = fixture.error_mode ? Errors(positions) : MatrixXd(positions.state);
    const Index m = static_cast<Index>(fixture.spec.axes.size());
    const Index stride = fixture.error_mode ? 1 : 2;
    ASSERT_EQ(csv.header.size(), static_cast<std::size_t>(1 + stride * m)) << path;
    // Tolerance, not equality: another libm may round exp/log/sin differently.
    double worst = 0;
    for (std::size_t k = 0; k < csv.rows.size(); ++k) {
      const Index row = static_cast<Index>(k);
      worst = std::max(worst, std::abs(csv.rows[k][0] - positions.time(row)));
      for (Index i = 0; i < m; ++i) {
        const double value = csv.rows[k][static_cast<std::size_t>(stride * (i + 1))];
        worst = std::max(worst, std::abs(value - expected(row, i)));
      }
    }
    EXPECT_LT(worst, 1e-9) << path;
  }
  // The manifest lists every fixture with its expected verdict.
  std::ifstream manifest(directory + "/expected.csv");
  ASSERT_TRUE(manifest.good());
  std::string line;
  std::getline(manifest, line);
  EXPECT_EQ(line, "file,mode,expected,description");
  std::size_t rows = 0;
  while (std::getline(manifest, line)) {
    ASSERT_LT(rows, fixtures.size());
    const std::vector<std::string> cells = Split(line);
    ASSERT_GE(cells.size(), 4u);
    EXPECT_EQ(cells[0], fixtures[rows].file);
    EXPECT_EQ(cells[1], fixtures[rows].error_mode ? "errors" : "positions");
    EXPECT_EQ(VerdictFromString(cells[2]), fixtures[rows].expected);
    ++rows;
  }
  EXPECT_EQ(rows, fixtures.size());
}

}  // namespace
}  // namespace lyapcert
