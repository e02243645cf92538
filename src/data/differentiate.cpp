#include "data/differentiate.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "lyapcert/error.h"

namespace lyapcert {
namespace data {
namespace {

constexpr int kMaxDegree = 6;
using SmallMatrix =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDegree + 1, kMaxDegree + 1>;
using SmallVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDegree + 1, 1>;

// Residual RMS may grow by this factor over the narrowest window before the
// fit is judged biased: a bias RMS of sqrt(1.05^2 - 1) = 0.32 noise std. On
// damped sines this lands within 1.5x of the error-optimal windows of both
// ė and ë (docs/data.md).
constexpr double kResidualGrowth = 1.05;
// Ladder of candidate windows: ratio between rungs and the widest rung in
// median steps (bounds the cost O(N * window)).
constexpr double kLadderRatio = 1.25;
constexpr double kMaxWindowSteps = 512;
// Centres used to score a window: enough for a 2 % RMS estimate.
constexpr Eigen::Index kScoreCentres = 2048;

void CheckArguments(const Eigen::VectorXd& time, const Eigen::MatrixXd& values,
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

// Per-thread scratch buffers for one fit.
struct Scratch {
  Eigen::ArrayXd s, power, w0, w1, w2;
  void Reserve(Eigen::Index n) {
    if (s.size() < n) {
      s.resize(n);
      power.resize(n);
      w0.resize(n);
      w1.resize(n);
      w2.resize(n);
    }
  }
};

// Horner evaluation of sum_k c[k] s^k on an array.
void Horner(const SmallVector& c, const Eigen::ArrayXd& s, Eigen::Index n, Eigen::ArrayXd* out) {
  const int d = static_cast<int>(c.size()) - 1;
  out->head(n).setConstant(c[d]);
  for (int k = d - 1; k >= 0; --k) out->head(n) = out->head(n) * s.head(n) + c[k];
}

// Fits the polynomial around sample i over [a, b); writes row i of `fit`.
void FitOne(const Eigen::VectorXd& t, const Eigen::MatrixXd& values, Eigen::Index i, Eigen::Index a,
            Eigen::Index b, int degree, Scratch* scratch, LocalFit* fit) {
  const Eigen::Index n = b - a;
  scratch->Reserve(n);
  // Time origin on the sample, scaled to |s| <= 1 for conditioning.
  const double scale = std::max(t[i] - t[a], t[b - 1] - t[i]);
  auto s = scratch->s.head(n);
  s = (t.segment(a, n).array() - t[i]) / scale;
  // Normal equations A c = e_k with A_jk = sum s^(j+k) (a Hankel matrix).
  double moment[2 * kMaxDegree + 1];
  auto power = scratch->power.head(n);
  power.setOnes();
  moment[0] = static_cast<double>(n);
  for (int k = 1; k <= 2 * degree; ++k) {
    power *= s;
    moment[k] = power.sum();
  }
  SmallMatrix a_matrix(degree + 1, degree + 1);
  for (int r = 0; r <= degree; ++r) {
    for (int c = 0; c <= degree; ++c) a_matrix(r, c) = moment[r + c];
  }
  const Eigen::LDLT<SmallMatrix> ldlt(a_matrix);
  SmallVector unit = SmallVector::Zero(degree + 1);
  unit[0] = 1;
  const SmallVector c0 = ldlt.solve(unit);
  unit[0] = 0;
  unit[1] = 1;
  const SmallVector c1 = ldlt.solve(unit);
  unit[1] = 0;
  unit[2] = 1;
  const SmallVector c2 = ldlt.solve(unit);
  // Weights of each sample in the value, slope and curvature at s = 0.
  Horner(c0, scratch->s, n, &scratch->w0);
  Horner(c1, scratch->s, n, &scratch->w1);
  Horner(c2, scratch->s, n, &scratch->w2);
  const double to_first = 1.0 / scale;
  const double to_second = 2.0 / (scale * scale);
  fit->leverage[i] = c0[0];
  for (Eigen::Index k = 0; k < values.cols(); ++k) {
    // The weights reproduce constants (sum w0 = 1, sum w1 = sum w2 = 0), so
    // fitting y - y_i instead of y avoids cancellation on large offsets.
    const double yi = values(i, k);
    const auto y = values.col(k).segment(a, n).array() - yi;
    fit->value(i, k) = yi + (scratch->w0.head(n) * y).sum();
    fit->first(i, k) = to_first * (scratch->w1.head(n) * y).sum();
    fit->second(i, k) = to_second * (scratch->w2.head(n) * y).sum();
  }
}

}  // namespace

int MinFitSamples(int degree) { return 2 * degree + 1; }
Eigen::Index MinSegmentSamples(int degree) { return 2 * degree + 2; }

LocalFit FitLocalPolynomial(const Eigen::VectorXd& time, const Eigen::MatrixXd& values,
                            const std::vector<Segment>& segments, double window, int degree,
                            const std::vector<Eigen::Index>* centres) {
  CheckArguments(time, values, segments, window, degree);
  const Eigen::Index n = time.size();
  LocalFit fit;
  fit.value = Eigen::MatrixXd::Zero(n, values.cols());
  fit.first = Eigen::MatrixXd::Zero(n, values.cols());
  fit.second = Eigen::MatrixXd::Zero(n, values.cols());
  fit.leverage = Eigen::VectorXd::Zero(n);
  Scratch scratch;
  const int min_samples = MinFitSamples(degree);
  auto fit_at = [&](const Segment& s, Eigen::Index i) {
    Eigen::Index a = 0, b = 0;
    FitSet(time, s, i, window, min_samples, &a, &b);
    FitOne(time, values, i, a, b, degree, &scratch, &fit);
  };
  if (centres == nullptr) {
    for (const Segment& s : segments) {
      for (Eigen::Index i = s.begin; i < s.end; ++i) fit_at(s, i);
    }
  } else {
    // Centres are sorted; walk the segments alongside. Centres outside every
    // segment are skipped.
    auto seg = segments.begin();
    for (Eigen::Index i : *centres) {
      while (seg != segments.end() && seg->end <= i) ++seg;
      if (seg == segments.end()) break;
      if (i >= seg->begin) fit_at(*seg, i);
    }
  }
  return fit;
}

double SelectWindow(const Eigen::VectorXd& time, const Eigen::MatrixXd& values,
                    const std::vector<Segment>& segments, int degree, double median_dt) {
  const double narrowest = 2.0 * degree * median_dt;
  double longest_span = 0;
  Eigen::Index total = 0;
  for (const Segment& s : segments) {
    longest_span = std::max(longest_span, time[s.end - 1] - time[s.begin]);
    total += s.end - s.begin;
  }
  const double widest = std::min(longest_span, kMaxWindowSteps * median_dt);
  if (!(narrowest < widest)) return narrowest;

  // Evenly strided centres over the samples inside segments.
  std::vector<Eigen::Index> centres;
  const Eigen::Index stride = std::max<Eigen::Index>(1, total / kScoreCentres);
  Eigen::Index counter = 0;
  for (const Segment& s : segments) {
    for (Eigen::Index i = s.begin; i < s.end; ++i, ++counter) {
      if (counter % stride == 0) centres.push_back(i);
    }
  }
  auto residual_rms = [&](double window) {
    const LocalFit fit = FitLocalPolynomial(time, values, segments, window, degree, &centres);
    Eigen::VectorXd sum = Eigen::VectorXd::Zero(values.cols());
    for (Eigen::Index i : centres) {
      // E[(y_i - fit_i)^2] = sigma^2 (1 - h_ii) for white noise.
      const double dof = std::max(1.0 - fit.leverage[i], 1e-3);
      sum += ((values.row(i) - fit.value.row(i)).array().square() / dof).matrix().transpose();
    }
    return Eigen::VectorXd((sum / static_cast<double>(centres.size())).cwiseSqrt());
  };

  const Eigen::VectorXd base = residual_rms(narrowest);
  // Axes whose residual is at round-off level carry no noise to average
  // away; they do not constrain the window.
  std::vector<bool> constrains(values.cols());
  for (Eigen::Index k = 0; k < values.cols(); ++k) {
    constrains[k] = base[k] > 1e-12 * values.col(k).cwiseAbs().maxCoeff();
  }
  if (std::none_of(constrains.begin(), constrains.end(), [](bool b) { return b; })) {
    return widest;
  }
  double chosen = narrowest;
  for (double window = narrowest * kLadderRatio; window <= widest * (1 + 1e-12);
       window *= kLadderRatio) {
    const Eigen::VectorXd rms = residual_rms(window);
    bool biased = false;
    for (Eigen::Index k = 0; k < values.cols(); ++k) {
      if (constrains[k] && rms[k] > kResidualGrowth * base[k]) biased = true;
    }
    if (biased) break;
    chosen = window;
  }
  return chosen;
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
