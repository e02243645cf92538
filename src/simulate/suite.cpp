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

// Moves of one profile and duration on one axis: {time, displacement}.
std::vector<ReferenceMove> Moves(int axis, MoveProfile profile, double duration,
                                 std::initializer_list<std::pair<double, double>> moves) {
  std::vector<ReferenceMove> result;
  for (const auto& [time, value] : moves) result.push_back({time, axis, value, duration, profile});
  return result;
}

// The two sines of the sine_reference_* cases: 1 unit at 0.2 Hz plus 0.3 at 0.7 Hz.
std::vector<ReferenceSine> TwoSines() { return {{0, 1.0, 0.2, 0.0}, {0, 0.3, 0.7, 1.0}}; }

}  // namespace

// NOLINTNEXTLINE(readability-function-size): a data table, one entry per case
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

// NOLINTNEXTLINE(readability-function-size): a data table, one entry per case
std::vector<LabelledCase> ExtendedSuite() {
  std::vector<LabelledCase> suite;
  std::uint64_t seed = 2001;
  using enum MoveProfile;

  // ---- moving references: an input, not a violation (DESIGN.md trap 10) ----
  const std::vector<ReferenceMove> smoothed = Moves(
      0, kSmoothedStep, 1.5, {{5, 1.0}, {14, -2.0}, {23, 1.5}, {32, -0.5}, {41, 2.0}, {50, -1.0}});
  {
    SimulationSpec s = SecondOrder("smoothed_steps_stable", "x", 2.0, 0.7);
    s.duration = 60;
    s.sample_period = 0.01;
    s.moves = smoothed;
    s.sensor_noise = 0.005;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 2.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "stable loop (omega_n 2 rad/s, zeta 0.7) tracking six smoothed steps "
                         "of 0.5-2 (1.5 s filters): the error grows while r accelerates"));
  }
  {
    SimulationSpec s = SecondOrder("smoothed_steps_negative_damping", "x", 2.0, -0.03);
    s.duration = 40;
    s.sample_period = 0.01;
    for (ReferenceMove move : smoothed) {
      if (move.time >= s.duration) continue;
      move.value *= 0.5;
      s.moves.push_back(move);
    }
    s.sensor_noise = 0.005;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 2.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "the smoothed steps (halved, 40 s) on a loop with negative damping "
                         "(zeta -0.03, growth 0.06 1/s): each move's ringing grows"));
  }
  const std::vector<ReferenceMove> trapezoids =
      Moves(0, kTrapezoid, 2.0, {{3, 2.0}, {10, -3.0}, {17, 1.0}, {24.8, 2.5}, {31.8, -1.5}});
  // (24.8 and 31.8 rather than 24 and 31: timed so that on the undamped loop
  // the ringing the last moves leave adds up, and the log's last tenth rings
  // more than its first.)
  {
    SimulationSpec s = SecondOrder("trapezoid_moves_stable", "x", 4.0, 0.8);
    s.duration = 40;
    s.sample_period = 0.005;
    s.moves = trapezoids;
    s.rate_feedthrough = s.damping;  // no velocity feed-forward
    s.sensor_noise = 0.002;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 3.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "stable loop (omega_n 4 rad/s, zeta 0.8) without velocity "
                         "feed-forward (F = D) following acceleration-limited moves of 1-3 "
                         "over 2 s"));
  }
  {
    SimulationSpec s = SecondOrder("trapezoid_moves_undamped", "x", 4.0, 0.0);
    s.duration = 40;
    s.sample_period = 0.005;
    s.moves = trapezoids;
    s.rate_feedthrough = s.damping;  // F = D = 0
    s.sensor_noise = 0.002;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 3.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "the same moves on an undamped loop (zeta 0): every move leaves an "
                         "oscillation that never decays"));
  }
  const MatrixXd joint_stiffness = Matrix({{100.0, 12.0}, {12.0, 64.0}});
  const std::vector<ReferenceMove> joint_moves = [] {
    std::vector<ReferenceMove> moves =
        Moves(0, kMinimumJerk, 1.5, {{2, 0.8}, {9, -1.0}, {16, 0.5}, {23, -0.3}});
    for (const ReferenceMove& move :
         Moves(1, kMinimumJerk, 1.0, {{4, -0.6}, {11, 0.9}, {18, -0.4}, {26, 0.3}})) {
      moves.push_back(move);
    }
    moves.push_back({13, 1, 0.5, 2.0, kMinimumJerk});  // overlaps the one at 11
    return moves;
  }();
  {
    SimulationSpec s;
    s.name = "minjerk_2joint_stable";
    s.axes = {"shoulder", "elbow"};
    s.stiffness = joint_stiffness;
    s.damping = Matrix({{14.0, 1.5}, {1.5, 11.0}});
    s.duration = 30;
    s.sample_period = 0.005;
    s.moves = joint_moves;
    s.sensor_noise = 1e-4;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "two coupled robot joints (rad), stable, minimum-jerk moves of "
                         "0.3-1 rad over 1-2 s on both, encoder noise 1e-4 rad"));
  }
  {
    SimulationSpec s;
    s.name = "minjerk_2joint_one_unstable";
    s.axes = {"shoulder", "elbow"};
    s.stiffness = joint_stiffness;
    s.damping = Matrix({{14.0, 1.5}, {1.5, -0.05}});  // the elbow's damping is negative
    s.duration = 30;
    s.sample_period = 0.005;
    s.moves = joint_moves;
    s.initial_error = Vector({0.0, 0.005});
    s.sensor_noise = 1e-4;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "the same joints and moves, the elbow with negative damping: its "
                         "oscillation grows through the moves"));
  }
  {
    SimulationSpec s = SecondOrder("sine_reference_stable", "x", 3.0, 0.5);
    s.duration = 60;
    s.sample_period = 0.01;
    s.sines = TwoSines();
    s.sensor_noise = 0.005;
    s.disturbance = 0.05;
    s.disturbance_bandwidth = 2.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "stable loop (omega_n 3 rad/s, zeta 0.5) tracking a reference that "
                         "never rests: sines of 1 at 0.2 Hz and 0.3 at 0.7 Hz"));
  }
  {
    SimulationSpec s = SecondOrder("sine_reference_undamped", "x", 3.0, 0.0);
    s.duration = 60;
    s.sample_period = 0.01;
    s.sines = TwoSines();
    // Beside the forced response (0.21 at 0.2 Hz, 0.56 at 0.7 Hz) this
    // leaves a free oscillation of ≈ 0.53 at 3 rad/s.
    s.initial_error = Vector({1.0});
    s.initial_error_rate = Vector({1.0});
    s.sensor_noise = 0.005;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "the same sines on an undamped loop (zeta 0) from an initial error "
                         "of 1: the free oscillation at 3 rad/s never decays"));
  }
  {
    SimulationSpec s = SecondOrder("sine_reference_limit_cycle", "x", 2.0, 0.0);
    s.limit_cycle_amplitude = 0.5;
    s.limit_cycle_gain = 0.6;
    s.duration = 60;
    s.sample_period = 0.01;
    // The sines at half amplitude: at full amplitude they entrain the
    // oscillator (runs from different starts converge onto one forced
    // orbit), and the log would show a contracting forced response; at half
    // the self-sustained cycle stays visible beside the forcing.
    s.sines = TwoSines();
    for (ReferenceSine& sine : s.sines) sine.amplitude *= 0.5;
    s.initial_error = Vector({0.05});
    s.sensor_noise = 0.005;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "the van der Pol loop of limit_cycle (mu 0.6, a 0.5) tracking the "
                         "sines at half amplitude: bounded, never converging, unstable at "
                         "the origin"));
  }

  // ---- evidence classes: weigh what was seen against the noise floor --------
  {
    SimulationSpec s = SecondOrder("pd_20hz_eight_moves", "x", 2.5, 0.7);
    s.duration = 60;
    s.sample_period = 0.05;
    s.moves = Moves(0, kSmoothedStep, 1.0,
                    {{3, 1.0},
                     {10, -1.5},
                     {17, 2.0},
                     {24, -1.0},
                     {31, 0.5},
                     {38, -2.0},
                     {45, 1.5},
                     {52, -0.5}});
    s.sensor_noise = 0.01;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "a PD loop (omega_n 2.5 rad/s, zeta 0.7) logged at 20 Hz for 60 s, "
                         "eight smoothed setpoint moves of 0.5-2, noise 0.01"));
  }
  {
    SimulationSpec s = SecondOrder("altitude_1hz_hour", "altitude", 0.1, 0.7);
    s.duration = 3600;
    s.sample_period = 1.0;
    s.reference_offset = 10000;
    s.moves = Moves(0, kTrapezoid, 60.0,
                    {{200, 300},
                     {600, -500},
                     {1000, 200},
                     {1500, 400},
                     {1900, -300},
                     {2400, 500},
                     {2800, -200},
                     {3200, -400}});
    s.rate_feedthrough = s.damping;  // the altitude loop has no climb-rate feed-forward
    s.sensor_noise = 3.0;
    s.disturbance = 0.2;
    s.disturbance_bandwidth = 0.3;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "aircraft altitude hold (omega_n 0.1 rad/s, zeta 0.7) in feet at "
                         "10000 ft, 1 Hz for an hour, eight acceleration-limited level "
                         "changes of 200-500 ft over 60 s, baro noise 3 ft, gusts"));
  }
  {
    SimulationSpec s = SecondOrder("adsb_capture_sparse", "altitude", 0.01, 0.8);
    s.duration = 2400;
    s.sample_period = 20;
    s.sample_period_max = 70;
    s.reference_offset = 36000;
    s.initial_error = Vector({2000});
    s.sensor_noise = 2.0;
    s.quantization = 25;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "ADS-B log of a 2000 ft capture of 36000 ft (omega_n 0.01 rad/s, "
                         "zeta 0.8): a sample every 20-70 s for 40 min, 25 ft quantisation"));
  }
  {
    SimulationSpec s = SecondOrder("adsb_cruise_quantised", "altitude", 0.01, 0.8);
    s.duration = 3600;
    s.sample_period = 20;
    s.sample_period_max = 70;
    s.reference_offset = 36000;
    s.sensor_noise = 2.0;
    s.quantization = 25;
    s.disturbance = 0.002;  // the true altitude stays within ±14 ft
    s.disturbance_bandwidth = 0.05;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kInconclusive,
                         "ADS-B log of an hour in cruise at 36000 ft, same loop, tiny gusts: "
                         "the altitude hardly leaves one or two 25 ft levels"));
  }
  {
    SimulationSpec s = SecondOrder("adsb_loss_of_altitude", "altitude", 0.01, 0.8);
    s.duration = 1750;
    s.sample_period = 20;
    s.sample_period_max = 70;
    s.reference_offset = 36000;
    s.change_time = 1200;
    s.stiffness_after = Scalar(0.0);
    s.damping_after = Scalar(-0.002);
    s.push_after = Vector({0.018});  // ft/s², e = r − x grows: the aircraft sinks
    s.sensor_noise = 2.0;
    s.quantization = 25;
    s.disturbance = 0.002;
    s.disturbance_bandwidth = 0.05;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "ADS-B log: 20 min of cruise at 36000 ft, then the altitude hold "
                         "fails (no stiffness, slightly negative damping, a steady sink) and "
                         "the aircraft loses about 4000 ft in 9 min; the log ends in the loss"));
  }
  {
    SimulationSpec s = SecondOrder("disturbance_dominated_joint", "joint", 80.0, 0.7);
    s.duration = 10;
    s.sample_period = 0.002;
    s.steps = {{3, 0, 0.01}, {7, 0, -0.015}};
    s.sensor_noise = 1e-4;
    s.disturbance = 120.0;  // rad/s², quasi-static error ≈ w/ω² ≈ 0.02 rad
    s.disturbance_bandwidth = 0.5;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "stiff joint (omega_n 80 rad/s, zeta 0.7) pushed around by a slow, "
                         "large unmeasured load (0.5 rad/s): the error mostly wanders with "
                         "it; two small steps"));
  }
  {
    SimulationSpec s;
    s.name = "coupled_weak_axis";
    s.axes = {"x", "y"};
    s.stiffness = Matrix({{4.0, 0.5}, {0.1, 3.0}});
    s.damping = Matrix({{2.6, 0.3}, {0.05, 2.4}});
    s.duration = 60;
    s.sample_period = 0.01;
    s.steps = {{5, 0, 2.0}, {15, 0, -3.0}, {30, 1, 0.15}, {40, 0, 2.5}, {50, 0, -1.5}};
    s.sensor_noise = 0.004;
    s.disturbance = 0.03;
    s.disturbance_bandwidth = 2.0;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "two coupled stable axes: x with large steps, y only lightly excited "
                         "(one step of 0.15, about 40 noise floors)"));
  }
  {
    SimulationSpec s = SecondOrder("growing_oscillation_slow", "x", 1.0, -0.01);
    s.duration = 300;
    s.sample_period = 0.1;
    s.initial_error = Vector({0.05});
    s.sensor_noise = 0.005;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kNotCertified,
                         "a very slowly growing oscillation (zeta -0.01, omega_n 1 rad/s, "
                         "growth 0.01 1/s): 0.05 to 1 over five minutes at 10 Hz"));
  }
  {
    // The joint and load above, moved further than the load pushes it: the
    // bound then sits inside what the log visited (trap 14, the certified side).
    SimulationSpec s = SecondOrder("disturbance_dominated_joint_stepped", "joint", 80.0, 0.7);
    s.duration = 10;
    s.sample_period = 0.002;
    s.steps = {{1.25, 0, 0.03}, {3.75, 0, -0.06}, {6.25, 0, 0.06}, {8.75, 0, -0.06}};
    s.sensor_noise = 1e-4;
    s.disturbance = 120.0;
    s.disturbance_bandwidth = 0.5;
    s.seed = seed++;
    suite.push_back(Case(s, Verdict::kCertified,
                         "the stiff joint under the same slow, large load, with four setpoint "
                         "steps of 0.03-0.06 rad, as large as the load's push: contraction is "
                         "seen beyond the load's ball"));
  }
  return suite;
}

SimulationSpec DemoSpec() {
  SimulationSpec s = SecondOrder("drone_altitude_hold", "altitude", 2.0, 0.6);
  s.duration = 60;
  s.sample_period = 0.01;
  s.reference_offset = 10.0;  // hover at 10 m
  // Rate-limited setpoint changes, as a flight stack's position controller
  // plans them: acceleration-limited moves of 2–5 m over 2.5–4 s.
  s.moves = {{5, 0, 3.0, 3.0, MoveProfile::kTrapezoid},
             {18, 0, -2.0, 2.5, MoveProfile::kTrapezoid},
             {30, 0, 4.0, 3.5, MoveProfile::kTrapezoid},
             {44, 0, -5.0, 4.0, MoveProfile::kTrapezoid}};
  s.rate_feedthrough = Eigen::MatrixXd::Constant(1, 1, 2 * 0.6 * 2.0);  // no velocity feed-forward
  s.sensor_noise = 0.02;                                                // baro / range finder, 2 cm
  s.disturbance = 0.3;                                                  // vertical gusts, m/s^2
  s.disturbance_bandwidth = 2.0;
  s.seed = 42;
  return s;
}

}  // namespace lyapcert
