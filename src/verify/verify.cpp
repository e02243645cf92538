// The verifier: the verdict rule of docs/verdict.md.
//
// With the input term g_i = 2ξᵢᵀG wᵢ (G = Q·B) taken out, V̇c_i = V̇_i − g_i is
// the part of V's change the input does not explain. For a candidate level
// v, a sample i is a violation when it lies outside the claimed set (V_i > v)
// and fails V̇c_i + λV_i ≤ λv. Solving for v, sample i violates exactly when
// v < u_i with
//   u_i = min(V_i, V_i + V̇c_i/λ)   (λ > 0),
//   u_i = V_i if V̇c_i > 0 else −∞  (λ = 0),
// so the level follows from one descending scan over the V_i and u_i.
// The evidence (how many independent samples the log holds outside the
// level, and whether it shows growth that no input explains) is weighed
// separately, against the noise floor.
#include "lyapcert/verify.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "lyapcert/error.h"
#include "lyapcert/input_model.h"
#include "support/unit_rms.h"
#include "verify/statistics.h"

namespace lyapcert {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The violation budget of the level scan applies to at least this many
// independent samples (docs/verdict.md, eq. 4): isolated outliers at the very
// top of the V range pass, a sustained run of them does not.
constexpr double kScanFloorEffectiveSamples = 10;
// The reported rate is read on samples this far above the level at rest
// (V > 4v₀: errors at least twice its bound).
constexpr double kRateLevelMultiple = 4;
constexpr Eigen::Index kRateMinSamples = 10;
// V's decay over a horizon of up to 4 derivative windows, ended before V
// falls below 2v₀ (both ends clear of the noise): long enough that the
// noise of V at its ends is small against the decay between them.
constexpr double kHorizonWindows = 4;
constexpr double kHorizonFloorMultiple = 2;
// The orbit evidence of a fitted linear model (docs/verdict.md): its slowest
// mode has a damping ratio of at most 2 % and it explains at least 85 % of
// the accelerations' variance. An unmeasured coloured disturbance (gusts)
// biases the least-squares fit towards an undamped mode, but then leaves a
// large share unexplained: stable loops under gusts fit with R² 0.5–0.8, a
// loop that lost its damping with R² above 0.9 once its oscillation shows.
// Without an input V's orbit must agree with such a fit: a stable loop's
// steady response to a sine reference the log does not hold is an orbit
// too (R² 0.80 with the forcing unexplained). Only ever used where no
// contraction is shown.
constexpr double kOrbitMinRSquared = 0.85;
constexpr double kOrbitMaxDamping = 0.02;
// A free motion fitted almost exactly as undamped, on a log whose setpoint
// steps (jumps) set it free, needs no orbit from V: each step changes an
// undamped oscillation's amplitude, and one that shrinks it leaves the last
// half of the log near the origin although nothing ever decayed.
constexpr double kExactFitRSquared = 0.99;
// |Re p|/|p| of a real mode is 1: above this the slowest fitted mode is real.
constexpr double kRealModeRatio = 0.99;
// A fitted mode that would grow the error more than this over the log, on a
// log that recovers from its largest excursion, is contradicted by the log.
constexpr double kContradictedGrowth = 10;
// Growth is decisive only where the input explains less than this share of it.
constexpr double kDecisiveMaxExplained = 0.1;
// ... and where the reference moves over at most this share of the rise.
constexpr double kDecisiveMaxMoving = 0.8;
// Below this R² the fitted free motion explains almost nothing of ë: the
// error moves with something the log does not hold (a slow, large load on a
// stiff loop, trap 14), so neither its growth nor its orbit is evidence
// against contraction — unless the growth is overwhelming
// (kUnfittedDecisiveFactor in |e|). An unstable loop's own motion fits
// with R² above 0.9 once it shows (the labelled suite: 0.945–1.0).
constexpr double kUninformativeRSquared = 0.1;
constexpr double kUnfittedDecisiveFactor = 10;
// Growth counts only on an axis whose largest error reaches this many of its
// smallest sample-to-sample changes (an upper bound of its quantum) when the
// log gives it no noise floor.
constexpr double kGrowthMinQuanta = 3;

double AllowedViolations(double budget, double outside, double min_outside) {
  return budget * std::max(outside, min_outside);
}

double MedianStep(const Dataset& data) {
  std::vector<double> steps;
  for (const Segment& s : data.segments) {
    for (Eigen::Index i = s.begin + 1; i < s.end; ++i)
      steps.push_back(data.time[i] - data.time[i - 1]);
  }
  if (data.segments.empty()) {
    for (Eigen::Index i = 1; i < data.samples(); ++i)
      steps.push_back(data.time[i] - data.time[i - 1]);
  }
  if (steps.empty()) return 0;
  auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  return *mid;
}

// Samples sharing a derivative window of `window`: their estimates share
// noise.
double WindowSamples(const Dataset& data, double window) {
  const double dt = MedianStep(data);
  if (!(dt > 0) || window <= 0) return 1.0;
  return std::max(1.0, window / dt);
}

// The narrowest axis's derivative window (Dataset::axis_windows).
double NarrowestWindow(const Dataset& data) {
  const std::vector<double>& w = data.axis_windows;
  return w.empty() ? data.smoothing_window : *std::min_element(w.begin(), w.end());
}

std::vector<Segment> SegmentsOf(const Dataset& data) {
  if (!data.segments.empty()) return data.segments;
  return {Segment{0, data.samples()}};
}

// The first u_j of the descending scan at which the violations above exceed
// the budget: the claimed level; 0 when the scan never stops. `vs`: every V_i,
// descending. A max-heap yields the order lazily, so only the thresholds
// above the level are popped.
double FirstExcess(std::vector<double>& us, const std::vector<double>& vs, double budget,
                   double min_outside) {
  std::make_heap(us.begin(), us.end());
  std::size_t iv = 0;
  double violations = 0;
  while (!us.empty()) {
    std::pop_heap(us.begin(), us.end());
    const double uj = us.back();
    us.pop_back();
    while (iv < vs.size() && vs[iv] >= uj) ++iv;
    violations += 1;
    if (violations > AllowedViolations(budget, static_cast<double>(iv), min_outside)) return uj;
  }
  return 0;
}

// u_i of one sample (the header comment): the largest level it violates.
double Threshold(double V, double vdot, double lambda) {
  if (lambda > 0) return std::min(V, V + vdot / lambda);
  return vdot > 0 ? V : -kInf;
}

void CheckQ(const Dataset& data, const Eigen::MatrixXd& q) {
  const int n = data.dimension();
  if (q.rows() != n || q.cols() != n) {
    std::ostringstream msg;
    msg << "Q is " << q.rows() << "x" << q.cols() << " but the data has dimension " << n;
    throw InputError(msg.str());
  }
  if (!q.allFinite()) throw InputError("Q has a non-finite entry");
  Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (q + q.transpose()));
  if (llt.info() != Eigen::Success) throw InputError("Q is not positive definite");
}

void CheckGain(const Dataset& data, const Eigen::MatrixXd& gain) {
  const int n = data.dimension();
  if (gain.size() > 0 || gain.cols() > 0) {
    if (gain.rows() != n || gain.cols() != data.input.cols()) {
      std::ostringstream msg;
      msg << "the input gain is " << gain.rows() << "x" << gain.cols() << " but the data has "
          << "dimension " << n << " and " << data.input.cols() << " input columns";
      throw InputError(msg.str());
    }
    if (!gain.allFinite()) throw InputError("the input gain has a non-finite entry");
  }  // no gain with inputs present: the input is ignored (B = 0)
}

// Q in unit-RMS coordinates of the data: Q̃ = S Q S.
double ScaledCondition(const Dataset& data, const Eigen::MatrixXd& q) {
  const Eigen::VectorXd scale = internal::UnitRmsScale(data.xi);
  const Eigen::MatrixXd qs = scale.asDiagonal() * q * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (qs + qs.transpose()));
  const double lo = eig.eigenvalues().minCoeff();
  return lo > 0 ? eig.eigenvalues().maxCoeff() / lo : kInf;
}

// Rows per block of the per-sample products: ξQ and Bw of one block (a few
// hundred kB), never N x n (docs/performance.md, "Memory at scale").
constexpr Eigen::Index kBlockRows = 4096;

