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

/// How a reference move gets from its old to its new value (each analytic:
/// r, ṙ and r̈ in closed form).
enum class MoveProfile {
  /// A step through a critically damped second-order filter,
  /// r = A(1 − (1 + ω_f τ)e^{−ω_f τ}), with ω_f = 5.834/duration so that it
  /// is within 2 % of A after `duration` (it never quite arrives). ṙ is
  /// continuous; r̈ jumps to Aω_f² at the start, as a real filter's does.
  kSmoothedStep,
  /// Acceleration-limited: constant acceleration 16A/(3T²) for T/4, cruise
  /// at the peak speed 4A/(3T) for T/2, constant deceleration for T/4
  /// (T = duration). r̈ jumps at the four phase boundaries.
  kTrapezoid,
  /// Minimum jerk, r = A(10τ³ − 15τ⁴ + 6τ⁵), τ = (t − time)/T: rest to rest,
  /// r̈ continuous (zero at both ends), peak speed 1.875A/T.
  kMinimumJerk,
};

/// A smooth reference move on one axis: `value` (a displacement, position
/// units) is added to r over `duration` from `time` on. Unlike a step, e is
/// continuous: the move drives the error through r̈ (and F ṙ).
struct ReferenceMove {
  double time = 0;
  int axis = 0;
  double value = 0;     ///< displacement
  double duration = 1;  ///< > 0, time units
  MoveProfile profile = MoveProfile::kSmoothedStep;
};

/// A reference that never rests: amplitude·sin(2π·frequency_hz·t + phase)
/// added to r on one axis from t = 0.
struct ReferenceSine {
  int axis = 0;
  double amplitude = 0;
  double frequency_hz = 0;  ///< > 0
  double phase = 0;         ///< rad
};

/// Tracking-error dynamics of m axes under a black-box controller:
///   ë = sat(−K e − D ė + F ṙ) + f_nl(e, ė) + r̈(t) − w(t),   e = r − x,
/// with x the measured state (plus sensor noise and quantisation), w a
/// disturbance (band-limited gusts, plus `push_after`), r̈ and ṙ the moving
/// reference's (a controller without acceleration feed-forward; F = 0: with
/// velocity feed-forward, F = D: without). Reference steps are instantaneous
/// (e jumps, ṙ and r̈ are not defined there and left out). Integrated with
/// RK4 at an internal step h ≤ min(sample_period/10, 0.02/ω_max), ω_max ≥
/// the spectral radius of [0 I; −K −D] (½(‖D‖ + √(‖D‖² + 4‖K‖)), plus 3μ
/// with a limit cycle; the larger of before and after a change) and ≥ the
/// rates of the moves' filters (ω_f) and sines (2πf); r̈ and ṙ are
/// evaluated at the RK4 stage times, and reference steps, the change and
/// every instant where r̈ jumps or has a kink (move starts, ends, trapezoid
/// phases) are integrated to their exact times. Sampled at t_0 = 0,
/// t_k = (k + u_k·sample_jitter)·sample_period, u_k uniform in [−½, ½),
/// N = ⌊duration/sample_period⌋ + 1 samples; or, with sample_period_max >
/// sample_period, with intervals uniform in [sample_period,
/// sample_period_max] until `duration`.
/// Randomness: one std::mt19937_64 per stream (sensor noise, disturbance,
/// jitter, sparse intervals), each seeded from `seed` and the stream id, so
/// switching one stream on or off leaves the others' draws unchanged;
/// normals by Box–Muller, so logs do not depend on the standard library.
/// A spec that uses none of the moving-reference, sparse or `*_after`
/// fields added later simulates bit for bit as before they existed.
struct SimulationSpec {
  std::string name = "loop";
  std::vector<std::string> axes = {"x"};
  Eigen::MatrixXd stiffness = Eigen::MatrixXd::Constant(1, 1, 1.0);  ///< K, m x m, 1/s²
  Eigen::MatrixXd damping = Eigen::MatrixXd::Constant(1, 1, 1.0);    ///< D, m x m, 1/s
  /// At `change_time` the damping becomes `damping_after` and the stiffness
  /// `stiffness_after` (either may be empty: unchanged; not both), and the
  /// constant `push_after` starts (for monitoring tests and sudden failures).
  double change_time = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd damping_after;
  Eigen::MatrixXd stiffness_after;
  /// Size m (empty: none): a constant, unmeasured acceleration added to ë
  /// from change_time on (position units/s²; positive: e grows, x falls
  /// behind r), a steady push the controller no longer resists.
  Eigen::VectorXd push_after;
  /// > 0: van der Pol term μ(1 − (e/a)²)ė on every axis, a stable limit cycle
  /// of amplitude ≈ 2a; `limit_cycle_gain` is μ (1/s).
  double limit_cycle_amplitude = 0;
  double limit_cycle_gain = 0;
  /// Saturation of the corrective acceleration −K e − D ė + F ṙ, clipped per
  /// axis to ±control_limit (position units/s²; infinity: none).
  double control_limit = std::numeric_limits<double>::infinity();
  double duration = 60;         ///< time units
  double sample_period = 0.01;  ///< nominal; with sample_period_max, the shortest interval
  /// > sample_period: sample intervals uniform in [sample_period,
  /// sample_period_max] (ADS-B-like sparse logs); 0: regular sampling.
  double sample_period_max = 0;
  double sample_jitter = 0;  ///< uniform jitter, fraction of sample_period (regular sampling)
  double sensor_noise = 0;   ///< std of white noise on measured x (not on r)
  double quantization = 0;   ///< > 0: measured x rounded to multiples of this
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
  std::vector<ReferenceMove> moves;
  std::vector<ReferenceSine> sines;
  /// F, m x m (empty: 0): how much of the reference rate the controller
  /// leaves uncompensated; F = D for a PD law on −ẋ without velocity
  /// feed-forward.
  Eigen::MatrixXd rate_feedthrough;
  std::uint64_t seed = 1;
};

