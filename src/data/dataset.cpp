#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include <cstdint>

#include "data/build.h"
#include "data/differentiate.h"
#include "lyapcert/error.h"

namespace lyapcert {
namespace data {
namespace {

// 1.4826 · MAD is the standard deviation of a normal distribution.
constexpr double kMadToStd = 1.4826;
// A series is quantised when this share of its non-zero steps are whole
// multiples of the smallest step (within kQuantumTolerance of the ratio).
constexpr double kQuantisedShare = 0.99;
constexpr double kQuantumTolerance = 1e-6;
constexpr Eigen::Index kQuantumMinChanges = 20;
// Residuals behind noise_std when no derivative is estimated: a 2 % (1σ)
// statistical error of the MAD estimate (asymptotic variance 1.36σ²/n),
// ample for a signal-to-noise rule with threshold 8.
constexpr Eigen::Index kNoiseCentres = 4096;

std::string Number(double x) {
  std::ostringstream out;
  out.precision(17);
  out << x;
  return out.str();
}

// A matrix is given when it has a shape, even with zero rows.
bool Given(const Eigen::MatrixXd& x) { return x.rows() > 0 || x.cols() > 0; }

[[noreturn]] void RowError(const std::string& source, Eigen::Index row, const std::string& column,
                           const std::string& message) {
  throw InputError(source, 0, column, "row " + std::to_string(row + 1) + ": " + message);
}

std::string AxisColumn(const RawSeries& s, const char* kind, Eigen::Index k) {
  const std::string axis = k < static_cast<Eigen::Index>(s.axes.size())
                               ? s.axes[static_cast<std::size_t>(k)]
                               : "axis " + std::to_string(k + 1);
  return std::string(kind) + " " + axis;
}

void CheckShapes(const RawSeries& s, Eigen::Index n, Eigen::Index m) {
  auto check = [&](const Eigen::MatrixXd& x, const char* name, bool required) {
    if (!Given(x) && !required) return;
    if (x.rows() != n || x.cols() != m) {
      throw InputError(s.source, 0, "",
                       std::string(name) + " is " + std::to_string(x.rows()) + " x " +
                           std::to_string(x.cols()) + ", expected " + std::to_string(n) + " x " +
                           std::to_string(m) + " (time stamps x axes)");
    }
  };
  const bool positions = Given(s.reference) || Given(s.state);
  if (positions && Given(s.error)) {
    throw InputError(s.source, 0, "", "give either reference + state or error, not both");
  }
  if (positions) {
    check(s.reference, "reference", true);
    check(s.state, "state", true);
    if (Given(s.error_rate) || Given(s.error_accel)) {
      throw InputError(s.source, 0, "",
                       "error_rate / error_accel need error, not reference + state");
    }
    check(s.reference_rate, "reference_rate", false);
    check(s.reference_accel, "reference_accel", false);
  } else {
    if (Given(s.reference_rate) || Given(s.reference_accel)) {
      throw InputError(s.source, 0, "",
                       "reference_rate / reference_accel need reference + state; with errors "
                       "give the reference's motion as input");
    }
    check(s.error, "error", true);
    check(s.error_rate, "error_rate", false);
    check(s.error_accel, "error_accel", false);
  }
  if (Given(s.input) && s.input.rows() != n) {
    throw InputError(s.source, 0, "",
                     "input is " + std::to_string(s.input.rows()) + " x " +
                         std::to_string(s.input.cols()) + ", expected " + std::to_string(n) +
                         " rows (one per time stamp)");
  }
  if (!s.input_names.empty() && static_cast<Eigen::Index>(s.input_names.size()) != s.input.cols()) {
    throw InputError(s.source, 0, "",
                     std::to_string(s.input_names.size()) + " input names for " +
                         std::to_string(s.input.cols()) + " input columns");
  }
  if (!s.axes.empty() && static_cast<Eigen::Index>(s.axes.size()) != m) {
    throw InputError(
        s.source, 0, "",
        std::to_string(s.axes.size()) + " axis names for " + std::to_string(m) + " axes");
  }
}

// Keeps rows `keep` (sorted) of every non-empty matrix.
void KeepRows(const std::vector<Eigen::Index>& keep, RawSeries* s) {
  const auto n = static_cast<Eigen::Index>(keep.size());
  auto compact_vector = [&](Eigen::VectorXd* v) {
    Eigen::VectorXd out(n);
    for (Eigen::Index i = 0; i < n; ++i) out[i] = (*v)[keep[static_cast<std::size_t>(i)]];
    *v = std::move(out);
  };
  auto compact = [&](Eigen::MatrixXd* x) {
    if (!Given(*x)) return;
    Eigen::MatrixXd out(n, x->cols());
    for (Eigen::Index i = 0; i < n; ++i) out.row(i) = x->row(keep[static_cast<std::size_t>(i)]);
    *x = std::move(out);
  };
  compact_vector(&s->time);
  compact(&s->reference);
  compact(&s->state);
  compact(&s->error);
  compact(&s->error_rate);
  compact(&s->error_accel);
  compact(&s->reference_rate);
  compact(&s->reference_accel);
  compact(&s->input);
}

// Median of [first, last), in place (reorders it); the range is not empty.
double Median(double* first, double* last) {
  double* mid = first + (last - first) / 2;
  std::nth_element(first, mid, last);
  return *mid;
}

// Robust standard deviation of the leverage-corrected residuals of one column.
double RobustResidualStd(const Eigen::Ref<const Eigen::VectorXd>& y, const LocalFit& fit,
                         Eigen::Index k) {
  std::vector<double> r(static_cast<std::size_t>(y.size()));
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    const double dof = std::max(1.0 - fit.leverage[i], 1e-3);
    r[static_cast<std::size_t>(i)] = (y[i] - fit.value(i, k)) / std::sqrt(dof);
  }
  return RobustStd(std::move(r));
}

// Jumps: sample-to-sample changes far larger than the series' typical change
// and than both neighbouring changes (a step, not a fast but smooth motion).
// For an error series, also larger than ten quantisation steps.
// Each segment is split at its jumps; a piece too short for a fit stays
// attached to its neighbour.
// `quanta`: per column of y its QuantisationStep for an error series, null
// for a reference. `scratch` holds at least N - 1 doubles.
std::vector<Segment> SplitAtJumps(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                  const std::vector<Segment>& segments,
                                  const std::vector<double>* quanta, double* scratch,
                                  std::size_t* jump_count) {
  constexpr double kTypicalMultiple = 20;
  constexpr double kNeighbourMultiple = 5;
  constexpr double kQuantumMultiple = 10;
  const Eigen::Index n = y.rows();
  std::vector<char> jump(static_cast<std::size_t>(n), 0);
  for (Eigen::Index k = 0; k < y.cols(); ++k) {
    double* d = scratch;
    double* d_end = scratch;
    for (const Segment& seg : segments) {
      for (Eigen::Index i = seg.begin + 1; i < seg.end; ++i)
        *d_end++ = std::abs(y(i, k) - y(i - 1, k));
    }
    if (d_end == d) continue;
    const double median = Median(d, d_end);
    for (double* x = d; x != d_end; ++x) *x = std::abs(*x - median);  // order no longer matters
    const double typical = median + kMadToStd * Median(d, d_end);
    const double quantum = quanta != nullptr ? (*quanta)[static_cast<std::size_t>(k)] : 0.0;
    const double scale = y.col(k).cwiseAbs().maxCoeff();
    const double threshold =
        std::max({kTypicalMultiple * typical, kQuantumMultiple * quantum, 1e-12 * scale});
    for (const Segment& seg : segments) {
      for (Eigen::Index i = seg.begin + 1; i < seg.end; ++i) {
        const double di = std::abs(y(i, k) - y(i - 1, k));
        if (!(di > threshold) || di == 0) continue;
        const double before = i - 1 > seg.begin ? std::abs(y(i - 1, k) - y(i - 2, k)) : 0.0;
        const double after = i + 1 < seg.end ? std::abs(y(i + 1, k) - y(i, k)) : 0.0;
        if (di > kNeighbourMultiple * std::max(before, after))
          jump[static_cast<std::size_t>(i)] = 1;
      }
    }
  }
  std::vector<Segment> pieces;
  std::size_t count = 0;
  const Eigen::Index min_piece = MinSegmentSamples(kFitDegree);
  for (const Segment& seg : segments) {
    Eigen::Index begin = seg.begin;
    for (Eigen::Index i = seg.begin + 1; i < seg.end; ++i) {
      if (!jump[static_cast<std::size_t>(i)]) continue;
      ++count;
      if (i - begin >= min_piece && seg.end - i >= min_piece) {
        pieces.push_back({begin, i});
        begin = i;
      }
    }
    pieces.push_back({begin, seg.end});
  }
  if (jump_count) *jump_count = count;
  return pieces;
}

}  // namespace

void PrefaultForWrite(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  constexpr std::size_t kPage = 4096;
  constexpr std::size_t kWorthIt = 16 * kPage;
  if (data == nullptr || bytes < kWorthIt) return;
  const auto begin = (reinterpret_cast<std::uintptr_t>(data) + kPage - 1) & ~(kPage - 1);
  const auto end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kPage - 1);
  // Failure (an older kernel: EINVAL) only means the pages fault one by one.
  if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
#else
  (void)data;
  (void)bytes;
#endif
}