// InputRates' condition: a gain for every input column.
bool HasGain(const Dataset& data, const Eigen::MatrixXd& gain) {
  return gain.cols() > 0 && gain.cols() == data.input.cols();
}

// N x 2: V and V̇c = V̇ − 2ξᵀGw (what the input does not explain), G = Q·gain
// (gain: n x p, empty without input), formed a block of rows at a time. V̇
// itself is not kept: InputPart gives V̇ − V̇c where it is needed.
Eigen::MatrixXd EvaluateRates(const Dataset& data, const Eigen::MatrixXd& q,
                              const Eigen::MatrixXd& gain) {
  const Eigen::Index n = data.samples();
  Eigen::MatrixXd out(n, 2);
  if (data.xi.cols() == 0) return out.setZero();
  const bool input = HasGain(data, gain);
  Eigen::MatrixXd xq, bw;
  for (Eigen::Index begin = 0; begin < n; begin += kBlockRows) {
    const Eigen::Index rows = std::min(kBlockRows, n - begin);
    xq.noalias() = data.xi.middleRows(begin, rows) * q;  // Q symmetric
    auto v = out.col(0).segment(begin, rows);
    auto vc = out.col(1).segment(begin, rows);
    // Column by column: contiguous and vectorised.
    v = xq.col(0).cwiseProduct(data.xi.col(0).segment(begin, rows));
    vc = xq.col(0).cwiseProduct(data.xi_dot.col(0).segment(begin, rows));
    for (Eigen::Index j = 1; j < xq.cols(); ++j) {
      v.array() += xq.col(j).array() * data.xi.col(j).segment(begin, rows).array();
      vc.array() += xq.col(j).array() * data.xi_dot.col(j).segment(begin, rows).array();
    }
    vc *= 2.0;
    // g = 2 ξᵀ Q B w = 2 (ξQ)·(B w), row by row.
    if (input) {
      bw.noalias() = data.input.middleRows(begin, rows) * gain.transpose();
      vc -= 2.0 * xq.cwiseProduct(bw).rowwise().sum();
    }
  }
  return out;
}

// g_i = 2 ξᵢᵀ Q B wᵢ = V̇_i − V̇c_i, the input's share of V's change at one
// sample (0 without input).
double InputPart(const Dataset& data, const Eigen::MatrixXd& q, const Eigen::MatrixXd& gain,
                 Eigen::Index i) {
  if (!HasGain(data, gain)) return 0.0;
  double g = 0;  // loops, not row products: no allocation per sample
  for (Eigen::Index j = 0; j < q.cols(); ++j) {
    double xq = 0, bw = 0;
    for (Eigen::Index k = 0; k < q.rows(); ++k) xq += data.xi(i, k) * q(k, j);
    for (Eigen::Index l = 0; l < gain.cols(); ++l) bw += data.input(i, l) * gain(j, l);
    g += xq * bw;
  }
  return 2.0 * g;
}

// What does not depend on λ: computed once per (data, Q, G).
struct Evaluated {
  Eigen::MatrixXd q;
  Eigen::MatrixXd vd;            // N x 2: V, V̇c
  Eigen::MatrixXd gain;          // B, n x p (empty without input)
  std::vector<double> v_sorted;  // V, descending
  Eigen::MatrixXd q_inv;
  Eigen::VectorXd max_abs_error;  // per axis
  double condition = 0;
  double window_samples = 1;       // samples per derivative window (the widest axis's)
  double rate_window_samples = 1;  // ... of the narrowest axis (the rate's averages)
  double tau = 1;                  // integrated autocorrelation time of V̇c/V
  double v_sigma = 0;              // V of the 1σ noise ellipse (binding axis)
  double noise_level = 0;          // floor_sigmas² · v_sigma
  double clean_level = 0;          // clean_sigmas² · v_sigma
  // The largest level whose ellipse stays within max_bound_ratio of the
  // largest error on every axis that left its noise floor (RaiseLevel's cap).
  double level_cap = 0;
  GrowthEvidence growth;
  std::vector<bool> axis_orbit;  // per axis: its own block's orbit does not shrink
  AutonomousFit autonomous;      // the best linear model of ξ̇ − Bw
  bool has_input = false;        // an input column with a non-zero gain
  // ScanLevel's thresholds, kept between the rate search's ≈ 15 scans: a
  // fresh N-sized buffer each time costs more in page faults than the scan.
  mutable std::vector<double> scan_thresholds;
};

double NoiseStd(const Dataset& data, int k) {
  return data.noise_std.size() > k ? data.noise_std[k] : 0.0;
}

// Largest |e_k| over the noise floor of axis k (∞ for a noise-free axis that moved).
double SignalToNoise(const Dataset& data, const Evaluated& ev, int k) {
  const double noise = NoiseStd(data, k);
  const double max_abs = ev.max_abs_error[k];
  return noise > 0 ? max_abs / noise : (max_abs > 0 ? kInf : 0.0);
}

// V of the 1σ noise ellipse of the form with inverse `q_inv`: the ellipse
// {V ≤ v} reaches sqrt(v (Q⁻¹)_kk) on axis k, so it holds σ_k on every axis
// once v ≥ max_k σ_k² / (Q⁻¹)_kk.
double NoiseEllipseLevel(const Dataset& data, const Eigen::MatrixXd& q_inv) {
  double level = 0;
  for (int k = 0; k < data.axis_count(); ++k) {
    const double sigma = NoiseStd(data, k);
    if (q_inv(k, k) > 0) level = std::max(level, sigma * sigma / q_inv(k, k));
  }
  return level;
}

bool Quiet(const Dataset& data, const Evaluated& ev, int k, const VerifyOptions& options) {
  return SignalToNoise(data, ev, k) < options.min_signal_to_noise;
}

// Cumulative time, sample by sample, during which the reference moves or
// moved within one derivative window before: a reference-motion input (an
// axis' ".rate" or ".accel" column) above 10⁻³ of its largest magnitude in
// the log. The window because the error answers a move with a lag: after an
// acceleration-limited move ends, a 1 Hz hold's error still rises for tens of
// seconds. Empty without such inputs. It does not depend on Q: the verifier's
// context holds it, and a rise's share is a difference of two entries.
Eigen::VectorXd ReferenceMovingTime(const Dataset& data) {
  std::vector<std::pair<Eigen::Index, double>> motion;  // column, threshold
  for (Eigen::Index j = 0; j < data.input.cols(); ++j) {
    const std::string& name = data.input_names[static_cast<std::size_t>(j)];
    const bool reference_motion = std::any_of(
        data.axes.begin(), data.axes.end(),
        [&](const std::string& a) { return name == a + ".rate" || name == a + ".accel"; });
    if (reference_motion) motion.emplace_back(j, 1e-3 * data.input.col(j).cwiseAbs().maxCoeff());
  }
  const Eigen::Index n = data.samples();
  if (motion.empty() || n == 0) return {};
  const double lag = data.smoothing_window;
  Eigen::VectorXd moving(n);
  moving[0] = 0;
  double last_motion = -kInf;
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool moves = std::any_of(motion.begin(), motion.end(), [&](const auto& c) {
      return std::abs(data.input(i, c.first)) > c.second;
    });
    if (moves) last_motion = data.time[i];
    if (i == 0) continue;
    const double dt = data.time[i] - data.time[i - 1];
    moving[i] = moving[i - 1] + (data.time[i] - last_motion <= lag ? dt : 0.0);
  }
  return moving;
}

// Share of the time in [first, last] during which the reference moved
// (`moving_time`: ReferenceMovingTime, empty: never).
double ReferenceMovingShare(const Eigen::VectorXd& moving_time, const Dataset& data,
                            Eigen::Index first, Eigen::Index last) {
  if (moving_time.size() == 0 || last <= first) return 0.0;
  return (moving_time[last] - moving_time[first]) / (data.time[last] - data.time[first]);
}

