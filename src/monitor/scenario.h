// The monitoring scenarios of the replay tests, the benchmark and the
// browser test: stable loops with moving references and gusts, and loops
// that lose their damping, start a growing oscillation or lose altitude.
#pragma once

#include <string>
#include <vector>

#include "lyapcert/simulate.h"

namespace lyapcert::monitor {

/// Altitude-hold loop, ω = 2 rad/s, ζ = 0.6, 100 Hz, sensor noise and gusts,
/// reference steps every 8 s; at t = `change_time` the damping becomes
/// −0.4 1/s (ζ = −0.1): an oscillation growing like e^{0.2 t}.
inline SimulationSpec LosingDampingSpec(double duration = 180, double change_time = 120) {
  SimulationSpec s;
  s.name = "losing_damping";
  s.axes = {"altitude"};
  s.stiffness = Eigen::MatrixXd::Constant(1, 1, 4.0);
  s.damping = Eigen::MatrixXd::Constant(1, 1, 2.4);
  s.change_time = change_time;
  s.damping_after = Eigen::MatrixXd::Constant(1, 1, -0.4);
  s.duration = duration;
  s.sample_period = 0.01;
  s.sensor_noise = 0.02;
  s.disturbance = 0.3;
  s.disturbance_bandwidth = 2.0;
  s.reference_offset = 10.0;
  double value = 2.0;
  for (double t = 4; t < duration; t += 8) {
    s.steps.push_back({t, 0, value});
    value = -value;
  }
  s.seed = 2024;
  return s;
}

/// A stable loop of one or two axes for `duration` seconds at `rate` Hz:
/// ω = 2 and 3 rad/s, ζ = 0.6 and 0.7, reference moves every 15 and 11 s
/// (smoothed steps and trapezoids on the first axis, minimum-jerk moves on
/// the second, 1–3 m), gusts and 2 cm sensor noise.
inline SimulationSpec MovingReferenceSpec(int axes, double rate, double duration,
                                          std::uint64_t seed) {
  SimulationSpec s;
  s.name = "moving_reference_" + std::to_string(axes) + "axis";
  if (axes == 1) {
    s.axes = {"z"};
    s.stiffness = Eigen::MatrixXd::Constant(1, 1, 4.0);
    s.damping = Eigen::MatrixXd::Constant(1, 1, 2.4);
  } else {
    s.axes = {"x", "y"};
    s.stiffness = Eigen::Vector2d(4.0, 9.0).asDiagonal();
    s.damping = Eigen::Vector2d(2.4, 4.2).asDiagonal();
  }
  s.duration = duration;
  s.sample_period = 1 / rate;
  s.sensor_noise = 0.02;
  s.disturbance = 0.3;
  s.disturbance_bandwidth = 2.0;
  s.reference_offset = 10.0;
  double value = 2.0;
  int k = 0;
  for (double t = 5; t < duration; t += 15, ++k) {
    s.moves.push_back({t, 0, value, 3.0 + (k % 3),
                       k % 2 == 0 ? MoveProfile::kSmoothedStep : MoveProfile::kTrapezoid});
    value = k % 3 == 2 ? -3.0 : (value > 0 ? -1.0 : 2.0);
  }
  if (axes == 2) {
    double y = 1.5;
    for (double t = 9; t < duration; t += 11) {
      s.moves.push_back({t, 1, y, 2.5, MoveProfile::kMinimumJerk});
      y = -y;
    }
  }
  s.seed = seed;
  return s;
}

/// MovingReferenceSpec(1, 20 Hz) whose damping becomes `damping_after` at
/// `change_time`: −0.4 1/s loses the damping (an oscillation growing like
/// e^{0.2t}), −0.1 1/s starts a slowly growing one (e^{0.05t}).
inline SimulationSpec LosingDamping20HzSpec(double damping_after, double change_time,
                                            double duration, std::uint64_t seed) {
  SimulationSpec s = MovingReferenceSpec(1, 20, duration, seed);
  s.name = "losing_damping_20hz";
  s.change_time = change_time;
  s.damping_after = Eigen::MatrixXd::Constant(1, 1, damping_after);
  return s;
}

/// An ADS-B-like altitude log (feet): cruise at 36000 ft at a constant
/// setpoint (ω = 0.01 rad/s, ζ = 0.8, small gusts), a sample every 20–70 s,
/// 25 ft quantisation; at `change_time` the altitude hold fails (no
/// stiffness, slightly negative damping) and a steady sink of `sink` ft/s²
/// starts: a sudden loss of altitude.
inline SimulationSpec AltitudeLossSpec(double change_time, double duration, double sink,
                                       std::uint64_t seed) {
  SimulationSpec s;
  s.name = "adsb_altitude_loss";
  s.axes = {"altitude"};
  s.stiffness = Eigen::MatrixXd::Constant(1, 1, 0.01 * 0.01);
  s.damping = Eigen::MatrixXd::Constant(1, 1, 2 * 0.8 * 0.01);
  s.duration = duration;
  s.sample_period = 20;
  s.sample_period_max = 70;
  s.reference_offset = 36000;
  s.change_time = change_time;
  s.stiffness_after = Eigen::MatrixXd::Constant(1, 1, 0.0);
  s.damping_after = Eigen::MatrixXd::Constant(1, 1, -0.002);
  s.push_after = Eigen::VectorXd::Constant(1, sink);
  s.sensor_noise = 2.0;
  s.quantization = 25;
  s.disturbance = 0.002;
  s.disturbance_bandwidth = 0.05;
  s.seed = seed;
  return s;
}

}  // namespace lyapcert::monitor
