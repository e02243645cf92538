#include "data/differentiate.h"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "data/build.h"
#include "lyapcert/error.h"

namespace lyapcert {
namespace data {
namespace {

constexpr int kMaxDegree = 6;
// 1.4826 · MAD is the standard deviation of a normal distribution.
constexpr double kMadToStd = 1.4826;

// Residual RMS may grow by this factor over the narrowest window before the
// fit is judged biased: a bias RMS of sqrt(1.05^2 - 1) = 0.32 noise std. On
// damped sines this lands within 1.5x of the error-optimal windows of both
// ė and ë (docs/data.md).
constexpr double kResidualGrowth = 1.05;
// Ladder of candidate windows: ratio between rungs and the widest rung in
// median steps (bounds the cost O(N * window)).
constexpr double kLadderRatio = 1.25;
constexpr double kMaxWindowSteps = 1024;
// Centres used to score a window: enough for a 2 % RMS estimate.
constexpr Eigen::Index kScoreCentres = 2048;

void CheckArguments(const Eigen::VectorXd& time, const Eigen::Ref<const Eigen::MatrixXd>& values,
                    const std::vector<Segment>& segments, double window, int degree) {
  if (degree < 2 || degree > kMaxDegree) {
    throw InputError("local polynomial degree must be in [2, " + std::to_string(kMaxDegree) +
                     "], got " + std::to_string(degree));
  }
  if (!(window > 0) || !std::isfinite(window)) {
    throw InputError("smoothing window must be a positive finite time, got " +
                     std::to_string(window));
  }
  if (values.rows() != time.size()) {
    throw InputError("local polynomial fit: " + std::to_string(values.rows()) + " values for " +
                     std::to_string(time.size()) + " time stamps");
  }
  Eigen::Index previous_end = 0;
  for (const Segment& s : segments) {
    if (s.begin < previous_end || s.end > time.size() || s.end - s.begin < degree + 2) {
      throw InputError("local polynomial fit: invalid segment [" + std::to_string(s.begin) + ", " +
                       std::to_string(s.end) + ") (need ordered segments of at least degree+2 = " +
                       std::to_string(degree + 2) + " samples)");
    }
    previous_end = s.end;
  }
}

// Samples [first, last) used for the fit centred on sample i of segment s:
// those within ±window/2, the window shifted inwards at the segment edges
// (so edge samples get a full, asymmetric window), grown to the nearest
// MinFitSamples samples where sampling is sparse.
void FitSet(const Eigen::VectorXd& t, const Segment& s, Eigen::Index i, double window,
            int min_samples, Eigen::Index* first, Eigen::Index* last) {
  const double t_begin = t[s.begin];
  const double t_end = t[s.end - 1];
  double lo = t[i] - 0.5 * window;
  double hi = t[i] + 0.5 * window;
  if (lo < t_begin) {
    hi = std::min(t_end, t_begin + window);
    lo = t_begin;
  } else if (hi > t_end) {
    lo = std::max(t_begin, t_end - window);
    hi = t_end;
  }
  const double* base = t.data();
  Eigen::Index a = std::lower_bound(base + s.begin, base + i, lo) - base;
  Eigen::Index b = std::upper_bound(base + i, base + s.end, hi) - base;
  const Eigen::Index want = std::min<Eigen::Index>(min_samples, s.end - s.begin);
  while (b - a < want) {
    const bool left_ok = a > s.begin;
    const bool right_ok = b < s.end;
    if (left_ok && (!right_ok || t[i] - t[a - 1] <= t[b] - t[i])) {
      --a;
    } else {
      ++b;
    }
  }
  *first = a;
  *last = b;
}

// Scratch buffers for one fit: scaled times and the three weight vectors.
// On evenly sampled stretches consecutive fits see the same stencil (the
// same sample offsets around the centre): its weights are kept and reused
// (`stencil_*`), which skips the moments, the solve and the weights — most
// of a fit.
struct Scratch {
  std::vector<double> s, w0, w1, w2;
  Eigen::Index stencil_left = -1;  // i − a of the kept weights (−1: none)
  Eigen::Index stencil_size = 0;   // b − a
  double stencil_step = 0;         // the even step they were computed for
  double stencil_scale = 0;
  double stencil_leverage = 0;
  void Reserve(Eigen::Index n) {
    const auto size = static_cast<std::size_t>(n);
    if (s.size() < size) {
      s.resize(size);
      w0.resize(size);
      w1.resize(size);
      w2.resize(size);
    }
  }
};

// Relative deviation from an even step below which two stencils are the
// same (a log's time stamps are printed to ~15 digits; the fit's weights
// move by this relative amount at most).
constexpr double kEvenStepTolerance = 1e-9;

// Whether t[a..b) is evenly spaced with step `step`.
bool EvenlySpaced(const Eigen::VectorXd& t, Eigen::Index a, Eigen::Index b, double step) {
  const double tolerance = kEvenStepTolerance * step;
  const double t0 = t[a];
  for (Eigen::Index j = 1; j < b - a; ++j) {
    if (std::abs(t[a + j] - t0 - static_cast<double>(j) * step) > tolerance) return false;
  }
  return true;
}

// Value, slope and curvature at sample i from the weights in `scratch`
// (of the samples [a, a + n)); writes `row` of the wanted outputs.
void ApplyWeights(const Eigen::Ref<const Eigen::MatrixXd>& values, Eigen::Index i, Eigen::Index a,
                  Eigen::Index n, Eigen::Index row, double scale, double leverage,
                  const Scratch& scratch, const FitOutput& out) {
  const double* w0 = scratch.w0.data();
  const double* w1 = scratch.w1.data();
  const double* w2 = scratch.w2.data();
  if (out.leverage != nullptr) out.leverage[row] = leverage;
  const double inv_scale = 1.0 / scale;
  const double to_first = inv_scale;
  const double to_second = 2.0 * inv_scale * inv_scale;
  for (Eigen::Index k = 0; k < values.cols(); ++k) {
    // The weights reproduce constants (sum w0 = 1, sum w1 = sum w2 = 0), so
    // fitting y - y_i instead of y avoids cancellation on large offsets.
    const double* y = values.col(k).data() + a;
    const double yi = values(i, k);
    double v = 0, d1 = 0, d2 = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      const double dy = y[j] - yi;
      v += w0[j] * dy;
      d1 += w1[j] * dy;
      d2 += w2[j] * dy;
    }
    const Eigen::Index at = row + k * out.stride;
    if (out.value != nullptr) out.value[at] = yi + v;
    if (out.first != nullptr) out.first[at] = to_first * d1;
    if (out.second != nullptr) out.second[at] = to_second * d2;
    if (out.residual != nullptr) {
      // E[(y_i - fit_i)^2] = sigma^2 (1 - h_ii) for white noise.
      const double dof = std::max(1.0 - leverage, 1e-3);
      out.residual[at] = (yi - (yi + v)) / std::sqrt(dof);
    }
  }
}

// Fits the degree-D polynomial around sample i over [a, b); writes `row` of
// `fit`. Cost O((b - a) · (D + columns)); fixed sizes let the compiler unroll.
template <int D>
void FitOne(const Eigen::VectorXd& t, const Eigen::Ref<const Eigen::MatrixXd>& values,
            Eigen::Index i, Eigen::Index a, Eigen::Index b, Eigen::Index row, Scratch* scratch,
            const FitOutput& fit) {
  const Eigen::Index n = b - a;
  const double step = n > 1 ? (t[b - 1] - t[a]) / static_cast<double>(n - 1) : 0;
  const bool same_stencil = scratch->stencil_left == i - a && scratch->stencil_size == n && n > 1 &&
                            std::abs(step - scratch->stencil_step) <= kEvenStepTolerance * step &&
                            EvenlySpaced(t, a, b, step);
  if (same_stencil) {
    ApplyWeights(values, i, a, n, row, scratch->stencil_scale, scratch->stencil_leverage, *scratch,
                 fit);
    return;
  }
  scratch->Reserve(n);
  double* s = scratch->s.data();
  // Time origin on the sample, scaled to |s| <= 1 for conditioning.
  const double scale = std::max(t[i] - t[a], t[b - 1] - t[i]);
  const double inv_scale = 1.0 / scale;
  const double ti = t[i];
  // Normal equations A c = e_k, A_jk = sum s^(j+k) (a Hankel matrix).
  double moment[2 * D + 1] = {};
  for (Eigen::Index j = 0; j < n; ++j) {
    const double sj = (t[a + j] - ti) * inv_scale;
    s[j] = sj;
    double power = 1;
    for (int k = 0; k <= 2 * D; ++k) {
      moment[k] += power;
      power *= sj;
    }
  }
  Eigen::Matrix<double, D + 1, D + 1> hankel;
  for (int r = 0; r <= D; ++r) {
    for (int c = 0; c <= D; ++c) hankel(r, c) = moment[r + c];
  }
  // Positive definite: at least D + 1 distinct time stamps.
  const Eigen::LLT<Eigen::Matrix<double, D + 1, D + 1>> llt(hankel);
  // Column by column: a fixed-size vector solve is inlined, where a matrix
  // right-hand side takes Eigen's blocked (allocating) path — that was half
  // of a fit's cost.
  Eigen::Matrix<double, D + 1, 3> c;
  for (int k = 0; k < 3; ++k) {
    Eigen::Matrix<double, D + 1, 1> unit = Eigen::Matrix<double, D + 1, 1>::Unit(k);
    llt.solveInPlace(unit);
    c.col(k) = unit;
  }
  // Weights of each sample in the value, slope and curvature at s = 0.
  double* w0 = scratch->w0.data();
  double* w1 = scratch->w1.data();
  double* w2 = scratch->w2.data();
  for (Eigen::Index j = 0; j < n; ++j) {
    double p0 = c(D, 0), p1 = c(D, 1), p2 = c(D, 2);
    for (int k = D - 1; k >= 0; --k) {
      p0 = p0 * s[j] + c(k, 0);
      p1 = p1 * s[j] + c(k, 1);
      p2 = p2 * s[j] + c(k, 2);
    }
    w0[j] = p0;
    w1[j] = p1;
    w2[j] = p2;
  }
  // An evenly spaced stencil is kept for the next centre.
  if (n > 1 && EvenlySpaced(t, a, b, step)) {
    scratch->stencil_left = i - a;
    scratch->stencil_size = n;
    scratch->stencil_step = step;
    scratch->stencil_scale = scale;
    scratch->stencil_leverage = c(0, 0);
  } else {
    scratch->stencil_left = -1;
  }
  ApplyWeights(values, i, a, n, row, scale, c(0, 0), *scratch, fit);
}

using FitFunction = void (*)(const Eigen::VectorXd&, const Eigen::Ref<const Eigen::MatrixXd>&,
                             Eigen::Index, Eigen::Index, Eigen::Index, Eigen::Index, Scratch*,
                             const FitOutput&);

FitFunction FitFor(int degree) {
  switch (degree) {
    case 2:
      return &FitOne<2>;
    case 3:
      return &FitOne<3>;
    case 4:
      return &FitOne<4>;
    case 5:
      return &FitOne<5>;
    case 6:
      return &FitOne<6>;
    default:
      std::abort();  // CheckArguments rejects other degrees
  }
}

}  // namespace

int MinFitSamples(int degree) { return 2 * degree + 1; }
Eigen::Index MinSegmentSamples(int degree) { return 2 * degree + 2; }

void FitLocalPolynomialInto(const Eigen::VectorXd& time,
                            const Eigen::Ref<const Eigen::MatrixXd>& values,
                            const std::vector<Segment>& segments, double window, int degree,
                            const FitOutput& out, const std::vector<Eigen::Index>* centres) {
  CheckArguments(time, values, segments, window, degree);
  Scratch scratch;
  const int min_samples = MinFitSamples(degree);
  const FitFunction fit_one = FitFor(degree);
  auto fit_at = [&](const Segment& s, Eigen::Index i, Eigen::Index row) {
    Eigen::Index a = 0, b = 0;
    FitSet(time, s, i, window, min_samples, &a, &b);
    fit_one(time, values, i, a, b, row, &scratch, out);
  };
  if (centres == nullptr) {
    for (const Segment& s : segments) {
      for (Eigen::Index i = s.begin; i < s.end; ++i) fit_at(s, i, i);
    }
  } else {
    // Centres are sorted; walk the segments alongside. Centres outside every
    // segment are skipped (their rows are not written).
    auto seg = segments.begin();
    for (std::size_t j = 0; j < centres->size(); ++j) {
      const Eigen::Index i = (*centres)[j];
      while (seg != segments.end() && seg->end <= i) ++seg;
      if (seg == segments.end()) break;
      if (i >= seg->begin) fit_at(*seg, i, static_cast<Eigen::Index>(j));
    }
  }
}

LocalFit FitLocalPolynomial(const Eigen::VectorXd& time,
                            const Eigen::Ref<const Eigen::MatrixXd>& values,
                            const std::vector<Segment>& segments, double window, int degree,
                            const std::vector<Eigen::Index>* centres) {
  CheckArguments(time, values, segments, window, degree);
  const Eigen::Index rows =
      centres == nullptr ? time.size() : static_cast<Eigen::Index>(centres->size());
  LocalFit fit;
  for (Eigen::MatrixXd* x : {&fit.value, &fit.first, &fit.second}) {
    x->resize(rows, values.cols());
    PrefaultForWrite(x->data(), sizeof(double) * static_cast<std::size_t>(x->size()));
    x->setZero();
  }
  fit.leverage = Eigen::VectorXd::Zero(rows);
  FitOutput out;
  out.stride = rows;
  out.value = fit.value.data();
  out.first = fit.first.data();
  out.second = fit.second.data();
  out.leverage = fit.leverage.data();
  FitLocalPolynomialInto(time, values, segments, window, degree, out, centres);
  return fit;
}

std::vector<Eigen::Index> StridedCentres(const std::vector<Segment>& segments,
                                         Eigen::Index max_centres) {
  Eigen::Index total = 0;
  for (const Segment& s : segments) total += s.end - s.begin;
  const Eigen::Index stride =
      std::max<Eigen::Index>(1, total / std::max<Eigen::Index>(1, max_centres));
  std::vector<Eigen::Index> centres;
  centres.reserve(static_cast<std::size_t>(total / stride + 1));
  Eigen::Index counter = 0;
  for (const Segment& s : segments) {
    for (Eigen::Index i = s.begin; i < s.end; ++i, ++counter) {
      if (counter % stride == 0) centres.push_back(i);
    }
  }
  return centres;
}

double RobustStd(std::vector<double> r) { return RobustStdInPlace(r.data(), r.data() + r.size()); }

double RobustStdInPlace(double* first, double* last) {
  if (first == last) return 0;
  double* mid = first + (last - first) / 2;
  std::nth_element(first, mid, last);
  const double centre = *mid;
  for (double* x = first; x != last; ++x) *x = std::abs(*x - centre);
  std::nth_element(first, mid, last);
  return kMadToStd * *mid;
}

Eigen::VectorXd ResidualNoiseStd(const Eigen::VectorXd& time,
                                 const Eigen::Ref<const Eigen::MatrixXd>& values,
                                 const std::vector<Segment>& segments, double window, int degree,
                                 Eigen::Index max_centres) {
  const std::vector<Eigen::Index> centres = StridedCentres(segments, max_centres);
  const LocalFit fit = FitLocalPolynomial(time, values, segments, window, degree, &centres);
  Eigen::VectorXd out(values.cols());
  std::vector<double> r(centres.size());
  for (Eigen::Index k = 0; k < values.cols(); ++k) {
    for (std::size_t j = 0; j < centres.size(); ++j) {
      const auto row = static_cast<Eigen::Index>(j);
      // E[(y_i - fit_i)^2] = sigma^2 (1 - h_ii) for white noise.
      const double dof = std::max(1.0 - fit.leverage[row], 1e-3);
      r[j] = (values(centres[j], k) - fit.value(row, k)) / std::sqrt(dof);
    }
    out[k] = RobustStd(r);
  }
  return out;
}

namespace {

// The window ladder of SelectWindow/SelectWindows: per column, the widest rung
// before its residual RMS first grows past kResidualGrowth of the narrowest
// one. `every_column`: climb until every column has stopped (else stop at the
// first, all columns getting that rung). A column whose residual is at
// round-off carries no noise to average away and gets the narrowest rung
// (the least lag: a log that sat on one quantisation level must not hide,
// behind a window as wide as itself, a departure that comes next; the
// monitor keeps the window).
Eigen::VectorXd ClimbLadder(const Eigen::VectorXd& time,
                            const Eigen::Ref<const Eigen::MatrixXd>& values,
                            const std::vector<Segment>& segments, int degree, double median_dt,
                            bool every_column) {
  const double narrowest = 2.0 * degree * median_dt;
  const Eigen::Index m = values.cols();
  Eigen::VectorXd chosen = Eigen::VectorXd::Constant(m, narrowest);
  double longest_span = 0;
  for (const Segment& s : segments) {
    longest_span = std::max(longest_span, time[s.end - 1] - time[s.begin]);
  }
  const double widest = std::min(longest_span, kMaxWindowSteps * median_dt);
  if (!(narrowest < widest)) return chosen;

  // Evenly strided centres over the samples inside segments.
  const std::vector<Eigen::Index> centres = StridedCentres(segments, kScoreCentres);
  auto residual_rms = [&](double window) {
    const LocalFit fit = FitLocalPolynomial(time, values, segments, window, degree, &centres);
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(m);
    for (std::size_t j = 0; j < centres.size(); ++j) {
      const auto row = static_cast<Eigen::Index>(j);
      // E[(y_i - fit_i)^2] = sigma^2 (1 - h_ii) for white noise.
      const double dof = std::max(1.0 - fit.leverage[row], 1e-3);
      sum += ((values.row(centres[j]) - fit.value.row(row)).array().square() / dof)
                 .matrix()
                 .transpose();
    }
    return Eigen::VectorXd((sum / static_cast<double>(centres.size())).cwiseSqrt());
  };

  const Eigen::VectorXd base = residual_rms(narrowest);
  std::vector<bool> climbing(static_cast<std::size_t>(m));
  for (Eigen::Index k = 0; k < m; ++k) {
    climbing[static_cast<std::size_t>(k)] = base[k] > 1e-12 * values.col(k).cwiseAbs().maxCoeff();
  }
  const auto any_climbing = [&] {
    return std::any_of(climbing.begin(), climbing.end(), [](bool b) { return b; });
  };
  for (double window = narrowest * kLadderRatio; any_climbing() && window <= widest * (1 + 1e-12);
       window *= kLadderRatio) {
    const Eigen::VectorXd rms = residual_rms(window);
    bool biased = false;
    for (Eigen::Index k = 0; k < m; ++k) {
      const auto c = static_cast<std::size_t>(k);
      if (climbing[c] && rms[k] > kResidualGrowth * base[k]) {
        climbing[c] = false;
        biased = true;
      }
    }
    if (biased && !every_column) break;
    for (Eigen::Index k = 0; k < m; ++k) {
      if (climbing[static_cast<std::size_t>(k)]) chosen[k] = window;
    }
  }
  if (!every_column) chosen.setConstant(chosen.maxCoeff());
  return chosen;
}

}  // namespace

double SelectWindow(const Eigen::VectorXd& time, const Eigen::Ref<const Eigen::MatrixXd>& values,
                    const std::vector<Segment>& segments, int degree, double median_dt) {
  const Eigen::VectorXd w =
      ClimbLadder(time, values, segments, degree, median_dt, /*every_column=*/false);
  return w.size() > 0 ? w[0] : 2.0 * degree * median_dt;
}

Eigen::VectorXd SelectWindows(const Eigen::VectorXd& time,
                              const Eigen::Ref<const Eigen::MatrixXd>& values,
                              const std::vector<Segment>& segments, int degree, double median_dt) {
  return ClimbLadder(time, values, segments, degree, median_dt, /*every_column=*/true);
}

}  // namespace data

Eigen::MatrixXd LocalPolynomialDerivatives(const Eigen::VectorXd& time,
                                           const Eigen::VectorXd& value,
                                           const std::vector<Segment>& segments, double window,
                                           int degree) {
  const data::LocalFit fit =
      data::FitLocalPolynomial(time, Eigen::MatrixXd(value), segments, window, degree);
  Eigen::MatrixXd out(time.size(), 3);
  out.col(0) = fit.value.col(0);
  out.col(1) = fit.first.col(0);
  out.col(2) = fit.second.col(0);
  return out;
}

}  // namespace lyapcert