// Growth into the largest V, and whether the log recovers (docs/verdict.md,
// "evidence against contraction"). v: the N values of one quadratic form V;
// input_part(i): V̇ − V̇c at sample i, the input's share of its change
// (computed where needed: no N x 3 matrix per axis); v_sigma: its V of the
// 1σ noise ellipse.
template <typename InputPart>
GrowthEvidence FindGrowth(const Dataset& data, const double* v, const InputPart& input_part,
                          double v_sigma, const Eigen::VectorXd& moving_time,
                          const VerifyOptions& options, int since_rest_axis = -1) {
  GrowthEvidence g;
  const Eigen::Index n = data.samples();
  if (n == 0) return g;
  Eigen::Index peak = 0;
  for (Eigen::Index i = 1; i < n; ++i) {
    if (v[i] > v[peak]) peak = i;
  }
  const double top = v[peak];
  g.peak_time = data.time[peak];
  Segment seg{0, n};
  for (const Segment& s : SegmentsOf(data)) {
    if (peak >= s.begin && peak < s.end) seg = s;
  }
  // Growth of the envelope: the peak against the largest V of the first half
  // of the log before it. A stationary process (noise, gusts, a periodic
  // forced response) returns to peaks like its global one; growth does not.
  const double mid_time = 0.5 * (data.time[seg.begin] + data.time[peak]);
  Eigen::Index mid = seg.begin;
  double earlier = 0;
  for (Eigen::Index i = seg.begin; i <= peak && data.time[i] <= mid_time; ++i) {
    earlier = std::max(earlier, v[i]);
    mid = i;
  }
  // since_rest_axis (≥ 0, that axis' error): when the final excursion left
  // the noise (the last sample within the clean level before the peak) before
  // that midpoint, the peak is set against what came before it instead: a
  // descent that began early in the log has carried half its loss into the
  // first half, but nothing before it came near (a stationary process's
  // earlier excursions would). Only while the error still grows: at the peak
  // |e| is at least √2 × its largest over the excursion's first half (a
  // constant-rate descent: 2 ×), so that a log that rose from rest onto a
  // steady orbit (a forced sine from errors alone: 1 ×) is not read as growth.
  if (since_rest_axis >= 0) {
    const double rest_level = options.clean_sigmas * options.clean_sigmas * v_sigma;
    Eigen::Index rest = peak;
    while (rest > seg.begin && v[rest] > rest_level) --rest;
    const auto error = [&](Eigen::Index i) { return std::abs(data.xi(i, since_rest_axis)); };
    double first_half = 0;
    const double excursion_mid = 0.5 * (data.time[rest] + data.time[peak]);
    for (Eigen::Index i = rest; i <= peak && data.time[i] <= excursion_mid; ++i)
      first_half = std::max(first_half, error(i));
    if (rest < mid && v[rest] <= rest_level && error(peak) >= std::sqrt(2.0) * first_half) {
      earlier = 0;
      for (Eigen::Index i = seg.begin; i <= rest; ++i) earlier = std::max(earlier, v[i]);
      mid = rest;
    }
  }
  g.start_time = data.time[mid];
  // A floor that is never zero: a log that sat exactly at the setpoint has V = 0.
  const double floor_v = std::max(v_sigma, 1e-300 + 1e-12 * top);
  const double base = std::max(earlier, floor_v);
  const double total = std::log(std::max(top, base) / base);
  // The final rise: from the last sample at or below the base to the peak,
  // every sample lies above the base (so above the noise floor). Of ln V's
  // growth along it the input explains ∫ g/V dt, g = 2ξᵀGw = V̇ − V̇c.
  // Integrating from the first half's end instead would let an earlier
  // move's deceleration, or the noise of g/V near the floor, cancel this
  // rise's share.
  Eigen::Index rise = peak;
  while (rise > mid && v[rise - 1] > base) --rise;
  // A jump is no growth: e jumps there with the reference, the input
  // estimated on either side of it explains none of that, and the one-sided
  // fits within half a derivative window of it read ė noisily. The rise of
  // ln V there (`jumped`) is left out (a window ending soon after a setpoint
  // step of a slow loop read the step as growth never recovered from); the
  // growth between jumps, and peaks that return larger after them, count.
  double explained = 0;
  double jumped = 0;
  const double near = 0.5 * data.smoothing_window;
  auto next_jump = data.jump_starts.begin();
  for (Eigen::Index i = std::max(rise, seg.begin + 1); i <= peak; ++i) {
    const double dt = data.time[i] - data.time[i - 1];
    explained +=
        0.5 * dt *
        (input_part(i) / std::max(v[i], floor_v) + input_part(i - 1) / std::max(v[i - 1], floor_v));
    while (next_jump != data.jump_starts.end() && data.time[*next_jump] < data.time[i] - near)
      ++next_jump;
    if (next_jump != data.jump_starts.end() && data.time[*next_jump] <= data.time[i] + near)
      jumped += std::max(0.0, std::log(std::max(v[i], floor_v) / std::max(v[i - 1], floor_v)));
  }
  const double unexplained = std::max(0.0, total - std::max(0.0, explained) - jumped);
  g.factor = std::exp(0.5 * unexplained);
  g.explained = total > 0 ? std::clamp(explained / total, 0.0, 1.0) : 0.0;
  // Recovered: V later falls to top/κ² (the error quartered).
  for (Eigen::Index i = peak + 1; i < n && !g.recovered; ++i) {
    g.recovered = v[i] <= top / (options.growth_factor * options.growth_factor);
  }
  const double clean_level = options.clean_sigmas * options.clean_sigmas * v_sigma;
  const bool visible = top > 0 && top >= clean_level;
  // Decisive only while the inputs rest (they explain under a tenth of the
  // growth): growth during a move whose onset the derivative windows blur is
  // judged by the level rule and the orbit evidence instead. The explained
  // share is read under one Q, instantaneously (g = 2ξᵀQBw), and misses the
  // input's lagged path (r̈ pushes ė, ė then grows e): under a Q weighted on
  // e, an acceleration-limited climb's error read as 5.6× growth with under
  // a tenth explained. So the reference must also rest over most of the rise.
  g.decisive = visible && !g.recovered && unexplained >= std::log(options.growth_factor) &&
               g.explained < kDecisiveMaxExplained &&
               ReferenceMovingShare(moving_time, data, std::max(rise, seg.begin), peak) <=
                   kDecisiveMaxMoving;
  // The last half of the log (by time) never came near the origin.
  const double half_time = 0.5 * (data.time[0] + data.time[n - 1]);
  double low_late = kInf;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (data.time[i] >= half_time) low_late = std::min(low_late, v[i]);
  }
  g.orbit = visible && low_late >= top / (options.growth_factor * options.growth_factor);
  return g;
}

using Context = Verifier::Context;

// The part of V on one axis: ξ_k = (e_k, ė_k) under the 2 x 2 block of Q, so
// an unstable axis shows its own growth however little V weighs it (trap 6).
GrowthEvidence AxisGrowth(const Dataset& data, const Eigen::MatrixXd& q, const Context& ctx, int k,
                          const VerifyOptions& options, bool since_rest = false) {
  const Eigen::MatrixXd& gain = ctx.gain;
  const int m = data.axis_count();
  const Eigen::Index n = data.samples();
  const std::array<Eigen::Index, 2> idx = {k, m + k};
  Eigen::Matrix2d qk;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) qk(a, b) = q(idx[a], idx[b]);
  const bool input = HasGain(data, gain);
  Eigen::MatrixXd gk(2, input ? gain.cols() : 0);  // the axis' rows of B
  if (input) {
    gk.row(0) = gain.row(idx[0]);
    gk.row(1) = gain.row(idx[1]);
  }
  const auto state = [&](Eigen::Index i) {
    return Eigen::Vector2d(data.xi(i, idx[0]), data.xi(i, idx[1]));
  };
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d x = state(i);
    v[i] = x.dot(qk * x);
  }
  const auto input_part = [&](Eigen::Index i) {
    const Eigen::Vector2d qx = qk * state(i);
    const Eigen::Vector2d xd(data.xi_dot(i, idx[0]), data.xi_dot(i, idx[1]));
    const double vdot = 2 * qx.dot(xd);
    double vc = vdot;
    if (input) vc -= 2 * qx.dot(gk * data.input.row(i).transpose());
    return vdot - vc;
  };
  const double inv00 = qk(1, 1) / qk.determinant();
  const double sigma = NoiseStd(data, k);
  return FindGrowth(data, v.data(), input_part, inv00 > 0 ? sigma * sigma / inv00 : 0.0,
                    ctx.reference_moving_time, options, since_rest ? k : -1);
}

