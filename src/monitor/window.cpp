#include "monitor/window.h"

#include <cmath>
#include <cstdlib>

#include "data/build.h"

namespace lyapcert::monitor {

RingWindow::RingWindow(int width, std::size_t capacity)
    : width_(width), capacity_(capacity), times_(capacity), values_(capacity * width) {
  if (width < 1 || capacity < 1) std::abort();
}

bool RingWindow::Push(double time, const std::vector<double>& values) {
  if (static_cast<int>(values.size()) != width_) std::abort();
  bool overwrote = false;
  if (size_ == capacity_) {
    head_ = (head_ + 1) % capacity_;
    --size_;
    overwrote = true;
  }
  const std::size_t slot = Slot(size_);
  times_[slot] = time;
  for (int k = 0; k < width_; ++k) values_[slot * width_ + k] = values[k];
  ++size_;
  return overwrote;
}

void RingWindow::DropBefore(double oldest) {
  while (size_ > 0 && times_[head_] < oldest) {
    head_ = (head_ + 1) % capacity_;
    --size_;
  }
}

double RingWindow::front_time() const { return times_[head_]; }
double RingWindow::back_time() const { return times_[Slot(size_ - 1)]; }
double RingWindow::time(std::size_t i) const { return times_[Slot(i)]; }
double RingWindow::value(std::size_t i, int k) const { return values_[Slot(i) * width_ + k]; }

RawSeries RingWindow::ToSeries(const RowLayout& layout, const std::string& source) const {
  if (layout.width() != width_) std::abort();
  RawSeries series;
  series.source = source;
  series.axes = layout.axis_names;
  const auto n = static_cast<Eigen::Index>(size_);
  const int m = layout.axes;
  series.time.resize(n);
  auto fill = [&](Eigen::MatrixXd* target, int first) {
    target->resize(n, m);
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::size_t slot = Slot(static_cast<std::size_t>(i));
      for (int k = 0; k < m; ++k) (*target)(i, k) = values_[slot * width_ + first + k];
    }
  };
  for (Eigen::Index i = 0; i < n; ++i) series.time(i) = times_[Slot(static_cast<std::size_t>(i))];
  if (layout.positions) {
    fill(&series.reference, 0);
    fill(&series.state, m);
  } else {
    fill(&series.error, 0);
    int next = m;
    if (layout.has_rate) {
      fill(&series.error_rate, next);
      next += m;
    }
    if (layout.has_accel) fill(&series.error_accel, next);
  }
  return series;
}

void ResolutionTracker::Push(const RowLayout& layout, const std::vector<double>& values) {
  const auto m = static_cast<std::size_t>(layout.axes);
  const std::size_t first = layout.positions ? m : 0;  // the state's values, or the error's
  if (changes_.size() != m) Clear();                   // other columns: another sensor
  errors_ = !layout.positions;
  if (last_.size() != m) {
    changes_.resize(m);
    dropped_at_.resize(m, 0);
    last_.assign(values.begin() + static_cast<std::ptrdiff_t>(first),
                 values.begin() + static_cast<std::ptrdiff_t>(first + m));
    return;
  }
  ++steps_;
  for (std::size_t a = 0; a < m; ++a) {
    const double x = values[first + a];
    const double d = std::abs(x - last_[a]);
    last_[a] = x;
    if (!(d > 0) || !std::isfinite(d)) continue;
    changes_[a].push_back({d, steps_});
    if (changes_[a].size() > capacity_) {
      dropped_at_[a] = changes_[a].front().step;
      changes_[a].pop_front();
    }
  }
}

void ResolutionTracker::NewStream() { last_.clear(); }

void ResolutionTracker::Clear() {
  changes_.clear();
  dropped_at_.clear();
  last_.clear();
  steps_ = 0;
}

std::vector<double> ResolutionTracker::Resolution() const {
  std::vector<double> out;
  for (std::size_t a = 0; a < changes_.size(); ++a) {
    const std::deque<Change>& kept = changes_[a];
    // The steps the kept changes stand for: all since the newest dropped one.
    const std::size_t steps = steps_ - dropped_at_[a];
    const auto each_change = [&](const auto& visit) {
      for (const Change& c : kept) visit(c.size);
    };
    double q = data::QuantumOfChanges(each_change, steps);
    if (q == 0 && errors_) {
      // A neighbouring step without a kept change held the value.
      q = data::QuantumWithoutGridMoves(
          kept.size(),
          [&](std::size_t i) {
            const double before =
                i > 0 && kept[i - 1].step + 1 == kept[i].step ? kept[i - 1].size : 0.0;
            const double after = i + 1 < kept.size() && kept[i + 1].step == kept[i].step + 1
                                     ? kept[i + 1].size
                                     : 0.0;
            return data::NeighbouredChange{kept[i].size, before, after};
          },
          steps);
    }
    out.push_back(q);
  }
  return out;
}

}  // namespace lyapcert::monitor
