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

// A kink stands out from the typical second difference by this much; a jump
// and a kink from the series' quantisation step by this much.
constexpr double kTypicalMultiple = 20;
constexpr double kQuantumMultiple = 10;
// A jump stands out from the typical change by this much: 5 × (median +
// 1.4826·MAD) of the changes is 6.4 σ of white noise's changes, which no
// Gaussian change reaches once in 10⁹ samples, and a lone change (5 × the
// one before, 2.5 × the one after) rules out a fast but smooth motion. At
// 20 × (the kinks' multiple) a setpoint step of 30 ft under 3 ft of noise went
// unseen from errors (5.6 × the typical change) and the fits straddled it.
constexpr double kJumpTypicalMultiple = 5;

// Typical size of the values in [first, last) (not empty): median + 1.4826·MAD.
// Reorders them.
double TypicalSize(double* first, double* last) {
  const double median = Median(first, last);
  for (double* x = first; x != last; ++x) *x = std::abs(*x - median);  // order no longer matters
  return median + kMadToStd * Median(first, last);
}

// Splits each piece at its marked samples (`marks[i]`: a new piece starts at
// i); a piece too short for a fit stays attached to its neighbour. Counts the
// marks in `count`, and lists them in `marked` if not null.
std::vector<Segment> SplitAtMarks(const std::vector<Segment>& pieces,
                                  const std::vector<char>& marks, std::size_t* count,
                                  std::vector<Eigen::Index>* marked) {
  std::vector<Segment> out;
  std::size_t found = 0;
  const Eigen::Index min_piece = MinSegmentSamples(kFitDegree);
  for (const Segment& p : pieces) {
    Eigen::Index begin = p.begin;
    for (Eigen::Index i = p.begin + 1; i < p.end; ++i) {
      if (!marks[static_cast<std::size_t>(i)]) continue;
      ++found;
      if (marked) marked->push_back(i);
      if (i - begin >= min_piece && p.end - i >= min_piece) {
        out.push_back({begin, i});
        begin = i;
      }
    }
    out.push_back({begin, p.end});
  }
  if (count) *count = found;
  return out;
}

// Jumps: sample-to-sample changes far larger than the series' typical change
// and than both neighbouring changes (a step, not a fast but smooth motion).
// The change after may be the larger neighbour: it holds the loop's answer
// to the step, and a PD on the error kicks ẋ by kd·Δr at once, so e's next
// change is kd·h times the jump (0.2 for kd = 112 at 500 Hz).
// For an error series, also larger than ten quantisation steps.
// Each segment is split at its jumps; a piece too short for a fit stays
// attached to its neighbour. `jumps_at` (if not null) receives the index of
// every jump's first sample, split or not.
// `quanta`: per column of y its QuantisationStep for an error series, null
// for a reference. `scratch` holds at least N - 1 doubles.
std::vector<Segment> SplitAtJumps(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                  const std::vector<Segment>& segments,
                                  const std::vector<double>* quanta, double* scratch,
                                  std::size_t* jump_count,
                                  std::vector<Eigen::Index>* jumps_at = nullptr) {
  constexpr double kBeforeMultiple = 5;
  constexpr double kAfterMultiple = 2.5;
  // A change from rest (20 × the one before) may be followed by one of up to
  // 1/1.5 of it: a loop sampled slowly against its PD's kick (kd·h up to 0.67;
  // a 0.2 Hz log of a 0.06 rad/s hold: 0.5) still jumps, while a motion that
  // starts at once (a filtered step, a gust's kick) changes by about as much
  // in the next interval.
  constexpr double kFromRestMultiple = 20;
  constexpr double kAfterRestMultiple = 1.5;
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
    const double typical = TypicalSize(d, d_end);
    const double quantum = quanta != nullptr ? (*quanta)[static_cast<std::size_t>(k)] : 0.0;
    const double scale = y.col(k).cwiseAbs().maxCoeff();
    const double threshold =
        std::max({kJumpTypicalMultiple * typical, kQuantumMultiple * quantum, 1e-12 * scale});
    for (const Segment& seg : segments) {
      for (Eigen::Index i = seg.begin + 1; i < seg.end; ++i) {
        const double di = std::abs(y(i, k) - y(i - 1, k));
        if (!(di > threshold) || di == 0) continue;
        const double before = i - 1 > seg.begin ? std::abs(y(i - 1, k) - y(i - 2, k)) : 0.0;
        const double after = i + 1 < seg.end ? std::abs(y(i + 1, k) - y(i, k)) : 0.0;
        const bool lone = di > kBeforeMultiple * before && di > kAfterMultiple * after;
        const bool from_rest = di > kFromRestMultiple * before && di > kAfterRestMultiple * after;
        if (lone || from_rest) jump[static_cast<std::size_t>(i)] = 1;
      }
    }
  }
  return SplitAtMarks(segments, jump, jump_count, jumps_at);
}