// The data's own quadratic form: each component of ξ in units of its RMS
// over the log, Q₁ = diag(1/rms_j²). It does not depend on any learned Q.
Eigen::MatrixXd UnitRmsForm(const Dataset& data) {
  const Eigen::Index n = data.dimension();
  const double samples = static_cast<double>(std::max<Eigen::Index>(1, data.samples()));
  Eigen::VectorXd w(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    const double ms = data.xi.col(j).squaredNorm() / samples;
    w[j] = ms > 0 ? 1.0 / ms : 1.0;
  }
  return w.asDiagonal();
}

// FindGrowth in the form V = ξᵀqξ (q n x n), its noise ellipse as Evaluate's.
GrowthEvidence FormGrowth(const Dataset& data, const Eigen::MatrixXd& q, const Context& ctx,
                          const VerifyOptions& options) {
  const Eigen::Index n = data.samples();
  Eigen::VectorXd v(n);
  for (Eigen::Index i = 0; i < n; ++i) v[i] = data.xi.row(i).dot(data.xi.row(i) * q);
  const auto input_part = [&](Eigen::Index i) { return InputPart(data, q, ctx.gain, i); };
  return FindGrowth(data, v.data(), input_part, NoiseEllipseLevel(data, q.inverse()),
                    ctx.reference_moving_time, options);
}

Context MakeContext(const Dataset& data, const Eigen::MatrixXd& gain) {
  CheckGain(data, gain);
  Context ctx;
  ctx.gain = gain;
  ctx.autonomous = IdentifyAutonomous(data, gain);
  ctx.has_input = gain.cols() > 0 && gain.cwiseAbs().maxCoeff() > 0;
  ctx.window_samples = WindowSamples(data, data.smoothing_window);
  ctx.rate_window_samples = WindowSamples(data, NarrowestWindow(data));
  ctx.unit_rms = UnitRmsForm(data);
  ctx.reference_moving_time = ReferenceMovingTime(data);
  const int m = data.axis_count();
  ctx.max_abs_error = Eigen::VectorXd::Zero(m);
  ctx.leaves_quanta.assign(static_cast<std::size_t>(m), 0);
  if (data.samples() > 0) {
    for (int k = 0; k < m; ++k) {
      ctx.max_abs_error[k] = data.xi.col(k).cwiseAbs().maxCoeff();
      double smallest_change = kInf;
      for (Eigen::Index i = 1; i < data.samples(); ++i) {
        const double d = std::abs(data.xi(i, k) - data.xi(i - 1, k));
        if (d > 0) smallest_change = std::min(smallest_change, d);
      }
      // With a noise floor, Quiet's 8σ asks this already (q/√12 of a known
      // grid); without one the log repeats exact values, so is on a grid no
      // finer than its smallest change.
      ctx.leaves_quanta[static_cast<std::size_t>(k)] =
          NoiseStd(data, k) > 0 || ctx.max_abs_error[k] >= kGrowthMinQuanta * smallest_change;
    }
  }
  return ctx;
}

// Correlation of the normalised decrease along each segment, in samples
// (its N-sized runs are freed on return).
double DecreaseCorrelation(const Dataset& data, const Evaluated& ev) {
  std::vector<std::vector<double>> runs;
  for (const Segment& s : SegmentsOf(data)) {
    std::vector<double> r;
    r.reserve(static_cast<std::size_t>(s.end - s.begin));
    for (Eigen::Index i = s.begin; i < s.end; ++i)
      r.push_back(ev.vd(i, 1) / std::max(ev.vd(i, 0), std::max(ev.noise_level, 1e-300)));
    runs.push_back(std::move(r));
  }
  const auto lag_cap = static_cast<std::size_t>(std::ceil(4 * ev.window_samples)) + 10;
  return std::min(IntegratedAutocorrelationTime(runs, lag_cap), ev.window_samples);
}

Evaluated Evaluate(const Dataset& data, const Eigen::MatrixXd& q_in, const Context& ctx,
                   const VerifyOptions& options) {
  CheckQ(data, q_in);
  Evaluated ev;
  ev.q = 0.5 * (q_in + q_in.transpose());
  ev.vd = EvaluateRates(data, ev.q, ctx.gain);
  ev.q_inv = ev.q.llt().solve(Eigen::MatrixXd::Identity(ev.q.rows(), ev.q.cols()));
  const int m = data.axis_count();
  ev.max_abs_error = ctx.max_abs_error;
  ev.condition = ScaledCondition(data, ev.q);
  ev.window_samples = ctx.window_samples;
  ev.rate_window_samples = ctx.rate_window_samples;
  ev.v_sigma = NoiseEllipseLevel(data, ev.q_inv);
  ev.noise_level = options.floor_sigmas * options.floor_sigmas * ev.v_sigma;
  ev.clean_level = options.clean_sigmas * options.clean_sigmas * ev.v_sigma;
  ev.tau = DecreaseCorrelation(data, ev);
  ev.level_cap = kInf;
  for (int k = 0; k < m; ++k) {
    if (Quiet(data, ev, k, options) || !(ev.q_inv(k, k) > 0)) continue;
    const double reach = options.max_bound_ratio * ev.max_abs_error[k];
    ev.level_cap = std::min(ev.level_cap, reach * reach / ev.q_inv(k, k));
  }
  ev.autonomous = ctx.autonomous;
  ev.has_input = ctx.has_input;
  const bool uninformative = ev.autonomous.r_squared < kUninformativeRSquared;
  const auto gate = [&](GrowthEvidence g) {
    if (uninformative) {
      g.decisive = g.decisive && g.factor >= kUnfittedDecisiveFactor;
      g.orbit = false;
    }
    return g;
  };
  ev.gain = ctx.gain;
  const auto input_part = [&](Eigen::Index i) { return InputPart(data, ev.q, ev.gain, i); };
  // Decisive growth must show in the data's own metric as well: growth that
  // one Q's shape makes of a window ending on a gust is no evidence, and a
  // different but equally good Q would not see it (docs/verdict.md).
  const Eigen::MatrixXd& unit_rms = ctx.unit_rms;
  ev.growth = gate(FindGrowth(data, ev.vd.col(0).data(), input_part, ev.v_sigma,
                              ctx.reference_moving_time, options));
  if (ev.growth.decisive && !gate(FormGrowth(data, unit_rms, ctx, options)).decisive) {
    ev.growth.decisive = false;
  }
  // Growth is evidence only where the error leaves its few quanta: a cruise
  // on one 25 ft level that steps to the next grows without bound from an
  // exact zero (a log's smallest change bounds its unknown quantum).
  if (std::none_of(ctx.leaves_quanta.begin(), ctx.leaves_quanta.end(),
                   [](char leaves) { return leaves != 0; })) {
    ev.growth.decisive = false;
  }
  for (int k = 0; k < m; ++k) {
    GrowthEvidence axis = gate(AxisGrowth(data, ev.q, ctx, k, options));
    if (axis.decisive && (!ctx.leaves_quanta[static_cast<std::size_t>(k)] ||
                          !gate(AxisGrowth(data, unit_rms, ctx, k, options)).decisive)) {
      axis.decisive = false;
    }
    ev.axis_orbit.push_back(axis.orbit);
    if (axis.decisive && !ev.growth.decisive && !Quiet(data, ev, k, options)) {
      ev.growth = axis;
      ev.growth.axis = data.axes[static_cast<std::size_t>(k)];
    }
  }
  // Overwhelming growth needs no Q to show it: an axis whose error, in the
  // data's own metric, grows tenfold (unexplained, never recovered) is not
  // contracting whatever V says. A learned Q can hide such growth: along a
  // descent at a constant rate (a loss of altitude at a constant setpoint)
  // a Q with a large cross term makes V fall while |e| grows without bound.
  for (int k = 0; k < m && !ev.growth.decisive; ++k) {
    if (Quiet(data, ev, k, options) || !ctx.leaves_quanta[static_cast<std::size_t>(k)]) continue;
    GrowthEvidence own = AxisGrowth(data, unit_rms, ctx, k, options, /*since_rest=*/true);
    if (own.decisive && own.factor >= kUnfittedDecisiveFactor) {
      ev.growth = own;
      ev.growth.axis = data.axes[static_cast<std::size_t>(k)];
    }
  }
  // Last: the sort's buffers are not held while the growth is sought.
  ev.v_sorted = SortedDescending(ev.vd.col(0).data(), static_cast<std::size_t>(ev.vd.rows()));
  return ev;
}

struct LevelScan {
  double level = 0;
  Eigen::Index outside = 0;
  Eigen::Index violations = 0;
  double effective = 0;             // independent samples outside
  double effective_violations = 0;  // independent violations outside
  Eigen::Index clean = 0;
};