/// A simulated log with the noise-free truths at its sample times (all
/// N x m): the true e, ė, ë (as integrated, gusts included, before sensor
/// noise and quantisation) and the reference's ṙ, r̈ (moves and sines; a
/// step contributes to neither). Right-continuous at jumps of r̈.
struct SimulatedLog {
  RawSeries positions;
  Eigen::MatrixXd error;
  Eigen::MatrixXd error_rate;
  Eigen::MatrixXd error_accel;
  Eigen::MatrixXd reference_rate;
  Eigen::MatrixXd reference_accel;
};

/// Simulates the loop; `positions` is a positions-mode series (reference =
/// the sampled r(t) + reference_offset, state = r − e plus sensor noise,
/// quantised; `source` is spec.name) with its optional reference_rate,
/// reference_accel and input fields left empty: whether a certifier is
/// given the reference's motion is the caller's choice. Throws InputError
/// naming the field and value for an invalid spec (shapes, non-finite or
/// out-of-range numbers), and when the simulated error overflows (a
/// divergence run for too long).
[[nodiscard]] SimulatedLog SimulateWithTruth(const SimulationSpec& spec);

/// SimulateWithTruth(spec).positions.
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

/// Further labelled cases (docs/labelled-suite.md, "The extended suite"):
/// moving references (smoothed steps, trapezoid and minimum-jerk moves,
/// sines), where a stable loop's error grows while r accelerates, and
/// evidence classes (sparse, slow, quantised, disturbance-dominated, weakly
/// excited logs). Each ≤ 20,000 samples, its own seed (2001, 2002, ...).
/// Kept apart from LabelledSuite() until the verdict rule handles them.
[[nodiscard]] std::vector<LabelledCase> ExtendedSuite();

/// The built-in demo: a drone altitude-hold loop (axis "altitude", metres,
/// ω_n 2 rad/s, ζ 0.6, 100 Hz, 60 s, rate-limited (trapezoid) setpoint
/// moves of 2–5 m over 2.5–4 s without velocity feed-forward, 2 cm sensor
/// noise, gusts), stable.
[[nodiscard]] SimulationSpec DemoSpec();

}  // namespace lyapcert
