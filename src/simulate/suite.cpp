// The labelled suite and the demo loop. docs/labelled-suite.md explains every
// case: its parameters, the verdict it must get, and why.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "lyapcert/simulate.h"

namespace lyapcert {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd Scalar(double value) { return MatrixXd::Constant(1, 1, value); }

MatrixXd Matrix(std::initializer_list<std::initializer_list<double>> rows) {
  MatrixXd matrix(static_cast<Eigen::Index>(rows.size()),
                  static_cast<Eigen::Index>(rows.begin()->size()));
  Eigen::Index i = 0;
  for (const auto& row : rows) {
    Eigen::Index j = 0;
    for (double value : row) matrix(i, j++) = value;
    ++i;
  }
  return matrix;
}

VectorXd Vector(std::initializer_list<double> values) {
  VectorXd vector(static_cast<Eigen::Index>(values.size()));
  Eigen::Index i = 0;
  for (double value : values) vector(i++) = value;
  return vector;
}

// One axis, ë = −ω² e − 2ζω ė: natural frequency ω (rad/s), damping ratio ζ.
SimulationSpec SecondOrder(std::string name, std::string axis, double omega, double zeta) {
  SimulationSpec spec;
  spec.name = std::move(name);
  spec.axes = {std::move(axis)};
  spec.stiffness = Scalar(omega * omega);
  spec.damping = Scalar(2 * zeta * omega);
  return spec;
}

LabelledCase Case(SimulationSpec spec, Verdict expected, std::string description) {
  return LabelledCase{std::move(spec), expected, std::move(description)};
}

}  // namespace