// Weight of one sample outside the level: a clean sample counts once, a
// noisy one shares its window's noise with its neighbours.
double Weight(const Evaluated& ev, double v) { return v >= ev.clean_level ? 1.0 : 1.0 / ev.tau; }

// The binomial trials and failures of the effective counts: whole
// independent samples, a partial violation counted as one.
std::pair<long, long> Trials(double effective, double effective_violations) {
  const auto trials = static_cast<long>(std::floor(effective + 1e-9));
  const auto failures = std::min(trials, static_cast<long>(std::ceil(effective_violations - 1e-9)));
  return {trials, failures};
}

double UpperViolationBound(const LevelScan& scan, double confidence) {
  const auto [trials, failures] = Trials(scan.effective, scan.effective_violations);
  return ClopperPearsonUpper(failures, trials, confidence);
}

// Whether the evidence supports a certificate: the 95 % violation bound is
// within the certifying limit (one rule for the scan and the verdict).
bool EvidenceSupports(double effective, double effective_violations, const VerifyOptions& options) {
  const auto [trials, failures] = Trials(effective, effective_violations);
  return ClopperPearsonUpperAtMost(failures, trials, options.confidence,
                                   options.max_violation_bound);
}

// The scan's level is the smallest set outside which the violations stay
// within the budget; when the evidence outside it is too thin for the
// certifying bound, a larger set may still carry it: a claim of less, on the
// samples above. Raising the level to a violation's threshold u_i leaves
// that sample inside (or satisfied), so the candidates are the violations'
// u_i, ascending, up to the level cap (docs/verdict.md, "the level the
// evidence supports"). `scan` is replaced by the first candidate whose
// bound passes; otherwise it is left as it was.
void RaiseLevel(const Evaluated& ev, double lambda, const VerifyOptions& options, LevelScan* scan) {
  // Raising only removes samples: hopeless when even none violating among
  // all of them would not pass, or when no level above is a bound.
  if (!(scan->level < ev.level_cap) || !EvidenceSupports(scan->effective, 0, options)) return;
  struct Outside {
    double v, u, w;
  };
  std::vector<Outside> outside;
  outside.reserve(static_cast<std::size_t>(scan->outside));
  for (Eigen::Index i = 0; i < ev.vd.rows(); ++i) {
    const double v = ev.vd(i, 0);
    if (v > scan->level) outside.push_back({v, Threshold(v, ev.vd(i, 1), lambda), Weight(ev, v)});
  }
  std::vector<Outside> violating;
  for (const Outside& o : outside) {
    if (o.u > scan->level) violating.push_back(o);
  }
  const auto by_v = [](const Outside& a, const Outside& b) { return a.v < b.v; };
  const auto by_u = [](const Outside& a, const Outside& b) { return a.u < b.u; };
  std::sort(outside.begin(), outside.end(), by_v);
  std::sort(violating.begin(), violating.end(), by_u);
  LevelScan raised = *scan;
  std::size_t iv = 0, iu = 0;
  long last_trials = -1, last_failures = -1;
  while (iu < violating.size()) {
    const double level = violating[iu].u;
    if (level > ev.level_cap) return;
    // Samples at or below the new level leave the count; so do violations
    // whose threshold it reaches.
    for (; iv < outside.size() && outside[iv].v <= level; ++iv) {
      --raised.outside;
      raised.effective -= outside[iv].w;
      if (outside[iv].v >= ev.clean_level) --raised.clean;
    }
    for (; iu < violating.size() && violating[iu].u <= level; ++iu) {
      --raised.violations;
      raised.effective_violations -= violating[iu].w;
    }
    raised.level = level;
    const auto [trials, failures] = Trials(raised.effective, raised.effective_violations);
    if (trials == last_trials && failures == last_failures) continue;  // the same bound
    last_trials = trials;
    last_failures = failures;
    // The upper bound is at least the observed share: no CDF needed above it.
    if (static_cast<double>(failures) > options.max_violation_bound * static_cast<double>(trials)) {
      continue;
    }
    if (EvidenceSupports(raised.effective, raised.effective_violations, options)) {
      *scan = raised;
      return;
    }
  }
}

LevelScan ScanLevel(const Evaluated& ev, double lambda, const VerifyOptions& options) {
  const Eigen::Index n = ev.vd.rows();
  std::vector<double>& us = ev.scan_thresholds;
  us.clear();
  us.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = Threshold(ev.vd(i, 0), ev.vd(i, 1), lambda);
    if (u > ev.noise_level) us.push_back(u);  // the floor is never discounted below
  }
  const double min_outside = kScanFloorEffectiveSamples * ev.tau;
  LevelScan scan;
  scan.level =
      std::max(ev.noise_level, FirstExcess(us, ev.v_sorted, options.violation_budget, min_outside));
  for (Eigen::Index i = 0; i < n; ++i) {
    const double v = ev.vd(i, 0);
    if (!(v > scan.level)) continue;
    ++scan.outside;
    const double w = Weight(ev, v);
    scan.effective += w;
    if (v >= ev.clean_level) ++scan.clean;
    if (Threshold(v, ev.vd(i, 1), lambda) > scan.level) {
      ++scan.violations;
      scan.effective_violations += w;
    }
  }
  if (!EvidenceSupports(scan.effective, scan.effective_violations, options)) {
    RaiseLevel(ev, lambda, options, &scan);
  }
  return scan;
}

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// The decrease c_i = V̇c_i + λV_i's largest value and quantiles (the report's).
void DescribeDecrease(const Evaluated& ev, double lambda, Verification* out) {
  const Eigen::Index n = ev.vd.rows();
  std::vector<double> cs(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    cs[static_cast<std::size_t>(i)] = ev.vd(i, 1) + lambda * ev.vd(i, 0);
  }
  out->epsilon_max = *std::max_element(cs.begin(), cs.end());
  out->epsilon_q50 = Quantile(cs, 0.50);
  out->epsilon_q90 = Quantile(cs, 0.90);
  out->epsilon_q99 = Quantile(cs, 0.99);
}

// The claimed level and the violation accounting outside it.
void RecordScan(const LevelScan& scan, double lambda, double confidence, Verification* out) {
  out->level = scan.level;
  out->epsilon = lambda * scan.level;
  out->samples_outside = scan.outside;
  out->violations = scan.violations;
  out->violation_rate =
      scan.outside > 0 ? static_cast<double>(scan.violations) / static_cast<double>(scan.outside)
                       : 0.0;
  out->effective_samples = scan.effective;
  out->effective_violations = scan.effective_violations;
  out->clean_samples = scan.clean;
  out->violation_rate_upper = UpperViolationBound(scan, confidence);
}

// The worst violations, and the share of V's growth the input explains.
void DescribeViolations(const Dataset& data, const Evaluated& ev, double lambda,
                        const VerifyOptions& options, Verification* out) {
  const double level = out->level;
  std::vector<Eigen::Index> idx;
  double growth = 0, unexplained = 0;
  for (Eigen::Index i = 0; i < ev.vd.rows(); ++i) {
    if (!(ev.vd(i, 0) > level)) continue;
    if (Threshold(ev.vd(i, 0), ev.vd(i, 1), lambda) > level) idx.push_back(i);
    const double vdot = ev.vd(i, 1) + InputPart(data, ev.q, ev.gain, i);
    growth += std::max(0.0, vdot);
    unexplained += std::max(0.0, std::min(vdot, ev.vd(i, 1)));
  }
  out->input_explained_share = growth > 0 ? std::clamp(1 - unexplained / growth, 0.0, 1.0) : 0.0;
  const auto excess = [&](Eigen::Index i) {
    return ev.vd(i, 1) + lambda * ev.vd(i, 0) - out->epsilon;
  };
  const auto k =
      std::min<std::size_t>(idx.size(), static_cast<std::size_t>(std::max(0, options.worst_count)));
  std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(k), idx.end(),
                    [&](Eigen::Index a, Eigen::Index b) { return excess(a) > excess(b); });
  for (std::size_t j = 0; j < k; ++j) {
    const Eigen::Index i = idx[j];
    out->worst.push_back({i, data.time[i], ev.vd(i, 0), excess(i)});
  }
}

// Axes whose bound is not shown, and axes that never left the noise floor.
struct AxisSplit {
  std::vector<std::string> failing, quiet;
};

