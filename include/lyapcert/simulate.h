// lyapcert — a closed-loop simulator for examples, the demo and the labelled
// suite of known-answer logs.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "lyapcert/dataset.h"
#include "lyapcert/verdict.h"

namespace lyapcert {

/// A reference step on one axis at a given time (position units).
struct ReferenceStep {
  double time = 0;
  int axis = 0;
  double value = 0;
};

/// Tracking-error dynamics of m axes under a black-box controller:
///   ë = −K e − D ė + f_nl(e, ė) − w(t),   e = r − x,
/// with x the measured state (plus sensor noise and quantisation) and w a
/// disturbance (band-limited gusts). Integrated with RK4 at a fine internal
/// step, sampled at `sample_period` (optionally with jitter).
struct SimulationSpec {
  std::string name = "loop";
  std::vector<std::string> axes = {"x"};
  Eigen::MatrixXd stiffness = Eigen::MatrixXd::Constant(1, 1, 1.0);  ///< K, m x m, 1/s²
  Eigen::MatrixXd damping = Eigen::MatrixXd::Constant(1, 1, 1.0);    ///< D, m x m, 1/s
  /// At `change_time` the damping becomes `damping_after` (for monitoring tests).
  double change_time = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd damping_after;
  /// > 0: van der Pol term μ(1 − (e/a)²)ė on every axis, a stable limit cycle
  /// of amplitude ≈ 2a; `limit_cycle_gain` is μ (1/s).
  double limit_cycle_amplitude = 0;
  double limit_cycle_gain = 0;
  /// Saturation of the corrective acceleration −K e − D ė (position units/s²).
  double control_limit = std::numeric_limits<double>::infinity();
  double duration = 60;          ///< time units
  double sample_period = 0.01;   ///< nominal
  double sample_jitter = 0;      ///< uniform jitter, fraction of sample_period
  double sensor_noise = 0;       ///< std of white noise on x
  double quantization = 0;       ///< > 0: x rounded to multiples of this
  double disturbance = 0;        ///< std of the gust acceleration w
  double disturbance_bandwidth = 1.0;  ///< rad/s of the first-order gust filter
  Eigen::VectorXd initial_error;       ///< e(0), size m (zero if empty)
  Eigen::VectorXd initial_error_rate;  ///< ė(0), size m (zero if empty)
  double reference_offset = 0;   ///< constant added to r and x (e.g. a cruise altitude)
  std::vector<ReferenceStep> steps;
  std::uint64_t seed = 1;
};

/// Simulates the loop; returns positions-mode series (reference, state).
[[nodiscard]] RawSeries Simulate(const SimulationSpec& spec);

/// Writes series as CSV: `time,<axis>_ref,<axis>` (positions mode) or
/// `time,<axis>_err` (error mode); numbers via std::to_chars (round-trip).
void WriteCsv(const RawSeries& series, const std::string& path);

/// Converts positions-mode series to error-mode series (e = r − x).
[[nodiscard]] RawSeries ToErrorSeries(const RawSeries& positions);

/// A log with the verdict it must get.
struct LabelledCase {
  SimulationSpec spec;
  Verdict expected = Verdict::kNotRun;
  std::string description;
};

/// The labelled suite (docs/verdict.md lists it): stable, unstable and
/// noise-floor logs, one and several axes, fast and slow.
[[nodiscard]] std::vector<LabelledCase> LabelledSuite();

/// The built-in demo: a drone altitude-hold loop with sensor noise and gusts.
[[nodiscard]] SimulationSpec DemoSpec();

}  // namespace lyapcert
