#include "lyapcert/simulate.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <string>
#include <system_error>
#include <vector>

#include "lyapcert/error.h"
#include "simulate/random.h"

namespace lyapcert {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// Fewest internal RK4 steps per sample interval, and the largest step as a
// fraction of the fastest time scale 1/ω_max: RK4's local error is then
// ~(0.02)^5 relative per step, far below any sensor noise we simulate.
constexpr double kStepsPerSample = 10;
constexpr double kStepTimesOmega = 0.02;
// A guard against specs that would allocate absurd logs.
constexpr double kMaxSamples = 1e8;
// (1 + x)e^{−x} = 0.02 at x = 5.834: a critically damped filter of natural
// frequency ω_f = 5.834/T is within 2 % of its step after T.
constexpr double kSmoothedStepSettling = 5.834;

[[noreturn]] void Fail(const SimulationSpec& spec, const std::string& what) {
  throw InputError("simulation spec '" + spec.name + "': " + what);
}

std::string Num(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string Shape(const MatrixXd& matrix) {
  return std::to_string(matrix.rows()) + " x " + std::to_string(matrix.cols());
}

void CheckFinite(const SimulationSpec& spec, const std::string& field, double value) {
  if (!std::isfinite(value)) Fail(spec, field + " must be finite, got " + Num(value));
}

void CheckNonNegative(const SimulationSpec& spec, const std::string& field, double value) {
  if (!(value >= 0) || !std::isfinite(value)) {
    Fail(spec, field + " must be finite and >= 0, got " + Num(value));
  }
}

void CheckMatrix(const SimulationSpec& spec, const std::string& field, const MatrixXd& matrix,
                 Index m) {
  if (matrix.rows() != m || matrix.cols() != m) {
    Fail(spec, field + " must be " + std::to_string(m) + " x " + std::to_string(m) +
                   " (one row per axis), got " + Shape(matrix));
  }
  for (Index i = 0; i < m; ++i) {
    for (Index j = 0; j < m; ++j) {
      if (!std::isfinite(matrix(i, j))) {
        Fail(spec, field + "(" + std::to_string(i) + "," + std::to_string(j) +
                       ") must be finite, got " + Num(matrix(i, j)));
      }
    }
  }
}

VectorXd CheckedVector(const SimulationSpec& spec, const std::string& field, const VectorXd& vector,
                       Index m) {
  if (vector.size() == 0) return VectorXd::Zero(m);
  if (vector.size() != m) {
    Fail(spec, field + " must have " + std::to_string(m) + " entries (one per axis), got " +
                   std::to_string(vector.size()));
  }
  for (Index i = 0; i < m; ++i) CheckFinite(spec, field + "(" + std::to_string(i) + ")", vector(i));
  return vector;
}

void Validate(const SimulationSpec& spec) {
  const Index m = static_cast<Index>(spec.axes.size());
  if (m == 0) Fail(spec, "axes must name at least one axis");
  for (std::size_t i = 0; i < spec.axes.size(); ++i) {
    if (spec.axes[i].empty()) Fail(spec, "axes[" + std::to_string(i) + "] is empty");
    for (std::size_t j = 0; j < i; ++j) {
      if (spec.axes[i] == spec.axes[j]) Fail(spec, "axis name '" + spec.axes[i] + "' repeats");
    }
  }
  CheckMatrix(spec, "stiffness", spec.stiffness, m);
  CheckMatrix(spec, "damping", spec.damping, m);
  if (std::isnan(spec.change_time) || spec.change_time < 0) {
    Fail(spec, "change_time must be >= 0 (infinity: no change), got " + Num(spec.change_time));
  }
  if (std::isfinite(spec.change_time)) {
    // At least one of the two must change; an empty one stays as it was.
    if (spec.damping_after.size() > 0 || spec.stiffness_after.size() == 0) {
      CheckMatrix(spec, "damping_after", spec.damping_after, m);
    }
  }
  if (spec.stiffness_after.size() > 0) {
    CheckMatrix(spec, "stiffness_after", spec.stiffness_after, m);
  }
  if (spec.push_after.size() > 0) CheckedVector(spec, "push_after", spec.push_after, m);
  if (spec.rate_feedthrough.size() > 0) {
    CheckMatrix(spec, "rate_feedthrough", spec.rate_feedthrough, m);
  }
  CheckNonNegative(spec, "limit_cycle_amplitude", spec.limit_cycle_amplitude);
  CheckFinite(spec, "limit_cycle_gain", spec.limit_cycle_gain);
  if (!(spec.control_limit > 0)) {
    Fail(spec,
         "control_limit must be > 0 (infinity: no saturation), got " + Num(spec.control_limit));
  }
  if (!(spec.duration > 0) || !std::isfinite(spec.duration)) {
    Fail(spec, "duration must be finite and > 0, got " + Num(spec.duration));
  }
  if (!(spec.sample_period > 0) || !std::isfinite(spec.sample_period)) {
    Fail(spec, "sample_period must be finite and > 0, got " + Num(spec.sample_period));
  }
  if (spec.duration / spec.sample_period > kMaxSamples) {
    Fail(spec, "duration / sample_period = " + Num(spec.duration / spec.sample_period) +
                   " samples, more than " + Num(kMaxSamples));
  }
  if (spec.duration < spec.sample_period) {
    Fail(spec, "duration " + Num(spec.duration) + " is shorter than one sample_period " +
                   Num(spec.sample_period));
  }
  if (!(spec.sample_jitter >= 0 && spec.sample_jitter < 1)) {
    Fail(spec, "sample_jitter must be in [0, 1) (fraction of sample_period), got " +
                   Num(spec.sample_jitter));
  }
  if (!(spec.sample_period_max == 0 ||
        (spec.sample_period_max >= spec.sample_period && std::isfinite(spec.sample_period_max)))) {
    Fail(spec, "sample_period_max must be 0 (regular sampling) or finite and >= sample_period " +
                   Num(spec.sample_period) + ", got " + Num(spec.sample_period_max));
  }
  if (spec.sample_period_max > spec.sample_period && spec.sample_jitter > 0) {
    Fail(spec, "sample_jitter must be 0 with sparse sampling (sample_period_max " +
                   Num(spec.sample_period_max) + "), got " + Num(spec.sample_jitter));
  }
  CheckNonNegative(spec, "sensor_noise", spec.sensor_noise);
  CheckNonNegative(spec, "quantization", spec.quantization);
  CheckNonNegative(spec, "disturbance", spec.disturbance);
  if (spec.disturbance > 0 &&
      (!(spec.disturbance_bandwidth > 0) || !std::isfinite(spec.disturbance_bandwidth))) {
    Fail(spec,
         "disturbance_bandwidth must be finite and > 0, got " + Num(spec.disturbance_bandwidth));
  }
  CheckedVector(spec, "initial_error", spec.initial_error, m);
  CheckedVector(spec, "initial_error_rate", spec.initial_error_rate, m);
  CheckFinite(spec, "reference_offset", spec.reference_offset);
  for (std::size_t i = 0; i < spec.steps.size(); ++i) {
    const ReferenceStep& step = spec.steps[i];
    const std::string field = "steps[" + std::to_string(i) + "]";
    if (!(step.time >= 0) || !std::isfinite(step.time)) {
      Fail(spec, field + ".time must be finite and >= 0, got " + Num(step.time));
    }
    if (step.axis < 0 || step.axis >= m) {
      Fail(spec, field + ".axis must be in [0, " + std::to_string(m) + "), got " +
                     std::to_string(step.axis));
    }
    CheckFinite(spec, field + ".value", step.value);
  }
  const auto check_axis = [&](const std::string& field, int axis) {
    if (axis < 0 || axis >= m) {
      Fail(spec,
           field + ".axis must be in [0, " + std::to_string(m) + "), got " + std::to_string(axis));
    }
  };
  for (std::size_t i = 0; i < spec.moves.size(); ++i) {
    const ReferenceMove& move = spec.moves[i];
    const std::string field = "moves[" + std::to_string(i) + "]";
    if (!(move.time >= 0) || !std::isfinite(move.time)) {
      Fail(spec, field + ".time must be finite and >= 0, got " + Num(move.time));
    }
    check_axis(field, move.axis);
    CheckFinite(spec, field + ".value", move.value);
    if (!(move.duration > 0) || !std::isfinite(move.duration)) {
      Fail(spec, field + ".duration must be finite and > 0, got " + Num(move.duration));
    }
    if (move.profile != MoveProfile::kSmoothedStep && move.profile != MoveProfile::kTrapezoid &&
        move.profile != MoveProfile::kMinimumJerk) {
      Fail(spec, field + ".profile is not a MoveProfile, got " +
                     std::to_string(static_cast<int>(move.profile)));
    }
  }
  for (std::size_t i = 0; i < spec.sines.size(); ++i) {
    const ReferenceSine& sine = spec.sines[i];
    const std::string field = "sines[" + std::to_string(i) + "]";
    check_axis(field, sine.axis);
    CheckFinite(spec, field + ".amplitude", sine.amplitude);
    if (!(sine.frequency_hz > 0) || !std::isfinite(sine.frequency_hz)) {
      Fail(spec, field + ".frequency_hz must be finite and > 0, got " + Num(sine.frequency_hz));
    }
    CheckFinite(spec, field + ".phase", sine.phase);
  }
}

// An upper bound on the spectral radius of the linear closed loop
// [0 I; −K −D], its fastest mode: an eigenpair (λ, v), ‖v‖ = 1, solves
// λ² v + λ D v + K v = 0, so |λ|² ≤ |λ|‖D‖ + ‖K‖. (The Frobenius norm bounds
// the 2-norm; no eigen-solver needed, and the bound is within a factor ~2.)
double FastestRate(const MatrixXd& stiffness, const MatrixXd& damping) {
  const double d = damping.norm(), k = stiffness.norm();
  return 0.5 * (d + std::sqrt(d * d + 4 * k));
}

// r, ṙ, r̈ of a reference component.
struct Kinematics {
  double position = 0;
  double rate = 0;
  double accel = 0;
};

// One move at time t, with the formula of the phase that contains
// `phase_time`: at a sample that is t itself (right-continuous, like
// steps); inside an RK4 step it is the step's midpoint, so a stage at the
// step's end, where r̈ jumps, still sees the step's own phase (the left
// limit). Phases: before the move, its pieces, after it.
Kinematics MoveAt(const ReferenceMove& move, double t, double phase_time) {
  const double a = move.value, duration = move.duration;
  const double s = t - move.time, phase = phase_time - move.time;
  if (phase < 0) return {};
  switch (move.profile) {
    case MoveProfile::kSmoothedStep: {
      const double w = kSmoothedStepSettling / duration;
      const double decay = std::exp(-w * s);
      return {a * (1 - (1 + w * s) * decay), a * w * w * s * decay,
              a * w * w * (1 - w * s) * decay};
    }
    case MoveProfile::kTrapezoid: {
      // Displacement accel·q² (the two ramps) + accel·q·2q (cruise) = a.
      const double quarter = duration / 4, accel = a / (3 * quarter * quarter);
      if (phase < quarter) return {0.5 * accel * s * s, accel * s, accel};
      if (phase < 3 * quarter) {
        const double peak = accel * quarter;
        return {0.5 * accel * quarter * quarter + peak * (s - quarter), peak, 0};
      }
      if (phase < duration) {
        const double left = duration - s;
        return {a - 0.5 * accel * left * left, accel * left, -accel};
      }
      return {a, 0, 0};
    }
    case MoveProfile::kMinimumJerk: {
      if (phase >= duration) return {a, 0, 0};
      const double tau = s / duration;
      return {a * tau * tau * tau * (10 - 15 * tau + 6 * tau * tau),
              a / duration * 30 * tau * tau * (1 - tau) * (1 - tau),
              a / (duration * duration) * 60 * tau * (1 - tau) * (1 - 2 * tau)};
    }
  }
  return {};
}

// The moving part of the reference (moves and sines; steps are jumps of e,
// handled as events): r, ṙ, r̈ per axis, the instants where r̈ jumps or has
// a kink, and the fastest rate of the profiles (for the RK4 step).
class Motion {
 public:
  Motion(const SimulationSpec& spec, Index m) : moves_(spec.moves), sines_(spec.sines), m_(m) {
    for (const ReferenceMove& move : moves_) {
      breaks_.push_back(move.time);
      switch (move.profile) {
        case MoveProfile::kSmoothedStep:
          fastest_ = std::max(fastest_, kSmoothedStepSettling / move.duration);
          break;  // r̈ jumps at the start only; the tail is smooth
        case MoveProfile::kTrapezoid:
          breaks_.push_back(move.time + 0.25 * move.duration);
          breaks_.push_back(move.time + 0.75 * move.duration);
          [[fallthrough]];
        case MoveProfile::kMinimumJerk:
          breaks_.push_back(move.time + move.duration);
          fastest_ = std::max(fastest_, 2 * std::numbers::pi / move.duration);
          break;
      }
    }
    for (const ReferenceSine& sine : sines_) {
      fastest_ = std::max(fastest_, 2 * std::numbers::pi * sine.frequency_hz);
    }
    std::sort(breaks_.begin(), breaks_.end());
  }

  bool active() const { return !moves_.empty() || !sines_.empty(); }
  const std::vector<double>& breaks() const { return breaks_; }
  double fastest_rate() const { return fastest_; }

  // Sums every move and sine on its axis at time t (phases by phase_time).
  void At(double t, double phase_time, VectorXd& position, VectorXd& rate, VectorXd& accel) const {
    position.setZero(m_);
    rate.setZero(m_);
    accel.setZero(m_);
    for (const ReferenceMove& move : moves_) {
      const Kinematics k = MoveAt(move, t, phase_time);
      position(move.axis) += k.position;
      rate(move.axis) += k.rate;
      accel(move.axis) += k.accel;
    }
    for (const ReferenceSine& sine : sines_) {
      const double w = 2 * std::numbers::pi * sine.frequency_hz, angle = w * t + sine.phase;
      position(sine.axis) += sine.amplitude * std::sin(angle);
      rate(sine.axis) += sine.amplitude * w * std::cos(angle);
      accel(sine.axis) -= sine.amplitude * w * w * std::sin(angle);
    }
  }

 private:
  std::vector<ReferenceMove> moves_;
  std::vector<ReferenceSine> sines_;
  Index m_;
  std::vector<double> breaks_;
  double fastest_ = 0;
};

// Right-hand side of the error dynamics,
// ë = sat(−K e − D ė + F ṙ) + f_nl(e, ė) + r̈ − w (+ the push after a change).
// Each added term is skipped when absent, so that specs without them take
// exactly the floating-point operations they took before the terms existed.
class Dynamics {
 public:
  Dynamics(const SimulationSpec& spec, const Motion& motion, Index m)
      : stiffness_(spec.stiffness),
        damping_(spec.damping),
        feedthrough_(spec.rate_feedthrough),
        limit_(spec.control_limit),
        vdp_amplitude_(spec.limit_cycle_amplitude),
        vdp_gain_(spec.limit_cycle_gain),
        motion_(motion),
        corrective_(m),
        position_(m),
        reference_rate_(m),
        reference_accel_(m) {}

  void set_damping(const MatrixXd& damping) { damping_ = damping; }
  void set_stiffness(const MatrixXd& stiffness) { stiffness_ = stiffness; }
  void set_push(const VectorXd& push) { push_ = push; }

  // ë at time t from (e, ė) with the gust held; r̈ and ṙ from the phase that
  // contains phase_time (see MoveAt).
  void Acceleration(double t, double phase_time, const VectorXd& e, const VectorXd& rate,
                    const VectorXd& gust, VectorXd& accel) {
    const bool moving = motion_.active();
    if (moving) motion_.At(t, phase_time, position_, reference_rate_, reference_accel_);
    corrective_.noalias() = -stiffness_ * e;
    corrective_.noalias() -= damping_ * rate;
    if (moving && feedthrough_.size() > 0) corrective_.noalias() += feedthrough_ * reference_rate_;
    if (std::isfinite(limit_)) corrective_ = corrective_.cwiseMax(-limit_).cwiseMin(limit_);
    accel = corrective_ - gust;
    if (moving) accel += reference_accel_;
    if (push_.size() > 0) accel += push_;
    if (vdp_amplitude_ > 0) {
      accel.array() += vdp_gain_ * (1.0 - (e.array() / vdp_amplitude_).square()) * rate.array();
    }
  }

 private:
  MatrixXd stiffness_;
  MatrixXd damping_;
  MatrixXd feedthrough_;
  VectorXd push_;
  double limit_;
  double vdp_amplitude_;
  double vdp_gain_;
  const Motion& motion_;
  VectorXd corrective_, position_, reference_rate_, reference_accel_;
};

// Classical RK4 on (e, ė) with the gust held over the step; r̈ and ṙ at the
// stage times t, t + h/2, t + h, each in the step's own phase (the caller
// splits steps where r̈ jumps).
class Integrator {
 public:
  Integrator(Dynamics& dynamics, Index m)
      : dynamics_(dynamics), k1v_(m), k2v_(m), k3v_(m), k4v_(m), e_(m), v_(m) {}

  void Step(VectorXd& e, VectorXd& rate, const VectorXd& gust, double t, double h) {
    const double mid = t + 0.5 * h;
    dynamics_.Acceleration(t, mid, e, rate, gust, k1v_);
    const VectorXd& k1e = rate;
    e_ = e + 0.5 * h * k1e;
    v_ = rate + 0.5 * h * k1v_;
    const VectorXd k2e = v_;
    dynamics_.Acceleration(mid, mid, e_, v_, gust, k2v_);
    e_ = e + 0.5 * h * k2e;
    v_ = rate + 0.5 * h * k2v_;
    const VectorXd k3e = v_;
    dynamics_.Acceleration(mid, mid, e_, v_, gust, k3v_);
    e_ = e + h * k3e;
    v_ = rate + h * k3v_;
    const VectorXd k4e = v_;
    dynamics_.Acceleration(t + h, mid, e_, v_, gust, k4v_);
    e += (h / 6.0) * (k1e + 2.0 * k2e + 2.0 * k3e + k4e);
    rate += (h / 6.0) * (k1v_ + 2.0 * k2v_ + 2.0 * k3v_ + k4v_);
  }

 private:
  Dynamics& dynamics_;
  VectorXd k1v_, k2v_, k3v_, k4v_, e_, v_;
};

VectorXd SampleTimes(const SimulationSpec& spec) {
  if (spec.sample_period_max > spec.sample_period) {
    // Sparse: intervals uniform in [period, period_max] from their own
    // stream, until the duration; the count is not known in advance.
    internal::RandomStream intervals(spec.seed, internal::Stream::kSampleInterval);
    std::vector<double> times = {0.0};
    const double spread = spec.sample_period_max - spec.sample_period;
    for (;;) {
      const double next = times.back() + spec.sample_period + spread * intervals.Uniform();
      if (next > spec.duration) break;
      times.push_back(next);
    }
    return Eigen::Map<const VectorXd>(times.data(), static_cast<Index>(times.size()));
  }
  // The 1e-9 keeps a duration that is a whole number of periods (60 / 0.01)
  // from losing its last sample to rounding.
  const Index count = static_cast<Index>(std::floor(spec.duration / spec.sample_period + 1e-9)) + 1;
  VectorXd time(count);
  internal::RandomStream jitter(spec.seed, internal::Stream::kJitter);
  time(0) = 0;
  for (Index k = 1; k < count; ++k) {
    // Offsets in ±jitter/2 periods keep consecutive samples ≥ (1 − jitter)
    // periods apart, so time stays strictly increasing.
    const double offset =
        spec.sample_jitter > 0 ? (jitter.Uniform() - 0.5) * spec.sample_jitter : 0.0;
    time(k) = (static_cast<double>(k) + offset) * spec.sample_period;
  }
  return time;
}

// The largest RK4 step: kStepsPerSample per sample interval, and
// kStepTimesOmega of the fastest time scale (the loop before and after a
// change, the van der Pol term, the moving reference).
double MaxStep(const SimulationSpec& spec, const Motion& motion) {
  const MatrixXd& stiffness_after =
      spec.stiffness_after.size() > 0 ? spec.stiffness_after : spec.stiffness;
  const MatrixXd& damping_after = spec.damping_after.size() > 0 ? spec.damping_after : spec.damping;
  double omega_max = FastestRate(spec.stiffness, spec.damping);
  if (std::isfinite(spec.change_time)) {
    omega_max = std::max(omega_max, FastestRate(stiffness_after, damping_after));
  }
  // The van der Pol term's damping reaches −3μ at |e| = 2a.
  if (spec.limit_cycle_amplitude > 0) omega_max += 3 * std::abs(spec.limit_cycle_gain);
  // The forcing must be resolved too: a fast smoothed step or sine.
  if (motion.active()) omega_max = std::max(omega_max, motion.fastest_rate());
  double max_step = spec.sample_period / kStepsPerSample;
  if (omega_max > 0) max_step = std::min(max_step, kStepTimesOmega / omega_max);
  return max_step;
}

// The log's series at the sample times, to be filled sample by sample.
SimulatedLog EmptyLog(const SimulationSpec& spec, Index m) {
  SimulatedLog log;
  RawSeries& series = log.positions;
  series.source = spec.name;
  series.axes = spec.axes;
  series.time = SampleTimes(spec);
  const Index count = series.time.size();
  series.reference.resize(count, m);
  series.state.resize(count, m);
  log.error.resize(count, m);
  log.error_rate.resize(count, m);
  log.error_accel.resize(count, m);
  log.reference_rate.resize(count, m);
  log.reference_accel.resize(count, m);
  return log;
}

// The loop's state (e, ė, the step reference, the gust) carried from sample
// to sample: events (reference steps, the change of dynamics) at their own
// times, RK4 substeps of at most MaxStep in between, and each sample
// measured as the sensor sees it.
class Simulation {
 public:
  Simulation(const SimulationSpec& spec, const Motion& motion, Index m)
      : spec_(spec),
        motion_(motion),
        m_(m),
        steps_(spec.steps),
        max_step_(MaxStep(spec, motion)),
        dynamics_(spec, motion, m),
        integrator_(dynamics_, m),
        noise_(spec.seed, internal::Stream::kSensorNoise),
        gusts_(spec.seed, internal::Stream::kDisturbance),
        e_(CheckedVector(spec, "initial_error", spec.initial_error, m)),
        rate_(CheckedVector(spec, "initial_error_rate", spec.initial_error_rate, m)),
        reference_(VectorXd::Constant(m, spec.reference_offset)),
        gust_(VectorXd::Zero(m)),
        moving_(m),
        reference_rate_(m),
        reference_accel_(m),
        accel_(m) {
    std::stable_sort(
        steps_.begin(), steps_.end(),
        [](const ReferenceStep& a, const ReferenceStep& b) { return a.time < b.time; });
    // Start the gust filter in its stationary distribution (no start-up transient).
    if (spec.disturbance > 0) {
      for (Index i = 0; i < m; ++i) gust_(i) = spec.disturbance * gusts_.Normal();
    }
  }

  // Integrates up to `target`, splitting at every event on the way.
  void AdvanceTo(double target) {
    ApplyEvents(t_);
    const std::vector<double>& breaks = motion_.breaks();
    while (t_ < target) {
      // Integrate up to the next event exactly, so a step between two
      // samples happens at its own time, not at the next sample; likewise
      // to every instant where r̈ jumps, so no RK4 step straddles one.
      double until = target;
      if (next_step_ < steps_.size() && steps_[next_step_].time > t_) {
        until = std::min(until, steps_[next_step_].time);
      }
      if (!changed_ && spec_.change_time > t_) until = std::min(until, spec_.change_time);
      while (next_break_ < breaks.size() && breaks[next_break_] <= t_) ++next_break_;
      if (next_break_ < breaks.size()) until = std::min(until, breaks[next_break_]);
      Advance(until);
      ApplyEvents(t_);
    }
  }

  // Sample k at time `target`: the truth (e, ė, ë, ṙ, r̈) and the measured
  // position r − e with sensor noise, quantised.
  void Record(Index k, double target, SimulatedLog& log) {
    if (!e_.allFinite() || !rate_.allFinite()) {
      Fail(spec_, "the simulated error is no longer finite at t = " + Num(target) +
                      "; shorten the duration or slow the divergence");
    }
    if (motion_.active()) {
      motion_.At(target, target, moving_, reference_rate_, reference_accel_);
    } else {
      moving_.setZero();
      reference_rate_.setZero();
      reference_accel_.setZero();
    }
    dynamics_.Acceleration(target, target, e_, rate_, gust_, accel_);
    for (Index i = 0; i < m_; ++i) {
      // Without moves or sines r is the step reference itself (no + 0.0,
      // which would turn a −0 into +0).
      const double r = motion_.active() ? reference_(i) + moving_(i) : reference_(i);
      double measured = r - e_(i);
      if (spec_.sensor_noise > 0) measured += spec_.sensor_noise * noise_.Normal();
      if (spec_.quantization > 0)
        measured = std::round(measured / spec_.quantization) * spec_.quantization;
      log.positions.reference(k, i) = r;
      log.positions.state(k, i) = measured;
    }
    log.error.row(k) = e_.transpose();
    log.error_rate.row(k) = rate_.transpose();
    log.error_accel.row(k) = accel_.transpose();
    log.reference_rate.row(k) = reference_rate_.transpose();
    log.reference_accel.row(k) = reference_accel_.transpose();
  }

 private:
  // e = r − x with x continuous: a reference step makes e jump by its value.
  // Steps are right-continuous (a sample at the step time sees the new r).
  void ApplyEvents(double now) {
    while (next_step_ < steps_.size() && steps_[next_step_].time <= now) {
      const ReferenceStep& step = steps_[next_step_++];
      e_(step.axis) += step.value;
      reference_(step.axis) += step.value;
    }
    if (!changed_ && spec_.change_time <= now) {
      if (spec_.damping_after.size() > 0) dynamics_.set_damping(spec_.damping_after);
      if (spec_.stiffness_after.size() > 0) dynamics_.set_stiffness(spec_.stiffness_after);
      if (spec_.push_after.size() > 0) dynamics_.set_push(spec_.push_after);
      changed_ = true;
    }
  }

  void Advance(double until) {
    const Index substeps =
        std::max<Index>(1, static_cast<Index>(std::ceil((until - t_) / max_step_)));
    const double h = (until - t_) / static_cast<double>(substeps);
    // Exact discretisation of the first-order gust filter
    // dw = −β w dt + σ √(2β) dW over one step h (stationary std σ).
    const double phi = std::exp(-spec_.disturbance_bandwidth * h);
    const double innovation = spec_.disturbance * std::sqrt(std::max(0.0, 1.0 - phi * phi));
    const double start = t_;
    for (Index s = 0; s < substeps; ++s) {
      integrator_.Step(e_, rate_, gust_, start + static_cast<double>(s) * h, h);
      if (spec_.disturbance > 0) {
        for (Index i = 0; i < m_; ++i) gust_(i) = phi * gust_(i) + innovation * gusts_.Normal();
      }
    }
    t_ = until;
  }

  const SimulationSpec& spec_;
  const Motion& motion_;
  const Index m_;
  std::vector<ReferenceStep> steps_;  // by time
  const double max_step_;
  Dynamics dynamics_;
  Integrator integrator_;
  internal::RandomStream noise_;
  internal::RandomStream gusts_;
  VectorXd e_, rate_, reference_, gust_;
  VectorXd moving_, reference_rate_, reference_accel_, accel_;
  bool changed_ = false;
  std::size_t next_step_ = 0, next_break_ = 0;
  double t_ = 0;
};

}  // namespace

SimulatedLog SimulateWithTruth(const SimulationSpec& spec) {
  Validate(spec);
  const Index m = static_cast<Index>(spec.axes.size());
  const Motion motion(spec, m);
  SimulatedLog log = EmptyLog(spec, m);
  Simulation simulation(spec, motion, m);
  for (Index k = 0; k < log.positions.time.size(); ++k) {
    const double target = log.positions.time(k);
    simulation.AdvanceTo(target);
    simulation.Record(k, target, log);
  }
  return log;
}

RawSeries Simulate(const SimulationSpec& spec) { return SimulateWithTruth(spec).positions; }

RawSeries ToErrorSeries(const RawSeries& positions) {
  const Index count = positions.time.size();
  const Index m = static_cast<Index>(positions.axes.size());
  if (positions.reference.rows() != count || positions.reference.cols() != m ||
      positions.state.rows() != count || positions.state.cols() != m) {
    throw InputError(positions.source, 0, "",
                     "ToErrorSeries needs positions-mode series: reference and state " +
                         std::to_string(count) + " x " + std::to_string(m) + ", got " +
                         Shape(positions.reference) + " and " + Shape(positions.state));
  }
  RawSeries errors;
  errors.source = positions.source;
  errors.axes = positions.axes;
  errors.time = positions.time;
  errors.error = positions.reference - positions.state;
  return errors;
}

void WriteCsv(const RawSeries& series, const std::string& path) {
  const Index count = series.time.size();
  const Index m = static_cast<Index>(series.axes.size());
  const auto fits = [&](const MatrixXd& matrix) {
    return matrix.rows() == count && matrix.cols() == m;
  };
  const auto optional_fits = [&](const MatrixXd& matrix) {
    return matrix.size() == 0 || fits(matrix);
  };
  const bool positions = series.reference.size() > 0 || series.state.size() > 0;
  if (m == 0) throw InputError(path, 0, "", "cannot write series without axes");
  if (positions) {
    if (!fits(series.reference) || !fits(series.state) || series.error.size() > 0) {
      throw InputError(path, 0, "",
                       "positions-mode series need reference and state " + std::to_string(count) +
                           " x " + std::to_string(m) + " and no error, got reference " +
                           Shape(series.reference) + ", state " + Shape(series.state) + ", error " +
                           Shape(series.error));
    }
  } else if (!fits(series.error) || !optional_fits(series.error_rate) ||
             !optional_fits(series.error_accel)) {
    throw InputError(path, 0, "",
                     "error-mode series need error " + std::to_string(count) + " x " +
                         std::to_string(m) + " (rates, accels optional, same shape), got " +
                         Shape(series.error) + ", " + Shape(series.error_rate) + ", " +
                         Shape(series.error_accel));
  }

  std::string text = "time";
  for (const std::string& axis : series.axes) {
    if (positions) {
      text += "," + axis + "_ref," + axis;
    } else {
      text += "," + axis + "_err";
      if (series.error_rate.size() > 0) text += "," + axis + "_err_rate";
      if (series.error_accel.size() > 0) text += "," + axis + "_err_accel";
    }
  }
  text += '\n';
  char buffer[32];
  const auto append = [&](double value) {
    const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
    text.append(buffer, result.ptr);
  };
  for (Index k = 0; k < count; ++k) {
    append(series.time(k));
    for (Index i = 0; i < m; ++i) {
      text += ',';
      if (positions) {
        append(series.reference(k, i));
        text += ',';
        append(series.state(k, i));
      } else {
        append(series.error(k, i));
        if (series.error_rate.size() > 0) {
          text += ',';
          append(series.error_rate(k, i));
        }
        if (series.error_accel.size() > 0) {
          text += ',';
          append(series.error_accel(k, i));
        }
      }
    }
    text += '\n';
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(path, 0, "", "cannot open the file for writing");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) throw InputError(path, 0, "", "writing the file failed");
}

}  // namespace lyapcert