// Per axis: ultimate bound |e_k| ≤ sqrt(level · (Q⁻¹)_kk) against the largest error.
AxisSplit JudgeAxes(const Dataset& data, const Evaluated& ev, const VerifyOptions& options,
                    Verification* out) {
  AxisSplit split;
  for (int k = 0; k < data.axis_count(); ++k) {
    AxisEvidence axis;
    axis.name = data.axes[static_cast<std::size_t>(k)];
    axis.ultimate_bound = std::sqrt(std::max(0.0, out->level) * ev.q_inv(k, k));
    axis.max_abs_error = ev.max_abs_error[k];
    axis.bound_ratio = axis.max_abs_error > 0 ? axis.ultimate_bound / axis.max_abs_error : kInf;
    axis.noise_std = NoiseStd(data, k);
    axis.signal_to_noise = SignalToNoise(data, ev, k);
    if (axis.signal_to_noise < options.min_signal_to_noise) {
      axis.verdict = Verdict::kInconclusive;
      split.quiet.push_back(axis.name);
    } else if (axis.bound_ratio <= options.max_bound_ratio) {
      axis.verdict = Verdict::kCertified;
    } else {
      axis.verdict = Verdict::kInconclusive;
      split.failing.push_back(axis.name);
    }
    out->axes.push_back(axis);
  }
  return split;
}

// Growth no input explains, that the log never recovers from: not certified.
void DecideGrowth(const GrowthEvidence& g, const VerifyOptions& options, Verification* out,
                  std::ostringstream& reason) {
  out->verdict = Verdict::kNotCertified;
  for (AxisEvidence& axis : out->axes) {
    if (axis.name == g.axis || (g.axis.empty() && axis.bound_ratio > options.max_bound_ratio))
      axis.verdict = Verdict::kNotCertified;
  }
  reason << "growth no input explains" << (g.axis.empty() ? "" : " on " + g.axis)
         << ": the error grew " << g.factor << "x from t = " << g.start_time
         << " to its largest value at t = " << g.peak_time << " and the log never recovers";
}

// A log with setpoint steps whose free motion fits almost exactly as
// undamped (kExactFitRSquared): orbit evidence without V's orbit.
bool ExactUndampedFit(const Dataset& data, const AutonomousFit& fit) {
  return data.jumps > 0 && fit.r_squared >= kExactFitRSquared &&
         fit.damping_ratio >= -kOrbitMaxDamping;
}

// Under an input V's orbit holds the forced response, so only the free
// motion's damping (a linear fit of ξ̇ − Bw) is evidence. Without one, a
// stable loop's forced response to an unmeasured periodic reference also
// keeps V up: V's orbit (whole or on a failing axis) counts only if the
// fit does not contradict it.
bool OrbitEvidence(const Dataset& data, const Evaluated& ev, const VerifyOptions& options,
                   const Verification& out) {
  const AutonomousFit& fit = ev.autonomous;
  const bool undamped_fit =
      fit.r_squared >= kOrbitMinRSquared && fit.damping_ratio >= -kOrbitMaxDamping;
  // Under an input the fit is of ξ̇ − Bw with B fitted beside A, and while
  // the reference accelerates the two trade off: a stable 1 Hz hold's window
  // holding a climb's start fits a real growing mode (Re/|p| = 1, R²
  // 0.89–0.998). Only an oscillatory mode is orbit evidence there; a real
  // divergence shows as growth once the reference rests.
  // And gusts pushing a short window about can fit a fast-growing mode (a
  // 12 s window of a stable 2-axis loop: Re p/|p| 0.35, R² 0.90, an error
  // 10⁴× its start by the window's end) that the log, recovering from its
  // largest excursion, contradicts.
  if (ev.has_input) {
    const double span = data.samples() > 1 ? data.time[data.samples() - 1] - data.time[0] : 0;
    const bool contradicted = ev.growth.recovered && fit.spectral_abscissa > 0 &&
                              fit.spectral_abscissa * span > std::log(kContradictedGrowth);
    return undamped_fit && fit.damping_ratio < kRealModeRatio && !contradicted;
  }
  if (!undamped_fit) return false;
  if (ev.growth.orbit || ExactUndampedFit(data, fit)) return true;
  for (int k = 0; k < data.axis_count(); ++k) {
    const AxisEvidence& axis = out.axes[static_cast<std::size_t>(k)];
    if (axis.verdict == Verdict::kInconclusive && !Quiet(data, ev, k, options) &&
        ev.axis_orbit[static_cast<std::size_t>(k)])
      return true;
  }
  return false;
}

// No contraction shown on `failing`: not certified on orbit evidence, else
// inconclusive with what would settle it.
void DecideNoContraction(const Dataset& data, const Evaluated& ev, const VerifyOptions& options,
                         const std::vector<std::string>& failing, Verification* out,
                         std::ostringstream& reason) {
  const AutonomousFit& fit = ev.autonomous;
  out->undamped_mode = fit.damping_ratio;
  if (OrbitEvidence(data, ev, options, *out)) {
    out->verdict = Verdict::kNotCertified;
    for (AxisEvidence& axis : out->axes) {
      if (axis.verdict == Verdict::kInconclusive && axis.bound_ratio > options.max_bound_ratio)
        axis.verdict = Verdict::kNotCertified;
    }
    reason << "no contraction shown on " << Join(failing)
           << ": the decrease condition fails up to the largest errors and ";
    if (ev.has_input) {
      reason << "the free motion fitted to the log (less the input's part) is undamped (R² "
             << fit.r_squared << ", slowest damping ratio " << -fit.damping_ratio << ")";
    } else if (!ev.growth.orbit && ExactUndampedFit(data, fit)) {
      reason << "the free motion fitted to the log's step responses is undamped (R² "
             << fit.r_squared << ", slowest damping ratio " << -fit.damping_ratio << ")";
    } else {
      reason << "the orbit does not shrink (the last half of the log never comes near the "
                "origin)";
    }
    return;
  }
  out->verdict = Verdict::kInconclusive;
  reason << "no contraction shown on " << Join(failing) << " (the smallest set the decrease "
         << "holds outside of reaches more than " << options.max_bound_ratio * 100
         << "% of the largest error), but ";
  if (ev.growth.recovered) {
    reason << "the log recovers from its largest excursion";
  } else if (fit.r_squared < kUninformativeRSquared) {
    reason << "the error's growth is no evidence either: the free motion fitted to the log "
              "explains almost none of its acceleration (R² "
           << fit.r_squared << "), so it moves with something the log does not hold";
  } else {
    reason << "nothing shows it does not contract: the log ends before its largest "
              "excursion could decay, and the free motion fitted to it is not clearly "
              "undamped (R² "
           << fit.r_squared << ", slowest damping ratio " << -fit.damping_ratio << ")";
  }
  reason << ": a disturbance the log does not measure may dominate; give the input or a "
            "longer log";
}

// The verdict from the evidence, in the order docs/verdict.md gives it.
void Decide(const Dataset& data, const Evaluated& ev, double lambda, const VerifyOptions& options,
            const AxisSplit& axes, Verification* out) {
  std::ostringstream reason;
  if (static_cast<int>(axes.quiet.size()) == data.axis_count()) {
    out->verdict = Verdict::kInconclusive;
    reason << "the error never left its noise floor (largest |e| below "
           << options.min_signal_to_noise << " noise standard deviations on every axis): "
           << "a larger excursion would settle it";
  } else if (ev.growth.decisive) {
    DecideGrowth(ev.growth, options, out, reason);
  } else if (!axes.failing.empty()) {
    DecideNoContraction(data, ev, options, axes.failing, out, reason);
  } else if (out->condition_scaled > options.max_condition) {
    // A badly conditioned Q certifies nothing (an axis could hide behind it,
    // trap 6), but it says nothing about the loop either.
    out->verdict = Verdict::kInconclusive;
    reason << "Q is too ill-conditioned in scaled coordinates (" << out->condition_scaled << " > "
           << options.max_condition << "): an axis could hide; it certifies nothing";
  } else if (!EvidenceSupports(out->effective_samples, out->effective_violations, options)) {
    out->verdict = Verdict::kInconclusive;
    reason << "contraction into V <= " << out->level
           << " is seen, but the evidence is thin: " << out->effective_samples
           << " independent samples outside that set, " << out->effective_violations
           << " violating (at " << options.confidence * 100
           << "% confidence the decrease may fail on up to " << out->violation_rate_upper * 100
           << "% of them, limit " << options.max_violation_bound * 100
           << "%); a longer log or a larger excursion would settle it";
  } else if (!axes.quiet.empty()) {
    out->verdict = Verdict::kInconclusive;
    reason << Join(axes.quiet) << " never left the noise floor; the other axes contract";
  } else {
    out->verdict = Verdict::kCertified;
    reason << "the error contracts into V <= " << out->level << " at rate " << lambda << "/s, with "
           << out->violations << " violations among " << out->samples_outside
           << " samples outside that set";
  }
  out->reason = reason.str();
}

