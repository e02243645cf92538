#include "monitor/row_parser.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <utility>

#include "lyapcert/error.h"

namespace lyapcert::monitor {
namespace {

std::string Lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

bool EndsWith(std::string_view text, std::string_view suffix) {
  return text.size() > suffix.size() && text.substr(text.size() - suffix.size()) == suffix;
}

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  return text;
}

std::string DelimiterName(char delimiter) {
  return delimiter == '\t' ? std::string("tab") : std::string(1, delimiter);
}

}  // namespace

int RowLayout::width() const {
  if (positions) return 2 * axes;
  return axes * (1 + (has_rate ? 1 : 0) + (has_accel ? 1 : 0));
}

void SplitFields(std::string_view line, char delimiter, std::vector<std::string_view>* fields) {
  fields->clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t end = line.find(delimiter, start);
    std::string_view field = Trim(
        line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (field.size() >= 2 && field.front() == '"' && field.back() == '"') {
      field = field.substr(1, field.size() - 2);
    }
    fields->push_back(field);
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
}

char SniffDelimiter(std::string_view header) {
  const std::array<char, 3> candidates = {',', ';', '\t'};
  char best = ',';
  std::ptrdiff_t best_count = 0;
  for (char c : candidates) {
    const auto count = std::count(header.begin(), header.end(), c);
    if (count > best_count) {
      best = c;
      best_count = count;
    }
  }
  return best;
}

bool ParseFinite(std::string_view text, double* value) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  return ec == std::errc() && ptr == end && std::isfinite(*value);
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

int FindColumn(const std::vector<std::string>& names, const std::string& name) {
  const auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

// The first conventional time name, else the first name starting with
// "time" (case-insensitive); -1 if none.
int ConventionalTimeColumn(const std::vector<std::string>& names) {
  static const std::array<std::string_view, 8> kTimeNames = {
      "time", "t", "timestamp", "time (s)", "time_s", "time[s]", "seconds", "sec"};
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string lower = Lower(names[i]);
    for (std::string_view candidate : kTimeNames) {
      if (lower == candidate) return static_cast<int>(i);
    }
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (Lower(names[i]).rfind("time", 0) == 0) return static_cast<int>(i);
  }
  return -1;
}

// The columns as the simulator writes them: <axis>_ref,<axis> pairs, else
// <axis>_err columns (both empty if neither).
ColumnSpec DetectColumns(ColumnSpec spec, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    if (EndsWith(name, "_ref")) {
      const std::string axis = name.substr(0, name.size() - 4);
      if (FindColumn(names, axis) >= 0) {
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
  delimiter_ = requested_delimiter_ != '\0' ? requested_delimiter_ : SniffDelimiter(line);
  SplitFields(line, delimiter_, &fields_);
  std::vector<std::string> names(fields_.begin(), fields_.end());
  if (names.size() < 2) {
    throw InputError(source_, line_number_, "",
                     "header '" + std::string(line) + "' has fewer than two columns (delimiter " +
                         DelimiterName(delimiter_) + ")");
  }
  auto find = [&](const std::string& name) { return FindColumn(names, name); };
  auto require = [&](const std::string& name, const char* role) -> int {
    const int index = find(name);
    if (index < 0) {
      throw InputError(source_, line_number_, name,
                       std::string("no ") + role + " column '" + name + "' in header '" +
                           std::string(line) + "'");
    }
    return index;
  };

  // Time column: given, or the first conventional name.
  if (!columns_.time.empty()) {
    time_index_ = require(columns_.time, "time");
  } else {
    time_index_ = ConventionalTimeColumn(names);
    if (time_index_ < 0) {
      throw InputError(source_, line_number_, "",
                       "no time column in header '" + std::string(line) +
                           "' (name it time, t or timestamp, or name it in columns.time)");
    }
  }

  ColumnSpec spec = columns_;
  const bool given = !spec.reference.empty() || !spec.state.empty() || !spec.error.empty();
  if (!given) {
    spec = DetectColumns(std::move(spec), names);
    if (spec.reference.empty() && spec.error.empty()) {
      throw InputError(source_, line_number_, "",
                       "cannot tell the columns from header '" + std::string(line) +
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
      if (find(name) < 0 && ParseFinite(name, &constant)) {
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
  if (has_header_ && !(layout == layout_)) {
    throw InputError(
        source_, line_number_, "",
        "header '" + std::string(line) + "' after a restart has other columns than the first one");
  }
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
    const bool numeric = !fields_.empty() && ParseFinite(fields_.front(), &probe);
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
  if (!ParseFinite(fields_[static_cast<std::size_t>(time_index_)], &t)) {
    Malformed("time value '" + std::string(fields_[static_cast<std::size_t>(time_index_)]) +
              "' is not a finite number");
    return Result::kMalformed;
  }
  for (std::size_t k = 0; k < slots_.size(); ++k) {
    if (slots_[k] < 0) {
      values_[k] = constants_[k];
      continue;
    }
    const std::string_view cell = fields_[static_cast<std::size_t>(slots_[k])];
    if (!ParseFinite(cell, &values_[k])) {
      Malformed("column '" + slot_names_[k] + "': value '" + std::string(cell) +
                "' is not a finite number");
      return Result::kMalformed;
    }
  }
  if (has_last_time_ && !(t > last_time_)) {
    Malformed("time " + std::string(fields_[static_cast<std::size_t>(time_index_)]) +
              " does not increase (previous row had a later or equal time)");
    return Result::kMalformed;
  }
  time_ = t;
  last_time_ = t;
  has_last_time_ = true;
  return Result::kRow;
}

}  // namespace lyapcert::monitor