// Kinks: samples where a reference's rate jumps while the reference itself
// stays continuous (a first-order filtered step starts at its full rate, a
// velocity step). A fit across one smears the rate's jump over the window,
// before the reference moves as well as after, and a PD on the error answers
// with a jump of ẍ that the state's fit smears the same way. Detected on the
// second differences a_i = |r[i+1] − 2r[i] + r[i−1]| of a piece: above
// 20 × their typical size, ten quantisation steps of r (a quantised ramp is
// all kinks otherwise) and a rate jump of 5 % of r's fastest change per
// sample (a log's few digits make a mostly resting or cruising reference's
// typical size 0), the largest of its neighbours and 5 × the ones two
// samples away (a kink between two samples shares itself between a_i and
// a_{i+1}; a smooth motion's a_i change slowly). Pieces are split at each
// kink's vertex when both sides stay long enough to fit. Reference only: on a
// noisy error the jump of ė is buried in the second differences' noise.
std::vector<Segment> SplitAtKinks(const Eigen::Ref<const Eigen::MatrixXd>& r,
                                  const std::vector<Segment>& pieces, double* scratch,
                                  std::size_t* kink_count) {
  constexpr double kApartMultiple = 5;
  constexpr double kRateShare = 0.05;
  const Eigen::Index n = r.rows();
  std::vector<char> kink(static_cast<std::size_t>(n), 0);
  const auto curvature = [&](Eigen::Index i, Eigen::Index k) {
    return std::abs(r(i + 1, k) - 2 * r(i, k) + r(i - 1, k));
  };
  for (Eigen::Index k = 0; k < r.cols(); ++k) {
    double* a = scratch;
    double* a_end = scratch;
    for (const Segment& p : pieces) {
      for (Eigen::Index i = p.begin + 1; i + 1 < p.end; ++i) *a_end++ = curvature(i, k);
    }
    if (a_end == a) continue;
    const double typical = TypicalSize(a, a_end);
    double largest_change = 0;  // max |r[i] − r[i−1]| within a piece
    for (const Segment& p : pieces) {
      for (Eigen::Index i = p.begin + 1; i < p.end; ++i)
        largest_change = std::max(largest_change, std::abs(r(i, k) - r(i - 1, k)));
    }
    const double threshold =
        std::max({kTypicalMultiple * typical, kQuantumMultiple * QuantisationStep(r.col(k)),
                  kRateShare * largest_change});
    for (const Segment& p : pieces) {
      const auto at = [&](Eigen::Index i) {  // a_i, 0 outside the piece
        return i > p.begin && i + 1 < p.end ? curvature(i, k) : 0.0;
      };
      for (Eigen::Index i = p.begin + 1; i + 1 < p.end; ++i) {
        const double ai = curvature(i, k);
        if (!(ai > threshold) || ai < at(i - 1) || !(ai > at(i + 1)) ||
            !(ai > kApartMultiple * std::max(at(i - 2), at(i + 2))))
          continue;
        kink[static_cast<std::size_t>(i)] = 1;
      }
    }
  }
  return SplitAtMarks(pieces, kink, kink_count, nullptr);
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
  // NOLINTNEXTLINE(performance-no-int-to-ptr): page-aligned bounds of the caller's buffer
  if (end > begin) (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
#else
  (void)data;
  (void)bytes;
#endif
}

double QuantisationStep(const Eigen::Ref<const Eigen::VectorXd>& x) {
  const auto each_change = [&](const auto& visit) {
    for (Eigen::Index i = 1; i < x.size(); ++i) {
      const double d = std::abs(x[i] - x[i - 1]);
      if (d > 0) visit(d);
    }
  };
  return QuantumOfChanges(each_change, x.size() > 0 ? static_cast<std::size_t>(x.size() - 1) : 0);
}

void CheckOptions(const LoadOptions& o, const std::string& source) {
  for (const double w : o.axis_smooth_seconds) {
    if (!(w > 0 && std::isfinite(w))) {
      throw InputError(source, 0, "axis_smooth_seconds",
                       "every axis window must be a positive time, got " + Number(w));
    }
  }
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
  if (o.read_timeout && !(*o.read_timeout > 0 && std::isfinite(*o.read_timeout))) {
    throw InputError(source, 0, "read_timeout",
                     "must be a positive number of seconds, got " + Number(*o.read_timeout));
  }
  for (double q : o.resolution) {
    if (!(q >= 0 && std::isfinite(q))) {
      throw InputError(source, 0, "resolution",
                       "must be a finite step >= 0 (0: detected), got " + Number(q));
    }
  }
}

namespace {

// The steps of BuildDataset, in the order of docs/data.md: the series'
// shape, the rows (window, bad cells, ordering), enough samples, the
// segments, the derivatives and noise floor, ξ and ξ̇, the measured input.
class DatasetBuilder {
 public:
  DatasetBuilder(RawSeries series, const LoadOptions& options)
      : s_(std::move(series)), options_(options) {}

  Dataset Build(const RowCounts& earlier) {
    CheckSeries();
    out_.source = s_.source;
    out_.rows_read =
        earlier.rows_read > 0 ? earlier.rows_read : static_cast<std::size_t>(s_.time.size());
    out_.rows_skipped = earlier.rows_skipped;
    out_.rows_outside_window = earlier.rows_outside_window;
    if (!earlier.validated) FilterRows();
    RequireEnoughRows();
    StartXi();
    SplitAtGaps();
    EstimateDerivatives();
    AssembleXiDot();
    MeasuredInput();
    out_.axes = std::move(s_.axes);
    out_.time = std::move(s_.time);
    if (positions_ && options_.keep_positions) {
      out_.reference = std::move(s_.reference);
      out_.state = std::move(s_.state);
    }
    return std::move(out_);
  }

 private:
  // Positions (reference + state) or errors, m axes; default axis and
  // input names.
  void CheckSeries() {
    positions_ = Given(s_.reference) || Given(s_.state);
    if (positions_ && Given(s_.error)) {
      throw InputError(s_.source, 0, "", "give either reference + state or error, not both");
    }
    m_ = positions_ ? std::max(s_.reference.cols(), s_.state.cols()) : s_.error.cols();
    if (m_ == 0) {
      throw InputError(s_.source, 0, "", "no axes: give reference + state or error columns");
    }
    CheckShapes(s_, s_.time.size(), m_);
    if (s_.axes.empty()) {
      for (Eigen::Index k = 0; k < m_; ++k) s_.axes.push_back("axis" + std::to_string(k + 1));
    }
    if (s_.input_names.empty()) {
      for (Eigen::Index j = 0; j < s_.input.cols(); ++j)
        s_.input_names.push_back("input" + std::to_string(j + 1));
    }
  }

  // The first non-finite value of row i among the axis matrices and the
  // inputs: throws unless skip_bad_rows; returns whether one was found.
  bool BadCell(Eigen::Index i) const {
    const std::pair<const Eigen::MatrixXd*, const char*> value_matrices[] = {
        {&s_.reference, "reference"},
        {&s_.state, "state"},
        {&s_.error, "error"},
        {&s_.error_rate, "error_rate"},
        {&s_.error_accel, "error_accel"},
        {&s_.reference_rate, "reference_rate"},
        {&s_.reference_accel, "reference_accel"}};
    auto bad = [&](double v, const std::string& column) {
      if (std::isfinite(v)) return false;
      if (!options_.skip_bad_rows) {
        RowError(s_.source, i, column,
                 std::string(std::isnan(v) ? "NaN" : "infinite value") + ": " + Number(v));
      }
      return true;
    };
    for (const auto& [matrix, kind] : value_matrices) {
      if (!Given(*matrix)) continue;
      for (Eigen::Index k = 0; k < m_; ++k) {
        if (bad((*matrix)(i, k), AxisColumn(s_, kind, k))) return true;
      }
    }
    if (Given(s_.input)) {
      for (Eigen::Index k = 0; k < s_.input.cols(); ++k) {
        if (bad(s_.input(i, k), s_.input_names[static_cast<std::size_t>(k)])) return true;
      }
    }
    return false;
  }

  // Rows: time window, then bad cells (skipped or fatal), then ordering.
  void FilterRows() {
    const Eigen::Index n_in = s_.time.size();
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
    for (Eigen::Index i = 0; i < n_in; ++i) {
      const double t = s_.time[i];
      if (!std::isfinite(t)) {
        if (options_.skip_bad_rows) {
          drop(i);
          ++out_.rows_skipped;
          continue;
        }
        RowError(s_.source, i, "time", "not a finite time: " + Number(t));
      }
      if ((options_.from && t < *options_.from) || (options_.to && t > *options_.to)) {
        drop(i);
        ++out_.rows_outside_window;
        continue;
      }
      if (BadCell(i)) {
        drop(i);
        ++out_.rows_skipped;
        continue;
      }
      if (last_kept >= 0 && !(t > s_.time[last_kept])) {
        RowError(
            s_.source, i, "time",
            std::string(t == s_.time[last_kept] ? "repeated time stamp" : "time goes backwards") +
                ": " + Number(t) + " after " + Number(s_.time[last_kept]) +
                " (time must be strictly increasing)");
      }
      last_kept = i;
      if (dropped) keep.push_back(i);
    }
    if (dropped) KeepRows(keep, &s_);
  }

  [[noreturn]] void TooFew(const std::string& why) const {
    throw InputError(s_.source, 0, "",
                     "too few samples: " + std::to_string(s_.time.size()) + why +
                         ", need at least " +
                         std::to_string(std::max<Eigen::Index>(options_.min_samples,
                                                               MinSegmentSamples(kFitDegree))) +
                         " (min_samples = " + std::to_string(options_.min_samples) + ")");
  }

  void RequireEnoughRows() const {
    const Eigen::Index n = s_.time.size();
    if (n >= options_.min_samples && n >= MinSegmentSamples(kFitDegree)) return;
    std::string why = " row" + std::string(n == 1 ? "" : "s");
    if (static_cast<std::size_t>(n) < out_.rows_read) {
      why += " left of " + std::to_string(out_.rows_read);
    }
    if (out_.rows_outside_window > 0) why += " after the from/to window";
    if (out_.rows_skipped > 0)
      why += ", " + std::to_string(out_.rows_skipped) + " bad rows skipped";
    TooFew(why);
  }

  // ξ's storage: e in the left m columns (the error matrix itself, grown by
  // realloc). Its right half is written last (ė); until then it is the
  // scratch space of every median below, so no N-sized temporary is
  // allocated and page-faulted for them.
  void StartXi() {
    const Eigen::Index n = s_.time.size();
    if (positions_) {
      out_.xi.resize(n, 2 * m_);
      PrefaultForWrite(out_.xi.data(), sizeof(double) * static_cast<std::size_t>(out_.xi.size()));
      out_.xi.leftCols(m_) = s_.reference - s_.state;
    } else {
      out_.xi = std::move(s_.error);
      out_.xi.conservativeResize(n, 2 * m_);
      PrefaultForWrite(out_.xi.data() + n * m_, sizeof(double) * static_cast<std::size_t>(n * m_));
    }
  }

  double* Scratch() { return out_.xi.data() + s_.time.size() * m_; }  // n·m >= n - 1 doubles

  // Segments: a step longer than gap_factor x the median step is a gap;
  // segments too short for a fit are dropped.
  void SplitAtGaps() {
    const Eigen::Index n = s_.time.size();
    double* scratch = Scratch();
    for (Eigen::Index i = 1; i < n; ++i) scratch[i - 1] = s_.time[i] - s_.time[i - 1];
    median_step_ = Median(scratch, scratch + (n - 1));
    const double gap = options_.gap_factor * median_step_;
    std::vector<Segment> raw_segments;
    Eigen::Index begin = 0;
    for (Eigen::Index i = 1; i <= n; ++i) {
      if (i == n || s_.time[i] - s_.time[i - 1] > gap) {
        raw_segments.push_back({begin, i});
        begin = i;
      }
    }
    std::vector<Eigen::Index> keep_segments;
    const bool any_short = std::any_of(
        raw_segments.begin(), raw_segments.end(),
        [](const Segment& g) { return g.end - g.begin < MinSegmentSamples(kFitDegree); });
    Eigen::Index kept_samples = 0;
    for (const Segment& seg : raw_segments) {
      if (seg.end - seg.begin < MinSegmentSamples(kFitDegree)) {
        out_.samples_dropped_short_segments += static_cast<std::size_t>(seg.end - seg.begin);
        continue;
      }
      if (any_short) {
        for (Eigen::Index i = seg.begin; i < seg.end; ++i) keep_segments.push_back(i);
      }
      out_.segments.push_back({kept_samples, kept_samples + (seg.end - seg.begin)});
      kept_samples += seg.end - seg.begin;
    }
    if (out_.samples_dropped_short_segments == 0) return;
    KeepSamples(keep_segments, [&] {
      return " in segments of at least " + std::to_string(MinSegmentSamples(kFitDegree)) +
             " samples (" + std::to_string(out_.samples_dropped_short_segments) +
             " samples in shorter pieces between time gaps > " + Number(gap) + " dropped)";
    });
  }

  // Keeps the rows `keep` of the series and of ξ's e block (out_.segments
  // already index the kept rows); too few left is an error, `why()` saying
  // what was dropped.
  template <typename Why>
  void KeepSamples(const std::vector<Eigen::Index>& keep, const Why& why) {
    KeepRows(keep, &s_);
    Eigen::MatrixXd xi(static_cast<Eigen::Index>(keep.size()), 2 * m_);
    for (Eigen::Index i = 0; i < xi.rows(); ++i)
      xi.row(i).head(m_) = out_.xi.row(keep[static_cast<std::size_t>(i)]).head(m_);
    out_.xi = std::move(xi);
    if (s_.time.size() < options_.min_samples || out_.segments.empty()) TooFew(why());
  }

  double Window(const Eigen::Ref<const Eigen::MatrixXd>& y) const {
    return options_.smooth_seconds ? *options_.smooth_seconds
                                   : SelectWindow(s_.time, y, pieces_, kFitDegree, median_step_);
  }

  // The differentiator window of each axis (column of y, docs/data.md): the
  // user's smooth_seconds for all; windows kept from an earlier dataset
  // (LoadOptions::axis_smooth_seconds, the monitor); else each axis's own
  // ladder, or with `per_axis` false one shared window.
  Eigen::VectorXd Windows(const Eigen::Ref<const Eigen::MatrixXd>& y, bool per_axis) const {
    if (options_.smooth_seconds)
      return Eigen::VectorXd::Constant(y.cols(), *options_.smooth_seconds);
    const std::vector<double>& kept = options_.axis_smooth_seconds;
    if (static_cast<Eigen::Index>(kept.size()) == y.cols()) {
      return Eigen::Map<const Eigen::VectorXd>(kept.data(), y.cols());
    }
    if (!per_axis) return Eigen::VectorXd::Constant(y.cols(), Window(y));
    return SelectWindows(s_.time, y, pieces_, kFitDegree, median_step_);
  }

  // LoadOptions::resolution of axis k (0: none given).
  [[nodiscard]] double GivenResolution(Eigen::Index k) const {
    const std::vector<double>& r = options_.resolution;
    if (r.empty()) return 0;
    if (r.size() != 1 && r.size() != static_cast<std::size_t>(m_)) {
      throw InputError(out_.source, 0, "resolution",
                       "expected one value or one per axis (" + std::to_string(m_) + "), got " +
                           std::to_string(r.size()));
    }
    return r.size() == 1 ? r[0] : r[static_cast<std::size_t>(k)];
  }

  // QuantisationStep of the error on axis k, asked again without the
  // changes at setpoint steps that move its grid (MovesTheGrid) when the
  // series as a whole is on none.
  [[nodiscard]] double ErrorQuantum(Eigen::Index k) const {
    const auto e = out_.xi.col(k);
    const double q = QuantisationStep(e);
    if (q > 0 || e.size() < 3) return q;
    const auto changes = static_cast<std::size_t>(e.size() - 1);
    const auto change = [&](std::size_t i) {  // e[i] to e[i + 1]
      return std::abs(e[static_cast<Eigen::Index>(i) + 1] - e[static_cast<Eigen::Index>(i)]);
    };
    return QuantumWithoutGridMoves(
        changes,
        [&](std::size_t i) {
          return NeighbouredChange{change(i), i > 0 ? change(i - 1) : 0.0,
                                   i + 1 < changes ? change(i + 1) : 0.0};
        },
        changes);
  }

  // A jump less than one smoothing window after a segment's start (or
  // before its end) leaves a piece whose fit is one-sided over fewer samples
  // than the window: its ė, ë are mostly noise (a piece too short for any
  // fit even straddles the jump), and one such sample can dominate a
  // learner's mean loss and the fitted free motion. Those pieces are
  // dropped; returns whether any was. `window`: the one the fits would use.
  bool DropEdgePieces(const std::vector<Eigen::Index>& jumps_at, double window) {
    const Eigen::Index min_piece = MinSegmentSamples(kFitDegree);
    const Eigen::VectorXd& t = s_.time;
    std::vector<Segment> kept;  // per segment, the part between its edge pieces
    std::size_t next = 0;
    for (const Segment& seg : out_.segments) {
      Eigen::Index head = seg.begin;
      Eigen::Index tail = seg.end;
      const std::size_t first = next;
      while (next < jumps_at.size() && jumps_at[next] < seg.end) ++next;
      if (first < next) {
        // Only an isolated step: a staircase (a reference from a slower
        // planner) has no piece long enough to fit, wherever the log starts.
        const Eigen::Index i = jumps_at[first];
        const Eigen::Index after = first + 1 < next ? jumps_at[first + 1] : seg.end;
        if ((t[i] - t[seg.begin] < window || i - seg.begin < min_piece) && after - i >= min_piece)
          head = i;
        const Eigen::Index j = jumps_at[next - 1];
        const Eigen::Index before = first + 1 < next ? jumps_at[next - 2] : seg.begin;
        if ((t[seg.end - 1] - t[j] < window || seg.end - j < min_piece) && j - before >= min_piece)
          tail = j;
      }
      if (tail - head >= min_piece) kept.push_back({head, tail});
    }
    Eigen::Index kept_samples = 0;
    for (const Segment& k : kept) kept_samples += k.end - k.begin;
    if (kept_samples == s_.time.size()) return false;
    std::vector<Eigen::Index> keep;
    keep.reserve(static_cast<std::size_t>(kept_samples));
    out_.segments.clear();
    for (const Segment& k : kept) {
      const auto begin = static_cast<Eigen::Index>(keep.size());
      for (Eigen::Index i = k.begin; i < k.end; ++i) keep.push_back(i);
      out_.segments.push_back({begin, static_cast<Eigen::Index>(keep.size())});
    }
    out_.samples_dropped_at_jumps = static_cast<std::size_t>(s_.time.size() - kept_samples);
    KeepSamples(keep, [&] {
      return " after dropping " + std::to_string(out_.samples_dropped_at_jumps) +
             " samples between a segment's edge and a jump less than one smoothing window (" +
             Number(window) + ") from it";
    });
    return true;
  }

  // The derivatives to estimate and the noise floor per axis.
  void EstimateDerivatives() {
    // Fits never straddle a jump of the reference (a setpoint step makes e
    // jump while x stays continuous): the derivative there is one-sided.
    // The measurement's grid, per axis: the state's in positions mode (a
    // reference is a command; its steps are not measurement noise), else the
    // error's.
    std::vector<double> quanta(static_cast<std::size_t>(m_));
    for (Eigen::Index k = 0; k < m_; ++k) {
      const double given = GivenResolution(k);
      quanta[static_cast<std::size_t>(k)] =
          given > 0 ? given : (positions_ ? QuantisationStep(s_.state.col(k)) : ErrorQuantum(k));
    }
    const auto split = [&](std::vector<Eigen::Index>* jumps_at) {
      std::size_t count = 0;
      pieces_ = positions_ ? SplitAtJumps(s_.reference, out_.segments, nullptr, Scratch(), &count,
                                          jumps_at)
                           : SplitAtJumps(out_.xi.leftCols(m_), out_.segments, &quanta, Scratch(),
                                          &count, jumps_at);
      if (positions_) pieces_ = SplitAtKinks(s_.reference, pieces_, Scratch(), &out_.kinks);
      return count;
    };
    std::vector<Eigen::Index> jumps_at;
    out_.jumps = split(&jumps_at);
    const bool derivatives_given = !positions_ && Given(s_.error_rate) && Given(s_.error_accel);
    // The fits' windows, chosen once and kept unless samples are dropped
    // (then chosen again on what is kept: a merged jump looks like fast
    // motion to its selection). Each axis gets its own, but from errors with
    // given inputs all share one: an input is seen through the window of the
    // errors it drives (DifferentiateErrors).
    const bool per_axis = positions_ || !Given(s_.input);
    const auto choose = [&] {
      return positions_ ? Windows(s_.state, per_axis) : Windows(out_.xi.leftCols(m_), per_axis);
    };
    Eigen::VectorXd windows;  // empty: not chosen yet
    if (!derivatives_given && !jumps_at.empty()) {
      windows = choose();
      if (DropEdgePieces(jumps_at, windows.maxCoeff())) {
        jumps_at.clear();
        split(&jumps_at);
        windows.resize(0);
      }
    }
    out_.jump_starts = jumps_at;
    const auto error = out_.xi.leftCols(m_);
    out_.noise_std.resize(m_);
    if (positions_) {
      DifferentiatePositions(windows.size() > 0 ? windows : choose());
    } else if (derivatives_given) {
      // Nothing to differentiate: the noise floor comes from one local fit at
      // the narrowest window W0 = 2d·h (docs/data.md), on strided centres.
      const double window =
          options_.smooth_seconds ? *options_.smooth_seconds : 2.0 * kFitDegree * median_step_;
      out_.noise_std = ResidualNoiseStd(s_.time, error, pieces_, window, kFitDegree, kNoiseCentres);
      out_.smoothing_window = window;
      out_.axis_windows.assign(static_cast<std::size_t>(m_), window);
    } else {
      DifferentiateErrors(windows.size() > 0 ? windows : choose());
    }
    // Noise floor per axis: never below the quantisation noise q/sqrt(12) of
    // the inputs.
    for (Eigen::Index k = 0; k < m_; ++k) {
      out_.noise_std[k] =
          std::max(out_.noise_std[k], quanta[static_cast<std::size_t>(k)] / std::sqrt(12.0));
    }
    // With ė given but not ë, ë is the derivative of the given ė, fitted on
    // its own window.
    if (Given(s_.error_rate) && !Given(s_.error_accel)) {
      accel_from_rate_ =
          FitLocalPolynomial(s_.time, s_.error_rate, pieces_, Window(s_.error_rate), kFitDegree)
              .first;
    }
  }

  // Positions mode: the state and the reference are differentiated
  // separately, each on a window matched to its own noise (a commanded
  // reference is usually noise-free and needs the narrowest window; a window
  // tuned for a noisy state would blur the onset of a move). ė = ṙ − ẋ.
  // One column is fitted at a time, straight into the dataset's own columns
  // (ẋ into ξ's ė, ẍ into ξ̇'s ë, the residuals into ξ̇'s ė until it is
  // written; ṙ, r̈ into the input's layout): no N x m fit matrices.
  void DifferentiatePositions(const Eigen::VectorXd& windows) {
    const Eigen::Index n = s_.time.size();
    RecordWindows(windows);
    out_.xi_dot.resize(n, 2 * m_);
    PrefaultForWrite(out_.xi_dot.data(),
                     sizeof(double) * static_cast<std::size_t>(out_.xi_dot.size()));
    for (Eigen::Index k = 0; k < m_; ++k) {
      FitOutput fit;
      fit.stride = n;
      fit.first = out_.xi.col(m_ + k).data();
      fit.second = out_.xi_dot.col(m_ + k).data();
      fit.residual = out_.xi_dot.col(k).data();
      FitLocalPolynomialInto(s_.time, s_.state.col(k), pieces_, windows[k], kFitDegree, fit);
      out_.noise_std[k] = RobustStdInPlace(fit.residual, fit.residual + n);
    }
    if (!options_.keep_positions) s_.state.resize(0, 0);
    const bool fit_reference = !Given(s_.reference_rate) || !Given(s_.reference_accel);
    double ref_window = 0;
    if (fit_reference) {
      const double narrowest = 2.0 * kFitDegree * median_step_;
      const Eigen::VectorXd ref_noise =
          ResidualNoiseStd(s_.time, s_.reference, pieces_, narrowest, kFitDegree, kNoiseCentres);
      const bool noisy =
          (ref_noise.array() >
           1e-9 * (s_.reference.cwiseAbs().colwise().maxCoeff().transpose().array() + 1e-300))
              .any();
      ref_window = noisy ? SelectWindow(s_.time, s_.reference, pieces_, kFitDegree, median_step_)
                         : narrowest;
      out_.reference_window = ref_window;
    }
    motion_.resize(n, 2 * m_);  // ṙ_1..ṙ_m, r̈_1..r̈_m: the input's layout
    PrefaultForWrite(motion_.data(), sizeof(double) * static_cast<std::size_t>(motion_.size()));
    reference_scale_.resize(m_);
    for (Eigen::Index k = 0; k < m_; ++k) {
      if (fit_reference) {
        FitOutput fit;
        fit.stride = n;
        fit.first = motion_.col(k).data();
        fit.second = motion_.col(m_ + k).data();
        FitLocalPolynomialInto(s_.time, s_.reference.col(k), pieces_, ref_window, kFitDegree, fit);
      }
      if (Given(s_.reference_rate)) motion_.col(k) = s_.reference_rate.col(k);
      if (Given(s_.reference_accel)) motion_.col(m_ + k) = s_.reference_accel.col(k);
      out_.xi.col(m_ + k) = motion_.col(k) - out_.xi.col(m_ + k);               // ė = ṙ − ẋ
      out_.xi_dot.col(m_ + k) = motion_.col(m_ + k) - out_.xi_dot.col(m_ + k);  // ë = r̈ − ẍ
      reference_scale_[k] = s_.reference.col(k).cwiseAbs().maxCoeff();
    }
    s_.reference_rate.resize(0, 0);
    s_.reference_accel.resize(0, 0);
    if (!options_.keep_positions) s_.reference.resize(0, 0);
  }

  void DifferentiateErrors(const Eigen::VectorXd& windows) {
    const auto error = out_.xi.leftCols(m_);
    RecordWindows(windows);
    // Each axis on its own window; axes that share one are fitted together
    // (the local weights are then computed once per sample).
    const Eigen::Index n = s_.time.size();
    const bool shared = windows.minCoeff() == windows.maxCoeff();
    fit_.first.setZero(n, m_);
    fit_.second.setZero(n, m_);
    std::vector<double> residual(static_cast<std::size_t>(n * m_));
    for (Eigen::Index k = 0; k < (shared ? 1 : m_); ++k) {
      FitOutput fit;
      fit.stride = n;
      fit.first = fit_.first.col(k).data();
      fit.second = fit_.second.col(k).data();
      fit.residual = residual.data() + k * n;
      FitLocalPolynomialInto(s_.time, error.middleCols(shared ? 0 : k, shared ? m_ : 1), pieces_,
                             windows[k], kFitDegree, fit);
    }
    for (Eigen::Index k = 0; k < m_; ++k) {
      out_.noise_std[k] = RobustStdInPlace(residual.data() + k * n, residual.data() + (k + 1) * n);
    }
    const double window = windows.maxCoeff();
    // The estimated ë is the local fit's: smooth(A ξ + B w). A given input
    // is seen through the same window (all axes share it then), so the two
    // stay consistent at the onset of a move (an exact r̈ jumps where the
    // fitted ë ramps).
    if (Given(s_.input) && !Given(s_.error_rate)) {
      s_.input = FitLocalPolynomial(s_.time, s_.input, pieces_, window, kFitDegree).value;
    }
  }

  // Per axis and the widest: the verifier's evidence and lag rules read the
  // widest (samples that share it share noise on some axis).
  void RecordWindows(const Eigen::VectorXd& windows) {
    out_.axis_windows.assign(windows.data(), windows.data() + windows.size());
    out_.smoothing_window = windows.maxCoeff();
  }

  // ξ = [e; ė], ξ̇ = [ė; ë]; a given ė becomes ξ̇'s storage (grown by
  // realloc, like ξ above), so it is not copied twice.
  void AssembleXiDot() {
    const Eigen::Index n = s_.time.size();
    if (positions_) {  // ė and ë are in place (DifferentiatePositions)
      out_.xi_dot.leftCols(m_) = out_.xi.rightCols(m_);
      return;
    }
    const bool rate_given = Given(s_.error_rate);
    out_.xi.rightCols(m_) = rate_given ? s_.error_rate : fit_.first;
    const auto half = sizeof(double) * static_cast<std::size_t>(n * m_);
    if (rate_given) {
      out_.xi_dot = std::move(s_.error_rate);
      out_.xi_dot.conservativeResize(n, 2 * m_);
      PrefaultForWrite(out_.xi_dot.data() + n * m_, half);
    } else {
      out_.xi_dot.resize(n, 2 * m_);
      PrefaultForWrite(out_.xi_dot.data(), 2 * half);
      out_.xi_dot.leftCols(m_) = out_.xi.rightCols(m_);
    }
    if (Given(s_.error_accel)) {
      out_.xi_dot.rightCols(m_) = s_.error_accel;
      s_.error_accel.resize(0, 0);
    } else if (rate_given) {
      out_.xi_dot.rightCols(m_) = accel_from_rate_;
    } else {
      out_.xi_dot.rightCols(m_) = fit_.second;
    }
  }

  // The measured input w: the reference's rate and acceleration on every
  // axis whose reference moves (a constant or stepped reference gives w = 0
  // there: its steps are resets of e, not inputs), then the given inputs.
  void MeasuredInput() {
    const Eigen::Index n = s_.time.size();
    std::vector<Eigen::Index> moving;
    if (positions_) {
      const double span = s_.time[n - 1] - s_.time[0];
      for (Eigen::Index k = 0; k < m_; ++k) {
        const double motion = motion_.col(k).cwiseAbs().maxCoeff() * span +
                              0.5 * motion_.col(m_ + k).cwiseAbs().maxCoeff() * span * span;
        const double scale = reference_scale_[k] + out_.xi.col(k).cwiseAbs().maxCoeff();
        if (motion > 1e-8 * scale && motion > 0) moving.push_back(k);
      }
    }
    for (Eigen::Index k : moving)
      out_.input_names.push_back(s_.axes[static_cast<std::size_t>(k)] + ".rate");
    for (Eigen::Index k : moving)
      out_.input_names.push_back(s_.axes[static_cast<std::size_t>(k)] + ".accel");
    const Eigen::Index given = Given(s_.input) ? s_.input.cols() : 0;
    if (given == 0 && static_cast<Eigen::Index>(moving.size()) == m_) {
      out_.input = std::move(motion_);  // every axis moves: already the input's layout
      return;
    }
    const auto p = static_cast<Eigen::Index>(2 * moving.size()) + given;
    out_.input.resize(n, p);
    Eigen::Index col = 0;
    for (Eigen::Index k : moving) out_.input.col(col++) = motion_.col(k);
    for (Eigen::Index k : moving) out_.input.col(col++) = motion_.col(m_ + k);
    motion_.resize(0, 0);
    for (Eigen::Index j = 0; j < given; ++j) {
      out_.input.col(col++) = s_.input.col(j);
      out_.input_names.push_back(s_.input_names[static_cast<std::size_t>(j)]);
    }
  }

  RawSeries s_;
  const LoadOptions& options_;
  Dataset out_;
  bool positions_ = true;
  Eigen::Index m_ = 0;
  double median_step_ = 0;
  std::vector<Segment> pieces_;      // the segments split at jumps: no fit straddles one
  LocalFit fit_;                     // ė, ë as estimated (error mode)
  Eigen::MatrixXd motion_;           // positions mode: ṙ_1..ṙ_m, r̈_1..r̈_m
  Eigen::VectorXd reference_scale_;  // positions mode: largest |r| per axis
  Eigen::MatrixXd accel_from_rate_;  // ė given, ë not
};

}  // namespace

Dataset BuildDataset(RawSeries s, const LoadOptions& options, const RowCounts& earlier) {
  CheckOptions(options, s.source);
  return DatasetBuilder(std::move(s), options).Build(earlier);
}

}  // namespace data

Dataset MakeDataset(const RawSeries& series, const LoadOptions& options) {
  return data::BuildDataset(series, options);
}

}  // namespace lyapcert