double QuantisationStep(const Eigen::Ref<const Eigen::VectorXd>& x) {
  double q = std::numeric_limits<double>::infinity();
  Eigen::Index changes = 0;
  for (Eigen::Index i = 1; i < x.size(); ++i) {
    const double d = std::abs(x[i] - x[i - 1]);
    if (d > 0) {
      q = std::min(q, d);
      ++changes;
    }
  }
  // A handful of changes (setpoint steps) is no evidence of a grid. Logs
  // that mostly sit still on the grid (ADS-B altitude in cruise) change on
  // few samples, so the evidence asked for is a count, not a share — or,
  // in a short window, a signal that mostly repeats its value exactly (a
  // sensor holding one level: trap 12), with every change on the grid.
  const bool holds_levels =
      changes >= 5 && static_cast<double>(changes) <= 0.5 * static_cast<double>(x.size() - 1);
  if (changes < kQuantumMinChanges && !holds_levels) return 0;
  Eigen::Index multiples = 0;
  for (Eigen::Index i = 1; i < x.size(); ++i) {
    const double ratio = std::abs(x[i] - x[i - 1]) / q;
    if (ratio > 0 && ratio < 1e6 &&
        std::abs(ratio - std::round(ratio)) <= kQuantumTolerance * ratio) {
      ++multiples;
    }
  }
  const double share = changes < kQuantumMinChanges ? 1.0 : kQuantisedShare;
  return multiples >= share * static_cast<double>(changes) ? q : 0.0;
}

