// The verifier: the verdict rule of docs/verdict.md.
//
// For a candidate level v, a sample i is a violation when it lies outside the
// claimed set (V_i > v) and fails the decrease V̇_i + λV_i ≤ λv. Solving for v,
// sample i violates exactly when v < u_i with
//   u_i = min(V_i, c_i/λ)        (λ > 0),
//   u_i = V_i if V̇_i > 0 else −∞ (λ = 0),
// so every quantity of the rule follows from one descending scan over the V_i
// and u_i values.
#include "lyapcert/verify.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "lyapcert/error.h"
#include "verify/statistics.h"

namespace lyapcert {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The violation budget of the level scan applies to at least this many
// effective samples (docs/verdict.md, eq. 4).
constexpr double kScanFloorEffectiveSamples = 10;

// Violations allowed among `outside` samples outside the claimed set: the
// budget applies to at least `min_outside` samples, so a handful of isolated
// outliers at the very top of the V range is tolerated but a sustained
// violation there (growth) is not.
double AllowedViolations(double budget, Eigen::Index outside, double min_outside) {
  return budget * std::max(static_cast<double>(outside), min_outside);
}

// Correlation length in samples: derivative estimates share one smoothing
// window, so samples closer than that are not independent evidence.
double CorrelationLength(const Dataset& data) {
  const Eigen::Index n = data.samples();
  if (n < 2 || data.smoothing_window <= 0) return 1.0;
  std::vector<double> steps;
  steps.reserve(static_cast<std::size_t>(n));
  for (const Segment& s : data.segments) {
    for (Eigen::Index i = s.begin + 1; i < s.end; ++i)
      steps.push_back(data.time[i] - data.time[i - 1]);
  }
  if (data.segments.empty()) {
    for (Eigen::Index i = 1; i < n; ++i) steps.push_back(data.time[i] - data.time[i - 1]);
  }
  if (steps.empty()) return 1.0;
  auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  const double dt = *mid;
  return dt > 0 ? std::max(1.0, data.smoothing_window / dt) : 1.0;
}

struct LevelScan {
  double level = 0;
  Eigen::Index outside = 0;
  Eigen::Index violations = 0;
};

// The descending scan of docs/verdict.md over the thresholds `us` (consumed):
// the first u_j at which the violations above exceed the budget, i.e. the
// claimed level; 0 when the scan never stops. `vs`: every V_i, descending.
// A max-heap yields the order lazily, so only the thresholds above the level
// are popped (a few % of N when the certificate holds).
double FirstExcess(std::vector<double>& us, const std::vector<double>& vs, double budget,
                   double min_outside) {
  std::make_heap(us.begin(), us.end());
  std::size_t iv = 0;
  Eigen::Index violations = 0;
  while (!us.empty()) {
    std::pop_heap(us.begin(), us.end());
    const double uj = us.back();
    us.pop_back();
    // All samples with V ≥ u_j lie outside any level just below u_j.
    while (iv < vs.size() && vs[iv] >= uj) ++iv;
    ++violations;
    const auto outside = static_cast<Eigen::Index>(iv);
    if (static_cast<double>(violations) > AllowedViolations(budget, outside, min_outside))
      return uj;
  }
  return 0;
}

// Smallest level v such that for every w ≥ v the violations above w are
// within the budget (docs/verdict.md, "claimed level").
LevelScan ScanLevel(const Eigen::VectorXd& v, const std::vector<double>& vs,
                    const Eigen::VectorXd& u, double budget, double min_outside) {
  const Eigen::Index n = v.size();
  std::vector<double> us;
  us.reserve(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    if (u[i] > 0) us.push_back(u[i]);  // u ≤ 0 never violates a level ≥ 0
  }
  LevelScan scan;
  scan.level = FirstExcess(us, vs, budget, min_outside);
  // Counts at the level found (strictly above it).
  for (Eigen::Index i = 0; i < n; ++i) {
    if (v[i] > scan.level) ++scan.outside;
    if (u[i] > scan.level) ++scan.violations;
  }
  return scan;
}

// vd: columns V and V̇ (λ = 0).
// u_i of one sample (the header comment): the largest level it violates.
double Threshold(double V, double vdot, double lambda) {
  if (lambda > 0) return std::min(V, V + vdot / lambda);
  return vdot > 0 ? V : -kInf;
}

Eigen::VectorXd ThresholdLevels(const Eigen::MatrixXd& vd, double lambda) {
  const Eigen::Index n = vd.rows();
  Eigen::VectorXd u(n);
  for (Eigen::Index i = 0; i < n; ++i) u[i] = Threshold(vd(i, 0), vd(i, 1), lambda);
  return u;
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

// Q in unit-RMS coordinates of the data: Q̃ = S Q S.
double ScaledCondition(const Dataset& data, const Eigen::MatrixXd& q) {
  const Eigen::Index rows = std::max<Eigen::Index>(data.samples(), 1);
  Eigen::VectorXd scale = (data.xi.colwise().squaredNorm() / static_cast<double>(rows)).cwiseSqrt();
  for (Eigen::Index j = 0; j < scale.size(); ++j) {
    if (!(scale[j] > 0)) scale[j] = 1;
  }
  const Eigen::MatrixXd qs = scale.asDiagonal() * q * scale.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (qs + qs.transpose()));
  const double lo = eig.eigenvalues().minCoeff();
  return lo > 0 ? eig.eigenvalues().maxCoeff() / lo : kInf;
}

}  // namespace