// The verdict at one λ. `details`: also the report's descriptions (the rate
// search asks only for the verdict).
Verification VerifyEvaluated(const Dataset& data, const Evaluated& ev, double lambda,
                             const VerifyOptions& options, bool details) {
  Verification out;
  out.lambda = lambda;
  out.samples = data.samples();
  out.confidence = options.confidence;
  out.condition_scaled = ev.condition;
  out.noise_level = ev.noise_level;
  out.correlation_samples = ev.tau;
  out.growth = ev.growth;
  if (data.samples() == 0) {
    out.verdict = Verdict::kInconclusive;
    out.reason = "the log holds no samples";
    return out;
  }
  out.v_max = ev.v_sorted.front();
  if (details) DescribeDecrease(ev, lambda, &out);
  RecordScan(ScanLevel(ev, lambda, options), lambda, options.confidence, &out);
  if (details) DescribeViolations(data, ev, lambda, options, &out);
  const AxisSplit axes = JudgeAxes(data, ev, options, &out);
  Decide(data, ev, lambda, options, axes, &out);
  return out;
}

bool CertifiedAt(const Dataset& data, const Evaluated& ev, double lambda,
                 const VerifyOptions& options) {
  return VerifyEvaluated(data, ev, lambda, options, false).verdict == Verdict::kCertified;
}

// The largest λ the level rule certifies (bisection; the level is
// non-decreasing in λ). The bracket grows from `hint` (a rate near the
// answer) by doublings or halvings, so a good hint saves the dozen steps
// down from the bracket's top, max(−V̇c/V), where a sample near V = 0 sits.
double LevelRate(const Dataset& data, const Evaluated& ev, const VerifyOptions& options,
                 double hint) {
  if (data.samples() == 0 || !CertifiedAt(data, ev, 0.0, options)) return 0.0;
  // Bracket: V̇c + λV ≥ 0 on every sample once λ ≥ max(−V̇c/V).
  double top = 0;
  for (Eigen::Index i = 0; i < ev.vd.rows(); ++i) {
    if (ev.vd(i, 0) > 0) top = std::max(top, -ev.vd(i, 1) / ev.vd(i, 0));
  }
  if (!(top > 0)) return 0.0;
  constexpr double kHighest = 1e12;
  double lo = 0, hi = 0;  // certified at lo, not at hi
  const double start = hint > 0 && hint < top ? hint : top;
  if (CertifiedAt(data, ev, start, options)) {
    lo = start;
    hi = 2 * start;
    while (hi < kHighest && CertifiedAt(data, ev, hi, options)) {
      lo = hi;
      hi *= 2;
    }
    if (hi >= kHighest) return lo;
  } else {
    hi = start;
    lo = 0.5 * start;
    while (lo > 1e-12 * top && !CertifiedAt(data, ev, lo, options)) {
      hi = lo;
      lo *= 0.5;
    }
    if (!CertifiedAt(data, ev, lo, options)) return 0.0;
  }
  // Relative resolution 1e-3: the rate is a figure of merit, not a bit pattern.
  while (hi - lo > 1e-3 * hi) {
    const double mid = std::sqrt(lo * hi);
    (CertifiedAt(data, ev, mid, options) ? lo : hi) = mid;
  }
  return lo;
}

// The decay of V itself over a horizon from each sample i above `above`:
// −(ln(V_e/V_i) − ∫ g/V dt)/(t_e − t_i), e the last sample within `horizon`
// of t_i before V first falls below `floor` (in i's segment), g the input's
// share of V̇; and beside it the same horizon's −∫ V̇c/V dt/(t_e − t_i),
// which would equal it were V̇ exact. The first reads no derivative of ξ̇:
// the bias of ë (a smoothing window spanning a large share of a slow
// oscillation's period) does not enter it. Horizons shorter than
// `shortest` are skipped (noise of V at both ends would dominate).
struct Horizons {
  std::vector<double> of_v;     // from V's own change
  std::vector<double> of_vdot;  // from the estimated V̇c, same horizons
};

Horizons HorizonRates(const Dataset& data, const Evaluated& ev, double above, double floor,
                      double shortest, double horizon) {
  Horizons out;
  const auto v = ev.vd.col(0);
  const auto vdot = ev.vd.col(1);
  const bool input = ev.has_input;
  // The statistics read from them are a median and a 5 % quantile of heavily
  // overlapping horizons: on a very long log every stride-th start is enough
  // (at most ≈ 10⁶ kept, 16 MB; every start below 10⁶ samples).
  const Eigen::Index stride = 1 + data.samples() / 1'000'000;
  // ∫ g/V dt and ∫ V̇c/V dt (trapezoid) from the run's first sample to i
  // and to e: both ends only move forward, so two running sums suffice.
  struct Integrals {
    double forced = 0, decrease = 0;
  };
  const auto step = [&](Eigen::Index k, Integrals* sums) {  // adds [k, k + 1]
    const double dt = data.time[k + 1] - data.time[k];
    sums->decrease += 0.5 * (vdot[k] / v[k] + vdot[k + 1] / v[k + 1]) * dt;
    if (input) {
      sums->forced += 0.5 *
                      (InputPart(data, ev.q, ev.gain, k) / v[k] +
                       InputPart(data, ev.q, ev.gain, k + 1) / v[k + 1]) *
                      dt;
    }
  };
  Eigen::Index started = 0;  // horizon starts seen, for the stride
  for (const Segment& s : SegmentsOf(data)) {
    Eigen::Index run = s.begin;
    while (run < s.end) {
      if (!(v[run] >= floor) || !(v[run] > 0)) {
        ++run;
        continue;
      }
      Eigen::Index end = run;
      while (end < s.end && v[end] >= floor && v[end] > 0) ++end;
      Integrals to_i, to_e;
      Eigen::Index e = run;
      for (Eigen::Index i = run; i < end; ++i) {
        if (i > run) step(i - 1, &to_i);
        if (e < i) {
          step(e, &to_e);
          ++e;
        }
        while (e + 1 < end && data.time[e + 1] <= data.time[i] + horizon) {
          step(e, &to_e);
          ++e;
        }
        if (!(v[i] > above)) continue;
        const double span = data.time[e] - data.time[i];
        if (span < shortest || !(span > 0) || started++ % stride != 0) continue;
        out.of_v.push_back(-(std::log(v[e] / v[i]) - (to_e.forced - to_i.forced)) / span);
        out.of_vdot.push_back(-(to_e.decrease - to_i.decrease) / span);
      }
      run = end;
    }
  }
  return out;
}