void CheckOptions(const LoadOptions& o, const std::string& source) {
  if (o.smooth_seconds && !(*o.smooth_seconds > 0 && std::isfinite(*o.smooth_seconds))) {
    throw InputError(source, 0, "",
                     "smooth_seconds must be a positive time, got " + Number(*o.smooth_seconds));
  }
  if ((o.from && std::isnan(*o.from)) || (o.to && std::isnan(*o.to))) {
    throw InputError(source, 0, "", "from/to must be numbers");
  }
  if (o.from && o.to && !(*o.from < *o.to)) {
    throw InputError(
        source, 0, "",
        "empty time window: from = " + Number(*o.from) + " is not before to = " + Number(*o.to));
  }
  if (!(o.gap_factor > 1)) {
    throw InputError(
        source, 0, "",
        "gap_factor must be > 1 (a multiple of the median time step), got " + Number(o.gap_factor));
  }
  if (o.min_samples < 1) {
    throw InputError(source, 0, "",
                     "min_samples must be >= 1, got " + std::to_string(o.min_samples));
  }
}

Dataset BuildDataset(RawSeries s, const LoadOptions& options, const RowCounts& earlier) {
  CheckOptions(options, s.source);
  const bool positions = Given(s.reference) || Given(s.state);
  const Eigen::Index n_in = s.time.size();
  if (positions && Given(s.error)) {
    throw InputError(s.source, 0, "", "give either reference + state or error, not both");
  }
  const Eigen::Index m = positions ? std::max(s.reference.cols(), s.state.cols()) : s.error.cols();
  if (m == 0) {
    throw InputError(s.source, 0, "", "no axes: give reference + state or error columns");
  }
  CheckShapes(s, n_in, m);
  if (s.axes.empty()) {
    for (Eigen::Index k = 0; k < m; ++k) s.axes.push_back("axis" + std::to_string(k + 1));
  }
  if (s.input_names.empty()) {
    for (Eigen::Index j = 0; j < s.input.cols(); ++j)
      s.input_names.push_back("input" + std::to_string(j + 1));
  }

  Dataset out;
  out.source = s.source;
  out.rows_read = earlier.rows_read > 0 ? earlier.rows_read : static_cast<std::size_t>(n_in);
  out.rows_skipped = earlier.rows_skipped;
  out.rows_outside_window = earlier.rows_outside_window;

  // Rows: time window, then bad cells (skipped or fatal), then ordering.
  const std::pair<const Eigen::MatrixXd*, const char*> value_matrices[] = {
      {&s.reference, "reference"},
      {&s.state, "state"},
      {&s.error, "error"},
      {&s.error_rate, "error_rate"},
      {&s.error_accel, "error_accel"},
      {&s.reference_rate, "reference_rate"},
      {&s.reference_accel, "reference_accel"}};
  // Indices of the kept rows, filled only once a row is dropped (LoadCsv
  // has dropped its rows already: no N-sized index list then).
  std::vector<Eigen::Index> keep;
  bool dropped = false;
  Eigen::Index last_kept = -1;
  auto drop = [&](Eigen::Index i) {
    if (dropped) return;
    dropped = true;
    keep.reserve(static_cast<std::size_t>(n_in));
    for (Eigen::Index j = 0; j < i; ++j) keep.push_back(j);
  };
  for (Eigen::Index i = 0; i < (earlier.validated ? 0 : n_in); ++i) {
    const double t = s.time[i];
    if (!std::isfinite(t)) {
      if (options.skip_bad_rows) {
        drop(i);
        ++out.rows_skipped;
        continue;
      }
      RowError(s.source, i, "time", "not a finite time: " + Number(t));
    }
    if ((options.from && t < *options.from) || (options.to && t > *options.to)) {
      drop(i);
      ++out.rows_outside_window;
      continue;
    }
    bool bad = false;
    for (const auto& [matrix, kind] : value_matrices) {
      if (!Given(*matrix) || bad) continue;
      for (Eigen::Index k = 0; k < m; ++k) {
        const double v = (*matrix)(i, k);
        if (std::isfinite(v)) continue;
        if (!options.skip_bad_rows) {
          RowError(s.source, i, AxisColumn(s, kind, k),
                   std::string(std::isnan(v) ? "NaN" : "infinite value") + ": " + Number(v));
        }
        bad = true;
        break;
      }
    }
    if (!bad && Given(s.input)) {
      for (Eigen::Index k = 0; k < s.input.cols(); ++k) {
        const double v = s.input(i, k);
        if (std::isfinite(v)) continue;
        if (!options.skip_bad_rows) {
          RowError(s.source, i, s.input_names[static_cast<std::size_t>(k)],
                   std::string(std::isnan(v) ? "NaN" : "infinite value") + ": " + Number(v));
        }
        bad = true;
        break;
      }
    }
    if (bad) {
      drop(i);
      ++out.rows_skipped;
      continue;
    }
    if (last_kept >= 0 && !(t > s.time[last_kept])) {
      RowError(s.source, i, "time",
               std::string(t == s.time[last_kept] ? "repeated time stamp" : "time goes backwards") +
                   ": " + Number(t) + " after " + Number(s.time[last_kept]) +
                   " (time must be strictly increasing)");
    }
    last_kept = i;
    if (dropped) keep.push_back(i);
  }
  if (dropped) KeepRows(keep, &s);
  std::vector<Eigen::Index>().swap(keep);
  Eigen::Index n = s.time.size();
  auto too_few = [&](const std::string& why) {
    throw InputError(s.source, 0, "",
                     "too few samples: " + std::to_string(n) + why + ", need at least " +
                         std::to_string(std::max<Eigen::Index>(options.min_samples,
                                                               MinSegmentSamples(kFitDegree))) +
                         " (min_samples = " + std::to_string(options.min_samples) + ")");
  };
  if (n < options.min_samples || n < MinSegmentSamples(kFitDegree)) {
    std::string why = " row" + std::string(n == 1 ? "" : "s");
    if (static_cast<std::size_t>(n) < out.rows_read) {
      why += " left of " + std::to_string(out.rows_read);
    }
    if (out.rows_outside_window > 0) why += " after the from/to window";
    if (out.rows_skipped > 0) why += ", " + std::to_string(out.rows_skipped) + " bad rows skipped";
    too_few(why);
  }

  // ξ's storage: e in the left m columns (the error matrix itself, grown by
  // realloc). Its right half is written last (ė); until then it is the
  // scratch space of every median below, so no N-sized temporary is
  // allocated and page-faulted for them.
  if (positions) {
    out.xi.resize(n, 2 * m);
    PrefaultForWrite(out.xi.data(), sizeof(double) * static_cast<std::size_t>(out.xi.size()));
    out.xi.leftCols(m) = s.reference - s.state;
  } else {
    out.xi = std::move(s.error);
    out.xi.conservativeResize(n, 2 * m);
    PrefaultForWrite(out.xi.data() + n * m, sizeof(double) * static_cast<std::size_t>(n * m));
  }
  double* scratch = out.xi.data() + n * m;  // n·m >= n - 1 doubles

  // Segments: a step longer than gap_factor x the median step is a gap.
  for (Eigen::Index i = 1; i < n; ++i) scratch[i - 1] = s.time[i] - s.time[i - 1];
  const double median_step = Median(scratch, scratch + (n - 1));
  const double gap = options.gap_factor * median_step;
  std::vector<Segment> raw_segments;
  Eigen::Index begin = 0;
  for (Eigen::Index i = 1; i <= n; ++i) {
    if (i == n || s.time[i] - s.time[i - 1] > gap) {
      raw_segments.push_back({begin, i});
      begin = i;
    }
  }
  // Drop segments too short for a fit.
  std::vector<Eigen::Index> keep_segments;
  const bool any_short =
      std::any_of(raw_segments.begin(), raw_segments.end(),
                  [](const Segment& g) { return g.end - g.begin < MinSegmentSamples(kFitDegree); });
  Eigen::Index kept_samples = 0;
  for (const Segment& seg : raw_segments) {
    if (seg.end - seg.begin < MinSegmentSamples(kFitDegree)) {
      out.samples_dropped_short_segments += static_cast<std::size_t>(seg.end - seg.begin);
      continue;
    }
    if (any_short) {
      for (Eigen::Index i = seg.begin; i < seg.end; ++i) keep_segments.push_back(i);
    }
    out.segments.push_back({kept_samples, kept_samples + (seg.end - seg.begin)});
    kept_samples += seg.end - seg.begin;
  }
  if (out.samples_dropped_short_segments > 0) {
    KeepRows(keep_segments, &s);
    Eigen::MatrixXd xi(static_cast<Eigen::Index>(keep_segments.size()), 2 * m);
    for (Eigen::Index i = 0; i < xi.rows(); ++i)
      xi.row(i).head(m) = out.xi.row(keep_segments[static_cast<std::size_t>(i)]).head(m);
    out.xi = std::move(xi);
    n = s.time.size();
    scratch = out.xi.data() + n * m;
    if (n < options.min_samples || out.segments.empty()) {
      too_few(" in segments of at least " + std::to_string(MinSegmentSamples(kFitDegree)) +
              " samples (" + std::to_string(out.samples_dropped_short_segments) +
              " samples in shorter pieces between time gaps > " + Number(gap) + " dropped)");
    }
  }

  // Errors and what must be differentiated.
  const auto error = out.xi.leftCols(m);
  // Fits never straddle a jump of the reference (a setpoint step makes e
  // jump while x stays continuous): the derivative there is one-sided.
  // The measurement's grid, per axis: the state's in positions mode (a
  // reference is a command; its steps are not measurement noise), else the
  // error's.
  std::vector<double> quanta(static_cast<std::size_t>(m));
  for (Eigen::Index k = 0; k < m; ++k) {
    quanta[static_cast<std::size_t>(k)] =
        positions ? QuantisationStep(s.state.col(k)) : QuantisationStep(error.col(k));
  }
  const std::vector<Segment> pieces =
      positions ? SplitAtJumps(s.reference, out.segments, nullptr, scratch, &out.jumps)
                : SplitAtJumps(error, out.segments, &quanta, scratch, &out.jumps);
  const bool rate_given = Given(s.error_rate);
  const bool accel_given = Given(s.error_accel);
  out.noise_std.resize(m);
  LocalFit fit;
  // Positions mode: the state and the reference are differentiated
  // separately, each on a window matched to its own noise (a commanded
  // reference is usually noise-free and needs the narrowest window; a window
  // tuned for a noisy state would blur the onset of a move). ė = ṙ − ẋ.
  Eigen::MatrixXd reference_rate, reference_accel;
  if (positions) {
    const double window = options.smooth_seconds
                              ? *options.smooth_seconds
                              : SelectWindow(s.time, s.state, pieces, kFitDegree, median_step);
    fit = FitLocalPolynomial(s.time, s.state, pieces, window, kFitDegree);
    out.smoothing_window = window;
    for (Eigen::Index k = 0; k < m; ++k)
      out.noise_std[k] = RobustResidualStd(s.state.col(k), fit, k);
    const bool need_reference_fit = !Given(s.reference_rate) || !Given(s.reference_accel);
    LocalFit reference_fit;
    if (need_reference_fit) {
      const double narrowest = 2.0 * kFitDegree * median_step;
      const Eigen::VectorXd ref_noise =
          ResidualNoiseStd(s.time, s.reference, pieces, narrowest, kFitDegree, kNoiseCentres);
      const bool noisy =
          (ref_noise.array() >
           1e-9 * (s.reference.cwiseAbs().colwise().maxCoeff().transpose().array() + 1e-300))
              .any();
      const double ref_window =
          noisy ? SelectWindow(s.time, s.reference, pieces, kFitDegree, median_step) : narrowest;
      reference_fit = FitLocalPolynomial(s.time, s.reference, pieces, ref_window, kFitDegree);
      out.reference_window = ref_window;
    }
    reference_rate = Given(s.reference_rate) ? s.reference_rate : reference_fit.first;
    reference_accel = Given(s.reference_accel) ? s.reference_accel : reference_fit.second;
    fit.first = reference_rate - fit.first;     // ė = ṙ − ẋ
    fit.second = reference_accel - fit.second;  // ë = r̈ − ẍ
  } else if (rate_given && accel_given) {
    // Nothing to differentiate: the noise floor comes from one local fit at
    // the narrowest window W0 = 2d·h (docs/data.md), on strided centres.
    const double window =
        options.smooth_seconds ? *options.smooth_seconds : 2.0 * kFitDegree * median_step;
    out.noise_std = ResidualNoiseStd(s.time, error, pieces, window, kFitDegree, kNoiseCentres);
    out.smoothing_window = window;
  } else {
    const double window = options.smooth_seconds
                              ? *options.smooth_seconds
                              : SelectWindow(s.time, error, pieces, kFitDegree, median_step);
    fit = FitLocalPolynomial(s.time, error, pieces, window, kFitDegree);
    out.smoothing_window = window;
    for (Eigen::Index k = 0; k < m; ++k) out.noise_std[k] = RobustResidualStd(error.col(k), fit, k);
    // The estimated ë is the local fit's: smooth(A ξ + B w). A given input
    // is seen through the same window, so the two stay consistent at the
    // onset of a move (an exact r̈ jumps where the fitted ë ramps).
    if (Given(s.input) && !rate_given) {
      s.input = FitLocalPolynomial(s.time, s.input, pieces, window, kFitDegree).value;
    }
  }

  // Noise floor per axis: never below the quantisation noise q/sqrt(12) of
  // the inputs.
  for (Eigen::Index k = 0; k < m; ++k) {
    out.noise_std[k] =
        std::max(out.noise_std[k], quanta[static_cast<std::size_t>(k)] / std::sqrt(12.0));
  }

  // With ė given but not ë, ë is the derivative of the given ė, fitted on
  // its own window.
  Eigen::MatrixXd accel_from_rate;
  if (rate_given && !accel_given) {
    const double rate_window = options.smooth_seconds ? *options.smooth_seconds
                                                      : SelectWindow(s.time, s.error_rate, pieces,
                                                                     kFitDegree, median_step);
    accel_from_rate =
        FitLocalPolynomial(s.time, s.error_rate, pieces, rate_window, kFitDegree).first;
  }

  // ξ = [e; ė], ξ̇ = [ė; ë]; a given ė becomes ξ̇'s storage (grown by
  // realloc, like ξ above), so it is not copied twice.
  out.xi.rightCols(m) = rate_given ? s.error_rate : fit.first;
  const auto half = sizeof(double) * static_cast<std::size_t>(n * m);
  if (rate_given) {
    out.xi_dot = std::move(s.error_rate);
    out.xi_dot.conservativeResize(n, 2 * m);
    PrefaultForWrite(out.xi_dot.data() + n * m, half);
  } else {
    out.xi_dot.resize(n, 2 * m);
    PrefaultForWrite(out.xi_dot.data(), 2 * half);
    out.xi_dot.leftCols(m) = out.xi.rightCols(m);
  }
  if (accel_given) {
    out.xi_dot.rightCols(m) = s.error_accel;
    s.error_accel.resize(0, 0);
  } else if (rate_given) {
    out.xi_dot.rightCols(m) = accel_from_rate;
  } else {
    out.xi_dot.rightCols(m) = fit.second;
  }

  // The measured input w: the reference's rate and acceleration on every
  // axis whose reference moves (a constant or stepped reference gives w = 0
  // there: its steps are resets of e, not inputs), then the given inputs.
  {
    std::vector<Eigen::Index> moving;
    if (positions) {
      const double span = s.time[n - 1] - s.time[0];
      for (Eigen::Index k = 0; k < m; ++k) {
        const double motion = reference_rate.col(k).cwiseAbs().maxCoeff() * span +
                              0.5 * reference_accel.col(k).cwiseAbs().maxCoeff() * span * span;
        const double scale =
            s.reference.col(k).cwiseAbs().maxCoeff() + out.xi.col(k).cwiseAbs().maxCoeff();
        if (motion > 1e-8 * scale && motion > 0) moving.push_back(k);
      }
    }
    const Eigen::Index given = Given(s.input) ? s.input.cols() : 0;
    const auto p = static_cast<Eigen::Index>(2 * moving.size()) + given;
    out.input.resize(n, p);
    Eigen::Index col = 0;
    for (Eigen::Index k : moving) {
      out.input.col(col++) = reference_rate.col(k);
      out.input_names.push_back(s.axes[static_cast<std::size_t>(k)] + ".rate");
    }
    for (Eigen::Index k : moving) {
      out.input.col(col++) = reference_accel.col(k);
      out.input_names.push_back(s.axes[static_cast<std::size_t>(k)] + ".accel");
    }
    for (Eigen::Index j = 0; j < given; ++j) {
      out.input.col(col++) = s.input.col(j);
      out.input_names.push_back(s.input_names[static_cast<std::size_t>(j)]);
    }
  }
  out.axes = std::move(s.axes);
  out.time = std::move(s.time);
  if (positions) {
    out.reference = std::move(s.reference);
    out.state = std::move(s.state);
  }
  return out;
}

}  // namespace data

Dataset MakeDataset(const RawSeries& series, const LoadOptions& options) {
  return data::BuildDataset(series, options);
}

}  // namespace lyapcert
