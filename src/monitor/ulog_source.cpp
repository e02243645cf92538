// The monitor's source for a PX4 ULog file: the series the columns name,
// aligned as LoadLog aligns them (each state sample with the latest sample
// at or before it of every other series), handed out as CSV lines (a
// header, then one row per state sample) to the same row parser as a CSV
// log. A ULog is read whole when the monitor starts: it is replayed, not
// followed while it grows (docs/monitor.md).
#include <cstdio>

#include "data/ulog_table.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"
#include "monitor/source.h"

namespace lyapcert::monitor {
namespace {

class UlogSource final : public LineSource {
 public:
  UlogSource(data::UlogTable table, std::vector<std::string> names)
      : table_(std::move(table)), names_(std::move(names)) {}

  Event Next(std::string* line, int /*timeout_ms*/) override {
    if (row_ < 0) {
      *line = "time";
      for (const std::string& name : names_) *line += "," + name;
      ++row_;
      return Event::kLine;
    }
    const auto i = static_cast<std::size_t>(row_);
    if (i >= table_.time.size()) return Event::kEnd;
    char cell[32];
    std::snprintf(cell, sizeof cell, "%.17g", table_.time[i]);
    *line = cell;
    for (std::size_t k = 0; k < names_.size(); ++k) {
      std::snprintf(cell, sizeof cell, ",%.17g", table_.columns[column_[k]][i]);
      *line += cell;
    }
    ++row_;
    return Event::kLine;
  }

  [[nodiscard]] bool Backlog() const override {
    return static_cast<std::size_t>(row_ + 1) < table_.time.size();
  }

  // Request k of the table behind each name of the header.
  std::vector<std::size_t> column_;

 private:
  data::UlogTable table_;
  std::vector<std::string> names_;
  long row_ = -1;
};

}  // namespace

std::unique_ptr<LineSource> OpenUlogSource(const std::string& path, const ColumnSpec& c) {
  if (!c.time.empty()) {
    throw InputError(path, 0, "",
                     "a ULog file is timed by each topic's timestamp field; --time is for CSV");
  }
  if (c.state.empty() && c.error.empty()) {
    throw InputError(path, 0, "", "no axes: give reference + state series or error series");
  }
  std::vector<data::UlogRequest> requests;
  requests.push_back({!c.state.empty() ? c.state[0] : c.error[0], false});
  for (const auto* names : {&c.state, &c.reference, &c.error, &c.error_rate, &c.error_accel,
                            &c.reference_rate, &c.reference_accel, &c.input}) {
    for (const auto& name : *names) requests.push_back({name, names == &c.reference});
  }
  data::UlogTable table = data::ReadUlogTable(path, requests);
  // One header field per distinct series name (constants stay in the spec).
  std::vector<std::string> names;
  std::vector<std::size_t> column;
  for (std::size_t k = 1; k < requests.size(); ++k) {
    if (table.constants[k]) continue;
    bool seen = false;
    for (const auto& n : names) seen = seen || n == requests[k].name;
    if (seen) continue;
    names.push_back(requests[k].name);
    column.push_back(k);
  }
  auto source = std::make_unique<UlogSource>(std::move(table), std::move(names));
  source->column_ = std::move(column);
  return source;
}

}  // namespace lyapcert::monitor
