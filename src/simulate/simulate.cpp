#include "lyapcert/simulate.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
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
  if (std::isfinite(spec.change_time)) CheckMatrix(spec, "damping_after", spec.damping_after, m);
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
}

// An upper bound on the spectral radius of the linear closed loop
// [0 I; −K −D], its fastest mode: an eigenpair (λ, v), ‖v‖ = 1, solves
// λ² v + λ D v + K v = 0, so |λ|² ≤ |λ|‖D‖ + ‖K‖. (The Frobenius norm bounds
// the 2-norm; no eigen-solver needed, and the bound is within a factor ~2.)
double FastestRate(const MatrixXd& stiffness, const MatrixXd& damping) {
  const double d = damping.norm(), k = stiffness.norm();
  return 0.5 * (d + std::sqrt(d * d + 4 * k));
}

// Right-hand side of the error dynamics, ë = sat(−K e − D ė) + f_nl(e, ė) − w.
class Dynamics {
 public:
  Dynamics(const SimulationSpec& spec, Index m)
      : stiffness_(spec.stiffness),
        damping_(spec.damping),
        limit_(spec.control_limit),
        vdp_amplitude_(spec.limit_cycle_amplitude),
        vdp_gain_(spec.limit_cycle_gain),
        corrective_(m) {}

  void set_damping(const MatrixXd& damping) { damping_ = damping; }

  void Acceleration(const VectorXd& e, const VectorXd& rate, const VectorXd& gust,
                    VectorXd& accel) {
    corrective_.noalias() = -stiffness_ * e;
    corrective_.noalias() -= damping_ * rate;
    if (std::isfinite(limit_)) corrective_ = corrective_.cwiseMax(-limit_).cwiseMin(limit_);
    accel = corrective_ - gust;
    if (vdp_amplitude_ > 0) {
      accel.array() += vdp_gain_ * (1.0 - (e.array() / vdp_amplitude_).square()) * rate.array();
    }
  }

 private:
  MatrixXd stiffness_;
  MatrixXd damping_;
  double limit_;
  double vdp_amplitude_;
  double vdp_gain_;
  VectorXd corrective_;
};

// Classical RK4 on (e, ė) with the gust held over the step.
class Integrator {
 public:
  Integrator(Dynamics& dynamics, Index m)
      : dynamics_(dynamics), k1v_(m), k2v_(m), k3v_(m), k4v_(m), e_(m), v_(m) {}

  void Step(VectorXd& e, VectorXd& rate, const VectorXd& gust, double h) {
    dynamics_.Acceleration(e, rate, gust, k1v_);
    const VectorXd& k1e = rate;
    e_ = e + 0.5 * h * k1e;
    v_ = rate + 0.5 * h * k1v_;
    const VectorXd k2e = v_;
    dynamics_.Acceleration(e_, v_, gust, k2v_);
    e_ = e + 0.5 * h * k2e;
    v_ = rate + 0.5 * h * k2v_;
    const VectorXd k3e = v_;
    dynamics_.Acceleration(e_, v_, gust, k3v_);
    e_ = e + h * k3e;
    v_ = rate + h * k3v_;
    const VectorXd k4e = v_;
    dynamics_.Acceleration(e_, v_, gust, k4v_);
    e += (h / 6.0) * (k1e + 2.0 * k2e + 2.0 * k3e + k4e);
    rate += (h / 6.0) * (k1v_ + 2.0 * k2v_ + 2.0 * k3v_ + k4v_);
  }

 private:
  Dynamics& dynamics_;
  VectorXd k1v_, k2v_, k3v_, k4v_, e_, v_;
};

VectorXd SampleTimes(const SimulationSpec& spec) {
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

}  // namespace

