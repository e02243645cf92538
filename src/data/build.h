// lyapcert — the path shared by LoadCsv and MakeDataset: validation,
// segmentation, differentiation, noise estimate.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "lyapcert/dataset.h"

namespace lyapcert::data {

/// Degree of the local polynomial fits (documented in docs/data.md).
inline constexpr int kFitDegree = 3;

/// Throws InputError (naming `source`) for invalid options.
void CheckOptions(const LoadOptions& options, const std::string& source);

/// Rows already read and dropped by a caller that filters while streaming.
struct RowCounts {
  std::size_t rows_read = 0;  // 0: the series' own length
  std::size_t rows_skipped = 0;
  std::size_t rows_outside_window = 0;
  // The caller has checked every row: finite, inside from/to, strictly
  // increasing time (BuildDataset then skips that pass).
  bool validated = false;
};

/// Validates, windows and segments the series, then estimates the missing
/// derivatives and the noise floor. Rows are named "row k" (1-based) in
/// messages. `earlier` counts rows a streaming caller already dropped.
Dataset BuildDataset(RawSeries series, const LoadOptions& options, const RowCounts& earlier = {});

/// Maps the pages of [data, data + bytes) for writing in one system call
/// (Linux MADV_POPULATE_WRITE) instead of one page fault per page on first
/// touch, which costs ≈ 12 µs per 4 KiB page on virtual machines such as the
/// benchmark machine (docs/data.md). Small or unsupported: does nothing.
void PrefaultForWrite(void* data, std::size_t bytes);

/// The grid's step q: the smallest change between consecutive samples, or
/// its half, third or quarter (the largest that fits), when (almost) every
/// change is a whole multiple of q; 0 when the series is not quantised.
double QuantisationStep(const Eigen::Ref<const Eigen::VectorXd>& x);

/// The rule of QuantisationStep on the non-zero |changes| of a series of
/// `steps` consecutive differences, wherever they are kept (the monitor
/// keeps them beyond its window). `each_change(visit)` calls visit(d) for
/// every change d > 0, and may be called up to five times.
template <typename EachChange>
double QuantumOfChanges(const EachChange& each_change, std::size_t steps) {
  // Quantised: this share of the changes are whole multiples of the
  // smallest (within kTolerance of the ratio).
  constexpr double kQuantisedShare = 0.99;
  constexpr double kTolerance = 1e-6;
  constexpr std::size_t kMinChanges = 20;
  constexpr int kMaxFraction = 4;
  double q = std::numeric_limits<double>::infinity();
  std::size_t count = 0;
  each_change([&](double d) {
    q = std::min(q, d);
    ++count;
  });
  // A handful of changes is no evidence of a grid in a signal that moves.
  // A measured signal that repeats its value exactly is another matter: no
  // sensor with noise does that, so it is held on a grid (ADS-B altitude in
  // cruise: trap 12) whose step is at most its smallest change — taken as
  // the step, the largest (most cautious) floor the log allows. Hence the
  // evidence asked for is a count (kMinChanges), or a signal that mostly
  // repeats itself: at least 5 changes on at most half of the steps, or any
  // change on at most a tenth of 20 steps or more. Every change must then be
  // on the grid. (Applied to the state or the error, never to a reference,
  // whose setpoint steps are commands.)
  const double n_steps = static_cast<double>(steps);
  const auto n_changes = static_cast<double>(count);
  const bool holds_levels = (count >= 5 && n_changes <= 0.5 * n_steps) ||
                            (count >= 1 && steps >= 20 && n_changes <= 0.1 * n_steps);
  if (count < kMinChanges && !holds_levels) return 0;
  // The grid's step may be a fraction of the smallest change: a signal that
  // moves by at least two quanta per sample (an aircraft descending through
  // 25 ft levels at 50-350 ft per ADS-B position) has no change of one.
  const double share = count < kMinChanges ? 1.0 : kQuantisedShare;
  const double allowed_misses = (1 - share) * static_cast<double>(count);
  for (int fraction = 1; fraction <= kMaxFraction; ++fraction) {
    const double step = q / fraction;
    double misses = 0;
    each_change([&](double d) {
      if (misses > allowed_misses) return;  // decided: a continuous series fails at once
      const double ratio = d / step;
      if (!(ratio < 1e6 && std::abs(ratio - std::round(ratio)) <= kTolerance * ratio)) ++misses;
    });
    if (misses <= allowed_misses) return step;
  }
  return 0.0;
}

/// Whether a change d between consecutive samples of an error series is a
/// setpoint step that moves its grid: e = r − x of a quantised x is on x's
/// grid shifted by r, so a step of r by other than whole quanta moves it.
/// Such a change is 5 times both neighbouring changes (`before`, `after`;
/// 0 where the series held its value; SplitAtJumps' neighbour rule, whose
/// size rule needs the grid) and not a whole multiple of the `smallest`
/// change. QuantumOfChanges is then asked again without those changes
/// (ADS-B altitude from errors, trap 12); a series on no grid has its other
/// changes off it as well.
inline bool MovesTheGrid(double d, double before, double after, double smallest) {
  constexpr double kNeighbourMultiple = 5;
  constexpr double kTolerance = 1e-6;  // QuantumOfChanges'
  const double ratio = d / smallest;
  const bool on_grid = std::abs(ratio - std::round(ratio)) <= kTolerance * ratio;
  return d > kNeighbourMultiple * std::max(before, after) && !on_grid;
}

/// One change between consecutive samples and its neighbouring changes (0
/// where the series held its value); d = 0 is a held value, no change.
struct NeighbouredChange {
  double d = 0, before = 0, after = 0;
};

/// QuantumOfChanges of an error series, asked again without the changes that
/// move its grid (MovesTheGrid); 0 when none does. `change_at(i)`, i in
/// [0, count), gives each NeighbouredChange (and may be called several
/// times); `steps` as for QuantumOfChanges. MakeDataset and the monitor's
/// ResolutionTracker both ask this when the whole series is on no grid.
template <typename ChangeAt>
double QuantumWithoutGridMoves(std::size_t count, const ChangeAt& change_at, std::size_t steps) {
  double smallest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < count; ++i) {
    const double d = change_at(i).d;
    if (d > 0) smallest = std::min(smallest, d);
  }
  std::vector<char> moves(count, 0);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const NeighbouredChange c = change_at(i);
    if (c.d > 0 && MovesTheGrid(c.d, c.before, c.after, smallest)) {
      moves[i] = 1;
      ++moved;
    }
  }
  if (moved == 0) return 0.0;
  const auto each_other = [&](const auto& visit) {
    for (std::size_t i = 0; i < count; ++i) {
      const double d = moves[i] ? 0.0 : change_at(i).d;
      if (d > 0) visit(d);
    }
  };
  return QuantumOfChanges(each_other, steps - std::min(steps, moved));
}

}  // namespace lyapcert::data
