// The sliding window: a ring buffer of rows with a fixed capacity, so memory
// stays bounded over days of input.
#pragma once

#include <cstddef>
#include <deque>
#include <string>
#include <vector>

#include "lyapcert/dataset.h"
#include "monitor/row_parser.h"

namespace lyapcert::monitor {

class RingWindow {
 public:
  /// `width` values per row; at most `capacity` rows (≥ 1).
  RingWindow(int width, std::size_t capacity);

  /// Appends a row (time strictly after back_time()). When full, the oldest
  /// row is overwritten; returns true then.
  bool Push(double time, const std::vector<double>& values);
  /// Drops rows with time < `oldest`.
  void DropBefore(double oldest);
  void Clear() { head_ = size_ = 0; }

  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] std::size_t capacity() const { return capacity_; }
  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] double front_time() const;
  [[nodiscard]] double back_time() const;
  [[nodiscard]] double time(std::size_t i) const;  ///< i-th oldest
  [[nodiscard]] double value(std::size_t i, int k) const;

  /// The window as raw series for MakeDataset, in `layout`.
  [[nodiscard]] RawSeries ToSeries(const RowLayout& layout, const std::string& source) const;

 private:
  [[nodiscard]] std::size_t Slot(std::size_t i) const { return (head_ + i) % capacity_; }

  int width_;
  std::size_t capacity_;
  std::vector<double> times_;
  std::vector<double> values_;  // capacity x width, row-major
  std::size_t head_ = 0;        // slot of the oldest row
  std::size_t size_ = 0;
};

/// The measurement's resolution per axis, from the changes of the measured
/// value (the state, or the error without a reference) over the stream so
/// far, not just the window: a sensor that mostly holds one level (ADS-B
/// altitude in cruise) changes too rarely inside one window to show its
/// grid (docs/monitor.md). Keeps the last `capacity` changes per axis.
class ResolutionTracker {
 public:
  explicit ResolutionTracker(std::size_t capacity = 4096) : capacity_(capacity) {}

  void Push(const RowLayout& layout, const std::vector<double>& values);
  /// A new stream of the same columns (a rotated file, a new connection):
  /// no change is counted across the boundary.
  void NewStream();
  /// Forget everything (the stream's clock went back: a new run).
  void Clear();
  /// Per axis, data::QuantisationStep's rule on the kept changes (0: none seen);
  /// for an error series again without the steps that move its grid
  /// (data::MovesTheGrid), as MakeDataset does.
  [[nodiscard]] std::vector<double> Resolution() const;

 private:
  struct Change {
    double size;
    std::size_t step;  // index of the step it happened on
  };
  std::size_t capacity_;
  std::vector<std::deque<Change>> changes_;
  std::vector<std::size_t> dropped_at_;  // step of the newest change dropped (0: none)
  std::vector<double> last_;
  std::size_t steps_ = 0;  // steps seen (rows − 1)
  bool errors_ = false;    // an error series (no reference): its grid may move at a step
};

}  // namespace lyapcert::monitor