RawSeries Simulate(const SimulationSpec& spec) {
  Validate(spec);
  const Index m = static_cast<Index>(spec.axes.size());

  std::vector<ReferenceStep> steps = spec.steps;
  std::stable_sort(steps.begin(), steps.end(),
                   [](const ReferenceStep& a, const ReferenceStep& b) { return a.time < b.time; });

  double omega_max = FastestRate(spec.stiffness, spec.damping);
  if (std::isfinite(spec.change_time)) {
    omega_max = std::max(omega_max, FastestRate(spec.stiffness, spec.damping_after));
  }
  // The van der Pol term's damping reaches −3μ at |e| = 2a.
  if (spec.limit_cycle_amplitude > 0) omega_max += 3 * std::abs(spec.limit_cycle_gain);
  double max_step = spec.sample_period / kStepsPerSample;
  if (omega_max > 0) max_step = std::min(max_step, kStepTimesOmega / omega_max);

  RawSeries series;
  series.source = spec.name;
  series.axes = spec.axes;
  series.time = SampleTimes(spec);
  const Index count = series.time.size();
  series.reference.resize(count, m);
  series.state.resize(count, m);

  Dynamics dynamics(spec, m);
  Integrator integrator(dynamics, m);
  internal::RandomStream noise(spec.seed, internal::Stream::kSensorNoise);
  internal::RandomStream gusts(spec.seed, internal::Stream::kDisturbance);

  VectorXd e = CheckedVector(spec, "initial_error", spec.initial_error, m);
  VectorXd rate = CheckedVector(spec, "initial_error_rate", spec.initial_error_rate, m);
  VectorXd reference = VectorXd::Constant(m, spec.reference_offset);
  VectorXd gust = VectorXd::Zero(m);
  // Start the gust filter in its stationary distribution (no start-up transient).
  if (spec.disturbance > 0) {
    for (Index i = 0; i < m; ++i) gust(i) = spec.disturbance * gusts.Normal();
  }
  bool damping_changed = false;
  std::size_t next_step = 0;
  double t = 0;

  // e = r − x with x continuous: a reference step makes e jump by its value.
  // Steps are right-continuous (a sample at the step time sees the new r).
  const auto apply_events = [&](double now) {
    while (next_step < steps.size() && steps[next_step].time <= now) {
      const ReferenceStep& step = steps[next_step++];
      e(step.axis) += step.value;
      reference(step.axis) += step.value;
    }
    if (!damping_changed && spec.change_time <= now) {
      dynamics.set_damping(spec.damping_after);
      damping_changed = true;
    }
  };

  const auto advance = [&](double until) {
    const Index substeps =
        std::max<Index>(1, static_cast<Index>(std::ceil((until - t) / max_step)));
    const double h = (until - t) / static_cast<double>(substeps);
    // Exact discretisation of the first-order gust filter
    // dw = −β w dt + σ √(2β) dW over one step h (stationary std σ).
    const double phi = std::exp(-spec.disturbance_bandwidth * h);
    const double innovation = spec.disturbance * std::sqrt(std::max(0.0, 1.0 - phi * phi));
    for (Index s = 0; s < substeps; ++s) {
      integrator.Step(e, rate, gust, h);
      if (spec.disturbance > 0) {
        for (Index i = 0; i < m; ++i) gust(i) = phi * gust(i) + innovation * gusts.Normal();
      }
    }
    t = until;
  };

  for (Index k = 0; k < count; ++k) {
    const double target = series.time(k);
    apply_events(t);
    while (t < target) {
      // Integrate up to the next event exactly, so a step between two
      // samples happens at its own time, not at the next sample.
      double until = target;
      if (next_step < steps.size() && steps[next_step].time > t) {
        until = std::min(until, steps[next_step].time);
      }
      if (!damping_changed && spec.change_time > t) until = std::min(until, spec.change_time);
      advance(until);
      apply_events(t);
    }
    if (!e.allFinite() || !rate.allFinite()) {
      Fail(spec, "the simulated error is no longer finite at t = " + Num(target) +
                     "; shorten the duration or slow the divergence");
    }
    for (Index i = 0; i < m; ++i) {
      double measured = reference(i) - e(i);
      if (spec.sensor_noise > 0) measured += spec.sensor_noise * noise.Normal();
      if (spec.quantization > 0)
        measured = std::round(measured / spec.quantization) * spec.quantization;
      series.reference(k, i) = reference(i);
      series.state(k, i) = measured;
    }
  }
  return series;
}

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