Eigen::MatrixXd EvaluateCertificate(const Dataset& data, const Eigen::MatrixXd& q, double lambda) {
  const Eigen::MatrixXd xq = data.xi * q;  // N x n; Q symmetric
  Eigen::MatrixXd vc(data.samples(), 2);
  if (xq.cols() == 0) return vc.setZero();
  // Column by column: contiguous and vectorised (a row-wise reduction of a
  // column-major N x n product is neither).
  vc.col(0) = xq.col(0).cwiseProduct(data.xi.col(0));
  vc.col(1) = xq.col(0).cwiseProduct(data.xi_dot.col(0));
  for (Eigen::Index j = 1; j < xq.cols(); ++j) {
    vc.col(0).array() += xq.col(j).array() * data.xi.col(j).array();
    vc.col(1).array() += xq.col(j).array() * data.xi_dot.col(j).array();
  }
  vc.col(1) = 2.0 * vc.col(1) + lambda * vc.col(0);
  return vc;
}

namespace {

// What does not depend on λ: computed once per (data, Q), reused by the rate search.
struct Evaluated {
  Eigen::MatrixXd q;
  Eigen::MatrixXd vd;            // N x 2: V, V̇
  std::vector<double> v_sorted;  // V, descending
  Eigen::MatrixXd q_inv;
  Eigen::VectorXd max_abs_error;  // per axis
  double condition = 0;
  double correlation = 1;
};

Evaluated Evaluate(const Dataset& data, const Eigen::MatrixXd& q_in) {
  CheckQ(data, q_in);
  Evaluated ev;
  ev.q = 0.5 * (q_in + q_in.transpose());
  ev.vd = EvaluateCertificate(data, ev.q, 0.0);
  ev.v_sorted = SortedDescending(ev.vd.col(0).data(), static_cast<std::size_t>(ev.vd.rows()));
  ev.q_inv = ev.q.llt().solve(Eigen::MatrixXd::Identity(ev.q.rows(), ev.q.cols()));
  const int m = data.axis_count();
  ev.max_abs_error = Eigen::VectorXd::Zero(m);
  if (data.samples() > 0) {
    for (int k = 0; k < m; ++k) ev.max_abs_error[k] = data.xi.col(k).cwiseAbs().maxCoeff();
  }
  ev.condition = ScaledCondition(data, ev.q);
  ev.correlation = CorrelationLength(data);
  return ev;
}

Verification VerifyEvaluated(const Dataset& data, const Evaluated& ev, double lambda,
                             const VerifyOptions& options, bool details) {
  const int m = data.axis_count();
  const Eigen::Index n_samples = data.samples();

  Verification out;
  out.lambda = lambda;
  out.samples = n_samples;
  out.confidence = options.confidence;
  out.condition_scaled = ev.condition;
  if (n_samples == 0) {
    out.verdict = Verdict::kInconclusive;
    out.reason = "the log holds no samples";
    return out;
  }
  const auto c = [&](Eigen::Index i) { return ev.vd(i, 1) + lambda * ev.vd(i, 0); };
  out.v_max = ev.v_sorted.front();
  if (details) {
    std::vector<double> cs(static_cast<std::size_t>(n_samples));
    for (Eigen::Index i = 0; i < n_samples; ++i) cs[static_cast<std::size_t>(i)] = c(i);
    out.epsilon_max = *std::max_element(cs.begin(), cs.end());
    out.epsilon_q50 = Quantile(cs, 0.50);
    out.epsilon_q90 = Quantile(cs, 0.90);
    out.epsilon_q99 = Quantile(cs, 0.99);
  }

  const double min_outside = kScanFloorEffectiveSamples * ev.correlation;
  const Eigen::VectorXd u = ThresholdLevels(ev.vd, lambda);
  const LevelScan scan =
      ScanLevel(ev.vd.col(0), ev.v_sorted, u, options.violation_budget, min_outside);
  out.level = scan.level;
  out.epsilon = lambda * scan.level;
  out.samples_outside = scan.outside;
  out.violations = scan.violations;
  out.violation_rate =
      scan.outside > 0 ? static_cast<double>(scan.violations) / static_cast<double>(scan.outside)
                       : 0.0;
  out.effective_samples = static_cast<double>(scan.outside) / ev.correlation;
  {
    const auto trials = static_cast<long>(std::floor(out.effective_samples));
    const auto failures = std::min(
        trials,
        static_cast<long>(std::ceil(static_cast<double>(scan.violations) / ev.correlation)));
    out.violation_rate_upper = ClopperPearsonUpper(failures, trials, options.confidence);
  }

  if (details) {
    // The worst violations: largest excess of V̇ + λV over ε outside the set.
    std::vector<Eigen::Index> idx;
    for (Eigen::Index i = 0; i < n_samples; ++i) {
      if (u[i] > scan.level) idx.push_back(i);
    }
    const auto excess = [&](Eigen::Index i) { return c(i) - out.epsilon; };
    const auto k = std::min<std::size_t>(
        idx.size(), static_cast<std::size_t>(std::max(0, options.worst_count)));
    std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(k), idx.end(),
                      [&](Eigen::Index a, Eigen::Index b) { return excess(a) > excess(b); });
    for (std::size_t j = 0; j < k; ++j) {
      const Eigen::Index i = idx[j];
      out.worst.push_back({i, data.time[i], ev.vd(i, 0), excess(i)});
    }
  }