// The pure decay rate −V̇c/V observed on large errors: the samples above
// 4·v₀, v₀ the level at rest (λ → 0: where V̇c ≤ 0 holds outside, within the
// budget), which does not grow with the rate it could be traded for (trap
// 13). Far above the noise (100 σ) a sample's own rate, the least of them
// (no budget: a noise-free orbit's slowest phase is not an outlier); nearer
// the noise, −ΣV̇c/ΣV over one derivative window (the noise of V̇ estimates
// is shared within it; the decrease of V is not), its budgeted quantile
// (a least of many noisy windows is the noise's, not the loop's). The
// reported rate is the smaller of the two, raised by the bias of V̇ that V's
// own decay over horizons reveals (a window spanning a share of a slow
// oscillation's period biases ë, so V̇, on large and small samples alike, but
// not V). With fewer than 10 samples above 4·v₀, all samples above v₀, own
// and windowed alike, at the budgeted quantile.
double ObservedRate(const Dataset& data, const Evaluated& ev, double level_at_rest,
                    const VerifyOptions& options) {
  const Eigen::Index n = ev.vd.rows();
  const auto half = static_cast<Eigen::Index>(std::ceil(0.5 * ev.rate_window_samples));
  const std::vector<Segment> segments = SegmentsOf(data);
  // −Σ V̇c / Σ V over the window around sample i of segment s (a ratio of
  // sums: a sample near the floor does not dominate its neighbours), formed
  // where it is used rather than kept for all N samples.
  const auto averaged = [&](const Segment& s, Eigen::Index i) {
    const Eigen::Index lo = std::max(s.begin, i - half);
    const Eigen::Index len = std::min(s.end - 1, i + half) - lo + 1;
    const double sum_v = ev.vd.col(0).segment(lo, len).sum();
    return sum_v > 0 ? -ev.vd.col(1).segment(lo, len).sum() / sum_v : 0.0;
  };
  auto collect = [&](double above, std::vector<double>* own, std::vector<double>* windowed) {
    auto seg = segments.begin();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double v = ev.vd(i, 0);
      if (!(v > above) || !(v > 0)) continue;
      if (v >= 100 * ev.clean_level) {
        own->push_back(-ev.vd(i, 1) / v);
        continue;
      }
      while (seg != segments.end() && seg->end <= i) ++seg;
      windowed->push_back(seg != segments.end() && i >= seg->begin ? averaged(*seg, i) : 0.0);
    }
  };
  std::vector<double> own, windowed;
  collect(kRateLevelMultiple * level_at_rest, &own, &windowed);
  if (static_cast<Eigen::Index>(own.size() + windowed.size()) < kRateMinSamples) {
    // Few samples far above the level at rest: the rate is read on all
    // samples outside it, with the budget that level was itself granted (its
    // forgiven violations would otherwise make any rate 0).
    own.clear();
    windowed.clear();
    collect(level_at_rest, &own, &windowed);
    own.insert(own.end(), windowed.begin(), windowed.end());
    return own.empty() ? 0.0 : std::max(0.0, Quantile(own, options.violation_budget));
  }
  if (own.empty() && windowed.empty()) return 0;
  double rate = kInf;
  if (!own.empty()) rate = *std::min_element(own.begin(), own.end());
  // A handful of windows next to many exact samples adds only noise.
  if (own.empty() || static_cast<Eigen::Index>(windowed.size()) >= kRateMinSamples) {
    rate = std::min(rate, Quantile(windowed, options.violation_budget));
  }
  // The bias sharpens a decay the samples show; it never shows one they do
  // not (growth in a window's last samples has no horizon yet).
  if (!(rate > 0)) return 0.0;
  // Near the noise (some windows), the bias of V̇ that V's own decay over a
  // horizon reveals (HorizonRates): the median horizon rate of V less that
  // of V̇c on the same horizons. The rate may be raised by that much, never
  // above the horizons' own budgeted quantile, and never where V̇ is not
  // biased low: averaging over a horizon alone would read the fast modes of
  // a coupled loop's transients as the loop's rate (a 2-axis loop: 110 %).
  double bias = 0;
  double horizon_rate = 0;
  if (!windowed.empty()) {
    const double window = data.smoothing_window;
    Horizons horizons =
        HorizonRates(data, ev, kRateLevelMultiple * level_at_rest,
                     kHorizonFloorMultiple * level_at_rest, window, kHorizonWindows * window);
    if (static_cast<Eigen::Index>(horizons.of_v.size()) >= kRateMinSamples) {
      bias = Quantile(horizons.of_v, 0.5) - Quantile(horizons.of_vdot, 0.5);
      horizon_rate = Quantile(horizons.of_v, options.violation_budget);
    }
  }
  return bias > 0 ? std::max(rate, std::min(rate + bias, horizon_rate)) : rate;
}

struct Rates {
  double level = 0;
  double reported = 0;
};

Rates RateOf(const Dataset& data, const Evaluated& ev, const VerifyOptions& options, double hint) {
  Rates r;
  r.level = LevelRate(data, ev, options, hint);
  if (!(r.level > 0)) return r;
  const double level_at_rest = ScanLevel(ev, 0.0, options).level;
  std::vector<double>().swap(ev.scan_thresholds);  // no more scans: N doubles freed
  r.reported = std::min(r.level, ObservedRate(data, ev, level_at_rest, options));
  return r;
}

}  // namespace

double DecreaseThreshold(double v, double vdot, double lambda) {
  return Threshold(v, vdot, lambda);
}

Eigen::MatrixXd EvaluateCertificate(const Dataset& data, const Eigen::MatrixXd& q, double lambda,
                                    const Eigen::MatrixXd& input_gain) {
  const Eigen::MatrixXd rates = EvaluateRates(data, q, input_gain);
  Eigen::MatrixXd vc(data.samples(), 3);
  vc.col(0) = rates.col(0);
  vc.col(1) = rates.col(1) + lambda * rates.col(0);
  vc.col(2) = rates.col(1);
  return vc;
}

Verifier::Verifier(const Dataset& data, const Eigen::MatrixXd& input_gain)
    : data_(data), context_(MakeContext(data, input_gain)) {}

Verification Verifier::Verify(const Eigen::MatrixXd& q, double lambda,
                              const VerifyOptions& options) const {
  if (!(lambda >= 0) || !std::isfinite(lambda)) {
    throw InputError("lambda must be a finite number >= 0, got " + std::to_string(lambda));
  }
  const Evaluated ev = Evaluate(data_, q, context_, options);
  Verification out = VerifyEvaluated(data_, ev, lambda, options, true);
  if (options.compute_rate) {
    const Rates r = RateOf(data_, ev, options, lambda);
    out.lambda_level = r.level;
    out.lambda_max = r.reported;
    HoldToReportedRate(&out);
  }
  return out;
}

double Verifier::CertifiableRate(const Eigen::MatrixXd& q, const VerifyOptions& options,
                                 double hint) const {
  return RateOf(data_, Evaluate(data_, q, context_, options), options, hint).reported;
}

Verification Verify(const Dataset& data, const Eigen::MatrixXd& q, double lambda,
                    const VerifyOptions& options, const Eigen::MatrixXd& input_gain) {
  return Verifier(data, input_gain).Verify(q, lambda, options);
}

double CertifiableRate(const Dataset& data, const Eigen::MatrixXd& q, const VerifyOptions& options,
                       const Eigen::MatrixXd& input_gain) {
  return Verifier(data, input_gain).CertifiableRate(q, options);
}

}  // namespace lyapcert

namespace lyapcert {

void HoldToReportedRate(Verification* v) {
  // The rate search resolves λ_max to 1e-3 relative: a λ within that of it
  // is the same rate.
  constexpr double kRateResolution = 2e-3;
  if (v->verdict != Verdict::kCertified || v->lambda <= v->lambda_max * (1 + kRateResolution)) {
    return;
  }
  std::ostringstream reason;
  reason << "contraction at rate " << v->lambda
         << "/s is not shown: the decrease holds outside V <= " << v->level
         << " only because the level or the violation budget buys rate; ";
  if (v->lambda_max > 0) {
    reason << "large errors decay at " << v->lambda_max
           << "/s under this V (lambda_max): state the certificate at a rate no higher, or leave "
              "lambda unset";
  } else {
    reason << "large errors show no decay under this V: leave lambda unset, or give a longer log "
              "or a larger excursion";
  }
  v->verdict = Verdict::kInconclusive;
  v->reason = reason.str();
}

std::string ConfidenceStatement(const Verification& v, const VerifyOptions& options) {
  std::ostringstream s;
  s.precision(3);
  s << "With " << 100 * v.confidence << "% confidence, the decrease condition fails on at most "
    << 100 * v.violation_rate_upper << "% of the time spent outside the claimed set (exact "
    << "binomial bound on " << v.effective_samples << " independent samples: " << v.clean_samples
    << " clean samples counted once, noisy ones once per " << v.correlation_samples
    << " samples); the certifying limit is " << 100 * options.max_violation_bound << "%";
  if (v.violation_rate_upper > options.max_violation_bound) {
    s << ", so this evidence does not support a certificate";
  }
  if (v.violation_rate > options.violation_budget && v.samples_outside > 0) {
    s << ". The observed violation share, " << 100 * v.violation_rate << "%, exceeds the "
      << 100 * options.violation_budget
      << "% budget: with few samples outside the set, the scan forgives a handful of isolated "
         "violations at the top";
  }
  return s.str();
}

}  // namespace lyapcert
