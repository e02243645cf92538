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

/// A reference step on one axis at a given time (position units). r is
/// right-continuous: a sample at `time` already sees the new reference, and
/// since e = r − x with x continuous, e jumps by `value` at `time`.
struct ReferenceStep {
  double time = 0;
  int axis = 0;
  double value = 0;
};

/// Tracking-error dynamics of m axes under a black-box controller:
///   ë = −K e − D ė + f_nl(e, ė) − w(t),   e = r − x,
/// with x the measured state (plus sensor noise and quantisation) and w a
/// disturbance (band-limited gusts). Integrated with RK4 at an internal step
/// h ≤ min(sample_period/10, 0.02/ω_max), ω_max ≥ the spectral radius of
/// [0 I; −K −D] (½(‖D‖ + √(‖D‖² + 4‖K‖)), plus 3μ with a limit cycle; the
/// larger of before and after a damping change); reference steps and the
/// damping change are integrated to their exact times. Sampled at
/// t_0 = 0, t_k = (k + u_k·sample_jitter)·sample_period, u_k uniform in
/// [−½, ½), N = ⌊duration/sample_period⌋ + 1 samples.
/// Randomness: one std::mt19937_64 per stream (sensor noise, disturbance,
/// jitter), each seeded from `seed` and the stream id, so switching one
/// stream on or off leaves the others' draws unchanged; normals by
/// Box–Muller, so logs do not depend on the standard library.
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
  /// Saturation of the corrective acceleration −K e − D ė, clipped per axis
  /// to ±control_limit (position units/s²; infinity: none).
  double control_limit = std::numeric_limits<double>::infinity();
  double duration = 60;         ///< time units
  double sample_period = 0.01;  ///< nominal
  double sample_jitter = 0;     ///< uniform jitter, fraction of sample_period
  double sensor_noise = 0;      ///< std of white noise on measured x (not on r)
  double quantization = 0;      ///< > 0: measured x rounded to multiples of this
  /// Stationary std of the gust acceleration w (position units/s²): w is
  /// white noise through a first-order filter ẇ = −β w + noise, discretised
  /// exactly (w ← e^{−βh} w + σ√(1 − e^{−2βh}) n), held over each RK4 step,
  /// started in its stationary distribution.
  double disturbance = 0;
  double disturbance_bandwidth = 1.0;  ///< β, rad/s of the first-order gust filter
  Eigen::VectorXd initial_error;       ///< e(0), size m (zero if empty)
  Eigen::VectorXd initial_error_rate;  ///< ė(0), size m (zero if empty)
  double reference_offset = 0;         ///< constant added to r and x (e.g. a cruise altitude)
  std::vector<ReferenceStep> steps;
  std::uint64_t seed = 1;
};

/// Simulates the loop; returns positions-mode series (reference, state;
/// `source` is spec.name). Throws InputError naming the field and value for
/// an invalid spec (shapes, non-finite or out-of-range numbers), and when
/// the simulated error overflows (a divergence run for too long).
[[nodiscard]] RawSeries Simulate(const SimulationSpec& spec);

/// Writes series as CSV: `time,<axis>_ref,<axis>` (positions mode) or
/// `time,<axis>_err` (error mode; `<axis>_err_rate`, `<axis>_err_accel`
/// follow when present); numbers via std::to_chars (shortest round-trip).
/// Throws InputError on inconsistent shapes or when the file can't be written.
void WriteCsv(const RawSeries& series, const std::string& path);

/// Converts positions-mode series to error-mode series (e = r − x).
/// Throws InputError if `positions` is not a positions-mode series.
[[nodiscard]] RawSeries ToErrorSeries(const RawSeries& positions);

/// A log with the verdict it must get.
struct LabelledCase {
  SimulationSpec spec;
  Verdict expected = Verdict::kNotRun;
  std::string description;
};

/// The labelled suite (docs/labelled-suite.md lists every case and why):
/// stable, unstable and noise-floor logs, one and several axes, fast and
/// slow, each ≤ 20,000 samples.
[[nodiscard]] std::vector<LabelledCase> LabelledSuite();

/// The built-in demo: a drone altitude-hold loop (axis "altitude", metres,
/// ω_n 2 rad/s, ζ 0.6, 100 Hz, 60 s, steps of 2–5 m, 2 cm sensor noise,
/// gusts), stable.
[[nodiscard]] SimulationSpec DemoSpec();

}  // namespace lyapcert
