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
  EXPECT_GT(e.cwiseAbs().maxCoeff(), 100 * s.sensor_noise);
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
