// Incremental CSV row parser for streams: header first, then rows one line
// at a time. Unlike the batch loader it never fails on a data row: a bad row
// is reported to the caller, who counts and skips it.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "lyapcert/dataset.h"

namespace lyapcert::monitor {

/// How the parsed columns map to a row's values.
struct RowLayout {
  bool positions = true;   ///< reference/state (else error mode)
  int axes = 0;            ///< m
  bool has_rate = false;   ///< error mode: error_rate columns present
  bool has_accel = false;  ///< error mode: error_accel columns present
  std::vector<std::string> axis_names;

  /// Values per row: positions 2m (ref, state); error m (+m rate, +m accel).
  [[nodiscard]] int width() const;
  [[nodiscard]] bool operator==(const RowLayout& other) const = default;
};

class RowParser {
 public:
  enum class Result { kHeader, kRow, kSkipped, kMalformed };

  RowParser(ColumnSpec columns, char delimiter, std::string source_label);

  /// Parses one line (without its '\n'; a trailing '\r' and a leading BOM are
  /// dropped). The first non-blank line of a stream is its header: a header
  /// that does not hold the columns throws InputError (file, line, value).
  /// Afterwards: kRow fills time() and values(); kMalformed fills error();
  /// blank lines give kSkipped.
  Result Feed(std::string_view line);

  /// A new stream begins (rotation, truncation, new connection): the next
  /// line is a header again; the last time stamp is forgotten.
  void Restart();

  [[nodiscard]] bool has_header() const { return has_header_; }
  /// After a kHeader: true when that header has other columns (another
  /// layout, other axes) than the stream's previous one.
  [[nodiscard]] bool layout_changed() const { return layout_changed_; }
  [[nodiscard]] const RowLayout& layout() const { return layout_; }
  [[nodiscard]] double time() const { return time_; }
  [[nodiscard]] const std::vector<double>& values() const { return values_; }
  [[nodiscard]] const std::string& error() const { return error_; }
  [[nodiscard]] std::size_t line_number() const { return line_number_; }
  [[nodiscard]] char delimiter() const { return delimiter_; }

 private:
  // All or nothing: a header that throws leaves the previous one in force.
  void ParseHeader(std::string_view line);
  void ParseHeaderFields(std::string_view line);
  void Malformed(std::string message);

  ColumnSpec columns_;
  char requested_delimiter_;
  char delimiter_ = ',';
  std::string source_;
  bool has_header_ = false;
  bool layout_changed_ = false;
  bool expect_header_ = true;
  std::size_t line_number_ = 0;
  std::size_t field_count_ = 0;
  int time_index_ = -1;
  // Per value slot: the field index, or -1 with a constant in constants_.
  std::vector<int> slots_;
  std::vector<double> constants_;
  std::vector<std::string> slot_names_;
  RowLayout layout_;
  double time_ = 0;
  bool has_last_time_ = false;
  double last_time_ = 0;
  std::vector<double> values_;
  std::string error_;
  std::vector<std::string_view> fields_;
};

/// A cell of a data row as a finite number, by the CSV rule every reader
/// shares (data::ParseCell: blanks, quotes, '+', a decimal comma when the
/// delimiter is not a comma); false on anything else (NaN, Inf, empty).
[[nodiscard]] bool ParseFinite(std::string_view cell, char delimiter, double* value);

}  // namespace lyapcert::monitor
