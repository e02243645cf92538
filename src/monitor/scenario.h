// The monitoring scenario of the replay test, the benchmark and the browser
// test: a loop well damped for two minutes that then loses its damping.
#pragma once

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

}  // namespace lyapcert::monitor