  // Per axis: ultimate bound |e_k| ≤ sqrt(level · (Q⁻¹)_kk).
  int excited = 0;
  int failing = 0;
  int quiet = 0;
  std::string failing_names;
  std::string quiet_names;
  for (int k = 0; k < m; ++k) {
    AxisEvidence axis;
    axis.name = data.axes[static_cast<std::size_t>(k)];
    axis.ultimate_bound = std::sqrt(std::max(0.0, scan.level) * ev.q_inv(k, k));
    axis.max_abs_error = ev.max_abs_error[k];
    axis.bound_ratio = axis.max_abs_error > 0 ? axis.ultimate_bound / axis.max_abs_error : kInf;
    axis.noise_std = data.noise_std.size() > k ? data.noise_std[k] : 0.0;
    axis.signal_to_noise = axis.noise_std > 0 ? axis.max_abs_error / axis.noise_std
                                              : (axis.max_abs_error > 0 ? kInf : 0.0);
    if (axis.signal_to_noise < options.min_signal_to_noise) {
      axis.verdict = Verdict::kInconclusive;
      ++quiet;
      quiet_names += (quiet_names.empty() ? "" : ", ") + axis.name;
    } else {
      ++excited;
      if (axis.bound_ratio <= options.max_bound_ratio) {
        axis.verdict = Verdict::kCertified;
      } else {
        axis.verdict = Verdict::kNotCertified;
        ++failing;
        failing_names += (failing_names.empty() ? "" : ", ") + axis.name;
      }
    }
    out.axes.push_back(axis);
  }

  std::ostringstream reason;
  if (excited == 0) {
    out.verdict = Verdict::kInconclusive;
    reason << "the error never left its noise floor (largest |e| below "
           << options.min_signal_to_noise << " noise standard deviations on every axis)";
  } else if (failing > 0) {
    out.verdict = Verdict::kNotCertified;
    reason << "no contraction shown on " << failing_names << ": the decrease condition fails above "
           << "V = " << out.level << ", whose bound exceeds " << options.max_bound_ratio * 100
           << "% of the largest error seen";
  } else if (out.condition_scaled > options.max_condition) {
    out.verdict = Verdict::kNotCertified;
    reason << "Q is too ill-conditioned in scaled coordinates (" << out.condition_scaled << " > "
           << options.max_condition << "): an axis could hide";
  } else if (out.effective_samples < options.min_effective_samples) {
    out.verdict = Verdict::kInconclusive;
    reason << "too little evidence outside the claimed set (" << out.effective_samples
           << " effective samples, need " << options.min_effective_samples << ")";
  } else if (quiet > 0) {
    out.verdict = Verdict::kInconclusive;
    reason << quiet_names << " never left the noise floor; the other axes contract";
  } else {
    out.verdict = Verdict::kCertified;
    reason << "the error contracts into V <= " << out.level << " at rate " << lambda << "/s, with "
           << out.violations << " violations among " << out.samples_outside
           << " samples outside that set";
  }
  out.reason = reason.str();
  return out;
}

// The per-axis bound test of VerifyEvaluated at a given level, verbatim.
bool BoundsHold(const Dataset& data, const Evaluated& ev, double level,
                const VerifyOptions& options) {
  for (int k = 0; k < data.axis_count(); ++k) {
    const double noise = data.noise_std.size() > k ? data.noise_std[k] : 0.0;
    const double max_abs = ev.max_abs_error[k];
    const double snr = noise > 0 ? max_abs / noise : (max_abs > 0 ? kInf : 0.0);
    if (snr < options.min_signal_to_noise) continue;  // quiet axes: judged elsewhere
    const double bound = std::sqrt(std::max(0.0, level) * ev.q_inv(k, k));
    const double ratio = max_abs > 0 ? bound / max_abs : kInf;
    if (!(ratio <= options.max_bound_ratio)) return false;
  }
  return true;
}