std::vector<LabelledCase> LabelledSuite() {
  std::vector<LabelledCase> suite;
  std::uint64_t seed = 1001;

  // ---- stable: must be certified ------------------------------------------
  {
    SimulationSpec s = SecondOrder("well_damped", "x", 2.0, 0.7);
    s.duration = 60;
    s.sample_period = 0.01;
    s.initial_error = Vector({0.5});
    s.steps = {{5, 0, 1.0}, {20, 0, -2.0}, {35, 0, 1.5}, {50, 0, -0.5}};
    s.sensor_noise = 0.005;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 2.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "well damped (omega_n 2 rad/s, zeta 0.7), four reference steps, "
                         "small gusts and sensor noise"));
  }
  {
    SimulationSpec s = SecondOrder("lightly_damped", "x", 3.0, 0.1);
    s.duration = 100;
    s.sample_period = 0.01;
    s.steps = {{5, 0, 1.0}, {30, 0, -1.5}, {55, 0, 0.8}, {80, 0, -0.5}};
    s.sensor_noise = 0.003;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 2.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "lightly damped (omega_n 3 rad/s, zeta 0.1): ringing steps that "
                         "decay in about 13 s, each settled before the next"));
  }
  {
    SimulationSpec s = SecondOrder("robot_joint_fast", "joint", 60.0, 0.7);
    s.duration = 5;
    s.sample_period = 0.001;
    s.initial_error = Vector({0.1});
    s.steps = {{0.5, 0, 0.3}, {1.5, 0, -0.5}, {2.5, 0, 0.2}, {3.5, 0, 0.4}};
    s.sensor_noise = 1e-4;
    s.disturbance = 5.0;
    s.disturbance_bandwidth = 30.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "fast robot joint (omega_n 60 rad/s, zeta 0.7) in rad, 1 kHz, 5 s, "
                         "encoder noise 1e-4 rad, torque disturbance"));
  }
  {
    SimulationSpec s = SecondOrder("aircraft_altitude_slow", "altitude", 0.15, 0.7);
    s.duration = 900;
    s.sample_period = 1.0;
    s.reference_offset = 10000;
    s.initial_error = Vector({80});
    s.steps = {{60, 0, 200}, {300, 0, -300}, {540, 0, 100}, {720, 0, 250}};
    s.sensor_noise = 3.0;
    s.disturbance = 0.3;
    s.disturbance_bandwidth = 0.3;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "slow aircraft altitude hold (omega_n 0.15 rad/s, zeta 0.7) in feet "
                         "at 10000 ft, 1 Hz, 15 min, steps of 100-300 ft, baro noise 3 ft, "
                         "vertical gusts"));
  }
  {
    SimulationSpec s = SecondOrder("gusty_noisy", "y", 1.5, 0.5);
    s.duration = 120;
    s.sample_period = 0.02;
    s.steps = {{10, 0, 2.0}, {40, 0, -2.0}, {70, 0, 1.5}, {100, 0, -1.5}};
    s.sensor_noise = 0.02;
    s.disturbance = 0.5;
    s.disturbance_bandwidth = 3.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "stable loop (omega_n 1.5 rad/s, zeta 0.5) under strong gusts "
                         "(0.5 m/s^2) with sensor noise 2 cm on the positions"));
  }
  {
    SimulationSpec s = SecondOrder("decay_from_initial_error", "x", 1.0, 0.3);
    s.duration = 30;
    s.sample_period = 0.02;
    s.initial_error = Vector({2.0});
    s.sensor_noise = 0.005;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "one decaying oscillation from an initial error of 2 (omega_n 1 "
                         "rad/s, zeta 0.3), no steps, then the noise floor"));
  }
  {
    SimulationSpec s;
    s.name = "coupled_2axis";
    s.axes = {"x", "y"};
    s.stiffness = Matrix({{4.0, 1.0}, {0.5, 3.0}});
    s.damping = Matrix({{2.6, 0.4}, {0.2, 2.2}});
    s.duration = 60;
    s.sample_period = 0.01;
    s.steps = {{5, 0, 1.0}, {15, 1, -1.0}, {30, 0, -1.5}, {40, 1, 2.0}, {50, 0, 0.5}};
    s.sensor_noise = 0.004;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 2.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "two coupled axes (off-diagonal K and D, non-symmetric), stable, "
                         "steps on each axis"));
  }
  {
    SimulationSpec s;
    s.name = "coupled_3axis";
    s.axes = {"roll", "pitch", "yaw"};
    s.stiffness = Matrix({{9.0, 1.0, 0.5}, {1.0, 6.0, 0.8}, {0.5, 0.8, 4.0}});
    s.damping = Matrix({{4.2, 0.5, 0.2}, {0.5, 3.4, 0.3}, {0.2, 0.3, 2.8}});
    s.duration = 80;
    s.sample_period = 0.02;
    s.initial_error = Vector({0.1, -0.1, 0.2});
    s.steps = {{5, 0, 0.3},  {15, 1, -0.25}, {25, 2, 0.5}, {40, 0, -0.4},
               {50, 1, 0.3}, {60, 2, -0.6},  {70, 0, 0.2}};
    s.sensor_noise = 0.002;
    s.disturbance = 0.02;
    s.disturbance_bandwidth = 3.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "three coupled attitude axes in rad (symmetric coupling), stable, "
                         "steps on every axis"));
  }
  {
    SimulationSpec s = SecondOrder("saturating_actuator", "x", 2.0, 0.7);
    s.duration = 80;
    s.sample_period = 0.01;
    s.control_limit = 3.0;
    s.steps = {{5, 0, 4.0}, {25, 0, -4.0}, {45, 0, -3.0}, {62, 0, 3.0}};
    s.sensor_noise = 0.005;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 2.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "actuator saturating at 3 m/s^2 for about a second after each "
                         "4 m step (linear demand 16 m/s^2), still stable"));
  }
  {
    SimulationSpec s = SecondOrder("sparse_quantised_adsb", "altitude", 0.05, 0.7);
    s.duration = 3600;
    s.sample_period = 7.0;
    s.sample_jitter = 0.4;
    s.reference_offset = 30000;
    s.steps = {{120, 0, 1000}, {1200, 0, -2000}, {2400, 0, 1500}};
    s.sensor_noise = 4.0;
    s.quantization = 25.0;
    s.disturbance = 0.1;
    s.disturbance_bandwidth = 0.2;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "ADS-B-like altitude log: 25 ft quantisation, 4.2-9.8 s between "
                         "samples, slow loop (omega_n 0.05 rad/s, zeta 0.7), 1 h at 30000 ft"));
  }

  // ---- unstable: must not be certified -------------------------------------
  {
    // σ = +0.02 ω: ë = −ω² e + 2σ ė, a 55-fold growth over 100 s.
    SimulationSpec s = SecondOrder("negative_damping_slow", "x", 2.0, -0.02);
    s.duration = 100;
    s.sample_period = 0.01;
    s.initial_error = Vector({0.1});
    s.sensor_noise = 0.005;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "slowly growing oscillation: negative damping, growth rate "
                         "0.02 omega_n (0.04 1/s), 55-fold over the log"));
  }
  {
    SimulationSpec s = SecondOrder("robot_joint_growing", "joint", 60.0, -0.01);
    s.duration = 5;
    s.sample_period = 0.001;
    s.initial_error = Vector({0.01});
    s.sensor_noise = 1e-4;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "fast robot joint (omega_n 60 rad/s) with negative damping, growth "
                         "rate 0.6 1/s, 20-fold over 5 s at 1 kHz"));
  }
  {
    // s² + 2s − 1 = 0: s = −1 ± √2, one mode grows at 0.414 1/s.
    SimulationSpec s;
    s.name = "divergence";
    s.axes = {"x"};
    s.stiffness = Scalar(-1.0);
    s.damping = Scalar(2.0);
    s.duration = 20;
    s.sample_period = 0.01;
    s.initial_error = Vector({0.01});
    s.sensor_noise = 0.002;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "divergence: negative stiffness, real mode at +0.414 1/s, the error "
                         "grows from 0.01 to about 40"));
  }
  {
    SimulationSpec s = SecondOrder("limit_cycle", "x", 2.0, 0.0);
    s.limit_cycle_amplitude = 0.5;
    s.limit_cycle_gain = 0.6;
    s.duration = 60;
    s.sample_period = 0.01;
    s.initial_error = Vector({0.05});
    s.sensor_noise = 0.005;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "van der Pol limit cycle (mu 0.6 1/s, amplitude 2a = 1): the error "
                         "grows from 0.05 and then oscillates forever"));
  }
  {
    SimulationSpec s = SecondOrder("undamped", "x", 2.0, 0.0);
    s.duration = 60;
    s.sample_period = 0.01;
    s.initial_error = Vector({1.0});
    s.sensor_noise = 0.005;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "undamped oscillation (D = 0): amplitude 1 that never decays"));
  }
  {
    SimulationSpec s;
    s.name = "one_unstable_axis";
    s.axes = {"x", "y", "z"};
    s.stiffness = Matrix({{4.0, 0, 0}, {0, 2.25, 0}, {0, 0, 6.25}});
    // Axis z: ω 2.5 rad/s, σ = +0.023 1/s, a 10-fold growth, small beside
    // the steps of x and y.
    s.damping = Matrix({{2.8, 0, 0}, {0, 2.1, 0}, {0, 0, -0.046}});
    s.duration = 100;
    s.sample_period = 0.02;
    s.initial_error = Vector({0, 0, 0.05});
    s.steps = {{5, 0, 2.0}, {20, 1, -1.5}, {40, 0, -2.0}, {60, 1, 1.5}, {80, 0, 1.0}};
    s.sensor_noise = 0.005;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "three uncoupled axes, two well damped with large steps, the third "
                         "a slowly growing oscillation (0.05 to 0.5)"));
  }
  {
    SimulationSpec s = SecondOrder("loses_damping", "x", 2.0, 0.7);
    s.change_time = 120;
    s.damping_after = Scalar(-0.12);  // σ = +0.06 1/s after two minutes
    s.duration = 180;
    s.sample_period = 0.01;
    s.steps = {{10, 0, 1.0}, {40, 0, -1.5}, {70, 0, 1.0}, {100, 0, -0.5}, {125, 0, 0.5}};
    s.sensor_noise = 0.005;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 2.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "well damped for two minutes, then the damping turns negative "
                         "(growth 0.06 1/s): the last minute is a growing oscillation"));
  }

  // ---- inconclusive: nothing to certify ------------------------------------
  {
    SimulationSpec s = SecondOrder("noise_floor", "x", 2.0, 0.7);
    s.duration = 60;
    s.sample_period = 0.01;
    s.sensor_noise = 0.01;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kInconclusive,
                         "a stable loop that never leaves its noise floor: zero initial "
                         "error, no steps, no gusts, sensor noise only"));
  }
  return suite;
}

SimulationSpec DemoSpec() {
  SimulationSpec s = SecondOrder("drone_altitude_hold", "altitude", 2.0, 0.6);
  s.duration = 60;
  s.sample_period = 0.01;
  s.reference_offset = 10.0;  // hover at 10 m
  s.steps = {{5, 0, 3.0}, {18, 0, -2.0}, {30, 0, 4.0}, {44, 0, -5.0}};
  s.sensor_noise = 0.02;  // baro / range finder, 2 cm
  s.disturbance = 0.3;    // vertical gusts, m/s^2
  s.disturbance_bandwidth = 2.0;
  s.seed = 42;
  return s;
}

}  // namespace lyapcert
