#include "report/decimate.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace lyapcert::report {

namespace {

std::vector<Eigen::Index> SortedUnique(std::vector<Eigen::Index> indexes) {
  std::sort(indexes.begin(), indexes.end());
  indexes.erase(std::unique(indexes.begin(), indexes.end()), indexes.end());
  return indexes;
}

void AppendKept(const std::vector<bool>& keep, Eigen::Index n, std::vector<Eigen::Index>* out) {
  for (Eigen::Index i = 0; i < std::min<Eigen::Index>(n, static_cast<Eigen::Index>(keep.size()));
       ++i) {
    if (keep[static_cast<std::size_t>(i)]) out->push_back(i);
  }
}

}  // namespace

std::vector<Eigen::Index> DecimateMinMax(const Eigen::VectorXd& time, const Eigen::MatrixXd& series,
                                         int buckets, const std::vector<bool>& keep) {
  const Eigen::Index n = time.size();
  assert(series.rows() == n);
  std::vector<Eigen::Index> out;
  if (n == 0) return out;
  const Eigen::Index k = series.cols();
  buckets = std::max(buckets, 1);
  if (n <= 2 * (k + 1) * static_cast<Eigen::Index>(buckets)) {
    out.resize(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) out[static_cast<std::size_t>(i)] = i;
    return out;
  }
  const double t0 = time(0);
  const double span = time(n - 1) - t0;
  out.reserve(static_cast<std::size_t>(buckets) * static_cast<std::size_t>(2 * k + 2));
  // Time is strictly increasing, so every bucket is a contiguous index range.
  Eigen::Index begin = 0;
  while (begin < n) {
    const int bucket =
        span > 0 ? std::min(buckets - 1, static_cast<int>((time(begin) - t0) / span * buckets))
                 : buckets - 1;
    const double bucket_end = t0 + span * (bucket + 1) / buckets;
    Eigen::Index end = begin + 1;
    while (end < n && (bucket == buckets - 1 || time(end) < bucket_end)) ++end;
    out.push_back(begin);
    out.push_back(end - 1);
    for (Eigen::Index c = 0; c < k; ++c) {
      Eigen::Index lo = -1, hi = -1;
      double lo_value = std::numeric_limits<double>::infinity();
      double hi_value = -std::numeric_limits<double>::infinity();
      for (Eigen::Index i = begin; i < end; ++i) {
        const double v = series(i, c);
        if (!std::isfinite(v)) continue;
        if (v < lo_value) lo_value = v, lo = i;
        if (v > hi_value) hi_value = v, hi = i;
      }
      if (lo >= 0) out.push_back(lo);
      if (hi >= 0) out.push_back(hi);
    }
    begin = end;
  }
  AppendKept(keep, n, &out);
  return SortedUnique(std::move(out));
}

std::vector<Eigen::Index> DecimateGrid(const Eigen::VectorXd& x, const Eigen::VectorXd& y,
                                       const Eigen::VectorXd& priority, int cells,
                                       const std::vector<bool>& keep) {
  const Eigen::Index n = x.size();
  assert(y.size() == n && priority.size() == n);
  std::vector<Eigen::Index> out;
  cells = std::max(cells, 1);
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  double y_lo = x_lo, y_hi = -x_lo;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(x(i)) || !std::isfinite(y(i))) continue;
    x_lo = std::min(x_lo, x(i)), x_hi = std::max(x_hi, x(i));
    y_lo = std::min(y_lo, y(i)), y_hi = std::max(y_hi, y(i));
  }
  if (x_lo > x_hi) {  // nothing finite
    AppendKept(keep, n, &out);
    return SortedUnique(std::move(out));
  }
  const double x_span = x_hi > x_lo ? x_hi - x_lo : 1.0;
  const double y_span = y_hi > y_lo ? y_hi - y_lo : 1.0;
  const auto cell_of = [cells](double v, double lo, double span) {
    return std::clamp(static_cast<int>((v - lo) / span * cells), 0, cells - 1);
  };
  std::vector<Eigen::Index> best(static_cast<std::size_t>(cells) * static_cast<std::size_t>(cells),
                                 -1);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(x(i)) || !std::isfinite(y(i))) continue;
    const std::size_t cell =
        static_cast<std::size_t>(cell_of(x(i), x_lo, x_span)) * static_cast<std::size_t>(cells) +
        static_cast<std::size_t>(cell_of(y(i), y_lo, y_span));
    Eigen::Index& b = best[cell];
    // NaN priorities lose against any number but still mark the cell.
    if (b < 0 || priority(i) > priority(b) || (std::isnan(priority(b)) && !std::isnan(priority(i))))
      b = i;
  }
  for (Eigen::Index b : best) {
    if (b >= 0) out.push_back(b);
  }
  AppendKept(keep, n, &out);
  return SortedUnique(std::move(out));
}

}  // namespace lyapcert::report