// VerifyEvaluated(...).verdict == kCertified for λ > 0, given that the
// λ-independent parts of the verdict (axes excited, none quiet, conditioning)
// pass. Only thresholds above the largest level the bounds allow can decide
// it, so the rest of the samples is never sorted or stored: one pass over N
// plus a heap of the few candidates (the rate search calls this ≈ 20 times).
bool CertifiedAt(const Dataset& data, const Evaluated& ev, double lambda,
                 const VerifyOptions& options, double level_cap, double min_outside) {
  std::vector<double> us;
  const Eigen::Index n = ev.vd.rows();
  const double* v = ev.vd.col(0).data();
  const double* vdot = ev.vd.col(1).data();
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = Threshold(v[i], vdot[i], lambda);
    if (u > level_cap && u > 0) us.push_back(u);
  }
  // The scan of ScanLevel, on the thresholds above the cap only: they alone
  // can stop it at a level whose bounds fail.
  const std::vector<double>& vs = ev.v_sorted;
  const double level = FirstExcess(us, vs, options.violation_budget, min_outside);
  if (level > level_cap) {
    // The scan stops here: this is the level. Decide exactly.
    if (!BoundsHold(data, ev, level, options)) return false;
    return VerifyEvaluated(data, ev, lambda, options, false).verdict == Verdict::kCertified;
  }
  // The level lies at or below level_cap, where the bounds hold. Enough
  // samples outside it are certain if enough lie above the cap already.
  const auto above_cap = static_cast<double>(
      std::partition_point(vs.begin(), vs.end(), [&](double x) { return x > level_cap; }) -
      vs.begin());
  if (above_cap / ev.correlation >= options.min_effective_samples) return true;
  return VerifyEvaluated(data, ev, lambda, options, false).verdict == Verdict::kCertified;
}

double RateOf(const Dataset& data, const Evaluated& ev, const VerifyOptions& options) {
  if (data.samples() == 0 ||
      VerifyEvaluated(data, ev, 0.0, options, false).verdict != Verdict::kCertified) {
    return 0.0;
  }
  // Certified at λ = 0: every axis is excited, none quiet, Q well conditioned.
  // The largest level whose bounds hold, shrunk so rounding cannot exclude a
  // threshold the exact test would accept.
  double level_cap = kInf;
  for (int k = 0; k < data.axis_count(); ++k) {
    const double b = options.max_bound_ratio * ev.max_abs_error[k];
    level_cap = std::min(level_cap, b * b / ev.q_inv(k, k));
  }
  level_cap = std::isfinite(level_cap) ? level_cap * (1 - 1e-9) : kInf;
  const double min_outside = kScanFloorEffectiveSamples * ev.correlation;
  const auto certified = [&](double lambda) {
    return CertifiedAt(data, ev, lambda, options, level_cap, min_outside);
  };
  // Bracket: V̇ + λV ≥ 0 on every sample once λ ≥ max(−V̇/V).
  double hi = 0;
  for (Eigen::Index i = 0; i < ev.vd.rows(); ++i) {
    if (ev.vd(i, 0) > 0) hi = std::max(hi, -ev.vd(i, 1) / ev.vd(i, 0));
  }
  if (!(hi > 0)) return 0.0;
  while (certified(hi) && hi < 1e12) hi *= 2;
  // Find any certified rate first, then bisect geometrically.
  double lo = hi;
  while (lo > 1e-12 * hi && !certified(lo)) lo *= 0.5;
  if (!certified(lo)) return 0.0;
  // Relative resolution 1e-3: the rate is a figure of merit, not a bit pattern.
  while (hi - lo > 1e-3 * hi) {
    const double mid = std::sqrt(lo * hi);
    (certified(mid) ? lo : hi) = mid;
  }
  return lo;
}

}  // namespace

Verification Verify(const Dataset& data, const Eigen::MatrixXd& q, double lambda,
                    const VerifyOptions& options) {
  if (!(lambda >= 0) || !std::isfinite(lambda)) {
    throw InputError("lambda must be a finite number >= 0, got " + std::to_string(lambda));
  }
  const Evaluated ev = Evaluate(data, q);
  Verification out = VerifyEvaluated(data, ev, lambda, options, true);
  if (options.compute_rate) out.lambda_max = RateOf(data, ev, options);
  return out;
}

double CertifiableRate(const Dataset& data, const Eigen::MatrixXd& q,
                       const VerifyOptions& options) {
  return RateOf(data, Evaluate(data, q), options);
}

}  // namespace lyapcert
