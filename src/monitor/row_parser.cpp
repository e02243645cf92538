#include "monitor/row_parser.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <utility>

#include "data/csv_format.h"
#include "lyapcert/error.h"

namespace lyapcert::monitor {
namespace {

using data::DelimiterName;
using data::SplitFields;
using data::Trim;

bool EndsWith(std::string_view text, std::string_view suffix) {
  return text.size() > suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

}  // namespace

int RowLayout::width() const {
  if (positions) return 2 * axes;
  return axes * (1 + (has_rate ? 1 : 0) + (has_accel ? 1 : 0));
}

bool ParseFinite(std::string_view cell, char delimiter, double* value) {
  return data::ParseCell(cell, delimiter, value) == data::Cell::kOk;
}

RowParser::RowParser(ColumnSpec columns, char delimiter, std::string source_label)
    : columns_(std::move(columns)),
      requested_delimiter_(delimiter),
      source_(std::move(source_label)) {}

void RowParser::Restart() {
  expect_header_ = true;
  has_last_time_ = false;
}

void RowParser::Malformed(std::string message) {
  error_ = source_ + ":" + std::to_string(line_number_) + ": " + std::move(message);
}

void RowParser::ParseHeader(std::string_view line) {
  // A header that fails (a missing column) must not leave half of itself
  // behind: a numeric line after a restart keeps the previous header, and
  // its time index must still point into the previous layout.
  const char delimiter = delimiter_;
  const int time_index = time_index_;
  std::vector<int> slots = slots_;
  std::vector<double> constants = constants_;
  std::vector<std::string> slot_names = slot_names_;
  try {
    ParseHeaderFields(line);
  } catch (...) {
    delimiter_ = delimiter;
    time_index_ = time_index;
    slots_ = std::move(slots);
    constants_ = std::move(constants);
    slot_names_ = std::move(slot_names);
    throw;
  }
}

namespace {

// The columns as the simulator writes them: <axis>_ref,<axis> pairs, else
// <axis>_err columns (both empty if neither).
ColumnSpec DetectColumns(ColumnSpec spec, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    if (EndsWith(name, "_ref")) {
      const std::string axis = name.substr(0, name.size() - 4);
      if (data::FindColumn(names, axis, "", 0) >= 0) {
        spec.reference.push_back(name);
        spec.state.push_back(axis);
      }
    }
  }
  if (spec.reference.empty()) {
    for (const std::string& name : names) {
      if (EndsWith(name, "_err")) spec.error.push_back(name);
    }
  }
  return spec;
}

}  // namespace

void RowParser::ParseHeaderFields(std::string_view line) {
  delimiter_ = requested_delimiter_ != '\0' ? requested_delimiter_ : data::SniffDelimiter(line);
  const std::vector<std::string> names = data::SplitHeader(line, delimiter_);
  if (names.size() < 2) {
    throw InputError(source_, line_number_, "",
                     "header '" + data::Shown(line) + "' has fewer than two columns (delimiter " +
                         DelimiterName(delimiter_) + ")");
  }
  auto find = [&](const std::string& name) {
    return data::FindColumn(names, name, source_, line_number_);
  };
  auto require = [&](const std::string& name, const char* role) -> int {
    const int index = find(name);
    if (index < 0) {
      throw InputError(source_, line_number_, name,
                       std::string("no such ") + role +
                           " column; available columns: " + data::AvailableColumns(names));
    }
    return index;
  };

  // Time column: given, or the first conventional name (data::FindTimeColumn).
  if (!columns_.time.empty()) {
    time_index_ = require(columns_.time, "time");
  } else {
    time_index_ = data::FindTimeColumn(names);
    if (time_index_ < 0) {
      throw InputError(source_, line_number_, "", data::NoTimeColumnMessage(names));
    }
  }

  ColumnSpec spec = columns_;
  const bool given = !spec.reference.empty() || !spec.state.empty() || !spec.error.empty();
  if (!given) {
    spec = DetectColumns(std::move(spec), names);
    if (spec.reference.empty() && spec.error.empty()) {
      throw InputError(source_, line_number_, "",
                       "cannot tell the columns from header '" + data::Shown(line) +
                           "': give the reference and state columns or the error columns");
    }
  }

  RowLayout layout;
  slots_.clear();
  constants_.clear();
  slot_names_.clear();
  auto add_column = [&](const std::string& name, const char* role) {
    slots_.push_back(require(name, role));
    constants_.push_back(0);
    slot_names_.push_back(name);
  };
  if (!spec.error.empty()) {
    if (!spec.reference.empty() || !spec.state.empty()) {
      throw InputError("", 0, "",
                       "give either reference and state columns or error columns, not both");
    }
    layout.positions = false;
    layout.axes = static_cast<int>(spec.error.size());
    layout.has_rate = !spec.error_rate.empty();
    layout.has_accel = !spec.error_accel.empty();
    if ((layout.has_rate && spec.error_rate.size() != spec.error.size()) ||
        (layout.has_accel && spec.error_accel.size() != spec.error.size())) {
      throw InputError("", 0, "",
                       "error_rate and error_accel need one column per error column (" +
                           std::to_string(spec.error.size()) + ")");
    }
    for (const std::string& name : spec.error) {
      add_column(name, "error");
      layout.axis_names.push_back(EndsWith(name, "_err") ? name.substr(0, name.size() - 4) : name);
    }
    for (const std::string& name : spec.error_rate) add_column(name, "error rate");
    for (const std::string& name : spec.error_accel) add_column(name, "error acceleration");
  } else {
    if (spec.reference.size() != spec.state.size() || spec.state.empty()) {
      throw InputError("", 0, "",
                       "reference and state need the same number of columns (got " +
                           std::to_string(spec.reference.size()) + " and " +
                           std::to_string(spec.state.size()) + ")");
    }
    layout.positions = true;
    layout.axes = static_cast<int>(spec.state.size());
    // A reference entry that is not a column but a number is a constant setpoint.
    for (const std::string& name : spec.reference) {
      double constant = 0;
      if (find(name) < 0 && ParseFinite(name, ',', &constant)) {
        slots_.push_back(-1);
        constants_.push_back(constant);
        slot_names_.push_back(name);
      } else {
        add_column(name, "reference");
      }
    }
    for (const std::string& name : spec.state) {
      add_column(name, "state");
      layout.axis_names.push_back(name);
    }
  }
  layout_changed_ = has_header_ && !(layout == layout_);
  layout_ = std::move(layout);
  field_count_ = names.size();
  values_.assign(static_cast<std::size_t>(layout_.width()), 0.0);
  has_header_ = true;
}

RowParser::Result RowParser::Feed(std::string_view line) {
  ++line_number_;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
  if (Trim(line).empty()) return Result::kSkipped;
  if (expect_header_) {
    expect_header_ = false;
    // A restarted stream normally repeats its header; one that starts with a
    // numeric row keeps the previous header.
    double probe = 0;
    SplitFields(line, delimiter_, &fields_);
    const bool numeric = !fields_.empty() && ParseFinite(fields_.front(), delimiter_, &probe);
    if (!has_header_ || !numeric) {
      ParseHeader(line);
      return Result::kHeader;
    }
  }
  SplitFields(line, delimiter_, &fields_);
  if (fields_.size() != field_count_) {
    Malformed("expected " + std::to_string(field_count_) + " fields, got " +
              std::to_string(fields_.size()));
    return Result::kMalformed;
  }
  double t = 0;
  const std::string_view time_cell = fields_[static_cast<std::size_t>(time_index_)];
  if (!ParseFinite(time_cell, delimiter_, &t)) {
    Malformed("time value '" + data::Shown(Trim(time_cell)) + "' is not a finite number");
    return Result::kMalformed;
  }
  for (std::size_t k = 0; k < slots_.size(); ++k) {
    if (slots_[k] < 0) {
      values_[k] = constants_[k];
      continue;
    }
    const std::string_view cell = fields_[static_cast<std::size_t>(slots_[k])];
    if (!ParseFinite(cell, delimiter_, &values_[k])) {
      Malformed("column '" + data::Shown(slot_names_[k]) + "': value '" + data::Shown(Trim(cell)) +
                "' is not a finite number");
      return Result::kMalformed;
    }
  }
  if (has_last_time_ && !(t > last_time_)) {
    Malformed("time " + data::Shown(Trim(time_cell)) +
              " does not increase (previous row had a later or equal time)");
    return Result::kMalformed;
  }
  time_ = t;
  last_time_ = t;
  has_last_time_ = true;
  return Result::kRow;
}

}  // namespace lyapcert::monitor
