// Streaming CSV reader: one pass over the bytes (hashed as they are read),
// keeping only the cells of the columns in use.
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "data/build.h"
#include "data/sha256.h"
#include "lyapcert/error.h"

namespace lyapcert {
namespace data {
namespace {

// Read block: large enough that read() calls cost nothing, small enough that
// its first-touch page faults do not show on small files.
constexpr std::size_t kBlockBytes = 1 << 18;
constexpr std::size_t kShownValueChars = 40;
// Rows reserved at first; the columns then grow by doubling. Never from the
// file's apparent size: a sparse file (truncate -s 64G) or a device reports
// a size its rows do not have.
constexpr std::size_t kRowsForEstimate = 1024;
// Reader bounds (docs/data.md): a longer line or cell is an error, so a
// stream without line breaks (/dev/zero, a flood of bytes) never grows the
// buffer beyond ~2 x kMaxLineBytes.
constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;
constexpr std::size_t kMaxCellBytes = 4096;
// Columns named in a message about a missing column.
constexpr std::size_t kShownColumns = 20;

// Names recognised as the time column, compared after lower-casing and
// removing blanks.
constexpr std::string_view kTimeNames[] = {
    "time",         "t",       "timestamp", "time(s)",    "time[s]",      "time_s",
    "times",        "t(s)",    "t[s]",      "t_s",        "seconds",      "second",
    "secs",         "sec",     "time_sec",  "time_secs",  "timesec",      "timestamp_s",
    "timestamp(s)", "elapsed", "elapsed_s", "elapsed(s)", "elapsed_time", "time_elapsed",
    "sim_time",     "simtime"};

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

std::string_view Trim(std::string_view v) {
  while (!v.empty() && (IsBlank(v.front()) || v.front() == '\r')) v.remove_prefix(1);
  while (!v.empty() && (IsBlank(v.back()) || v.back() == '\r')) v.remove_suffix(1);
  return v;
}

std::string Lower(std::string_view v) {
  std::string out(v);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

std::string NormalisedName(std::string_view v) {
  std::string out;
  for (char c : Lower(v)) {
    if (!IsBlank(c)) out.push_back(c);
  }
  return out;
}

std::string Shown(std::string_view cell) {
  std::string out(cell.substr(0, kShownValueChars));
  if (cell.size() > kShownValueChars) out += "...";
  return out;
}

// Reads lines from a file in large blocks, hashing every byte.
class LineReader {
 public:
  LineReader(const std::string& path, Sha256* hash)
      : file_(std::fopen(path.c_str(), "rb"), &std::fclose),
        hash_(hash),
        buffer_(new char[kBlockBytes]),  // not zeroed: only the bytes read are touched
        capacity_(kBlockBytes) {
    if (!file_)
      throw InputError(path, 0, "", std::string("cannot open file: ") + std::strerror(errno));
    path_ = path;
  }

  // Next physical line without its line break; false at the end.
  bool Next(std::string_view* line) {
    for (;;) {
      const char* start = buffer_.get() + pos_;
      const void* newline = std::memchr(start, '\n', end_ - pos_);
      if (newline != nullptr) {
        const auto len = static_cast<std::size_t>(static_cast<const char*>(newline) - start);
        if (len > kMaxLineBytes) TooLong();
        *line = std::string_view(start, len);
        pos_ += len + 1;
        ++line_number_;
        terminated_ = true;
        return Strip(line);
      }
      if (end_ - pos_ > kMaxLineBytes) TooLong();
      if (eof_) {
        if (pos_ == end_) return false;
        *line = std::string_view(start, end_ - pos_);
        pos_ = end_;
        ++line_number_;
        terminated_ = false;
        return Strip(line);
      }
      Refill();
    }
  }

  // Whether the last line returned ended with a line break (false only for
  // a last line cut off at the end of the file).
  bool terminated() const { return terminated_; }

  std::size_t line_number() const { return line_number_; }
  // Bytes of the file consumed so far.
  std::size_t consumed() const { return read_before_ + pos_; }

 private:
  static bool Strip(std::string_view* line) {
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    return true;
  }

  void Refill() {
    // Keep the partial line, then read behind it (growing for long lines).
    const std::size_t rest = end_ - pos_;
    std::memmove(buffer_.get(), buffer_.get() + pos_, rest);
    read_before_ += pos_;
    pos_ = 0;
    end_ = rest;
    if (capacity_ - end_ < kBlockBytes / 2) {
      std::unique_ptr<char[]> bigger(new char[2 * capacity_]);
      std::memcpy(bigger.get(), buffer_.get(), end_);
      buffer_ = std::move(bigger);
      capacity_ *= 2;
    }
    const std::size_t got = std::fread(buffer_.get() + end_, 1, capacity_ - end_, file_.get());
    if (got > 0) {
      if (read_before_ == 0 && end_ == 0 && got >= 2) {
        const auto b0 = static_cast<unsigned char>(buffer_[0]);
        const auto b1 = static_cast<unsigned char>(buffer_[1]);
        utf16_ = (b0 == 0xff && b1 == 0xfe) || (b0 == 0xfe && b1 == 0xff);
      }
      const void* nul = utf16_ ? nullptr : std::memchr(buffer_.get() + end_, '\0', got);
      if (nul != nullptr) Binary(static_cast<const char*>(nul));
      hash_->Update(buffer_.get() + end_, got);
    }
    end_ += got;
    if (got == 0) {
      if (std::ferror(file_.get())) throw InputError(path_, line_number_, "", "read error");
      eof_ = true;
    }
  }

  [[noreturn]] void TooLong() const {
    throw InputError(path_, line_number_ + 1, "",
                     "line longer than " + std::to_string(kMaxLineBytes) +
                         " bytes (the reader's bound): not a CSV log, or a line break is missing");
  }

  // A NUL byte: binary data (a sparse or preallocated file, /dev/zero), not
  // text. Located by counting the line breaks before it.
  [[noreturn]] void Binary(const char* nul) const {
    std::size_t line = line_number_ + 1;
    const char* line_start = buffer_.get() + pos_;
    for (const char* c = line_start; c < nul; ++c) {
      if (*c == '\n') {
        ++line;
        line_start = c + 1;
      }
    }
    throw InputError(path_, line, "",
                     "NUL byte at byte " + std::to_string(nul - line_start + 1) +
                         " of the line: binary data, not a text CSV (a sparse, preallocated or "
                         "truncated file?)");
  }

  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_;
  std::string path_;
  bool terminated_ = true;
  bool utf16_ = false;
  Sha256* hash_;
  std::unique_ptr<char[]> buffer_;
  std::size_t capacity_ = 0;
  std::size_t pos_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;
  std::size_t line_number_ = 0;
  std::size_t read_before_ = 0;  // bytes dropped from the front of buffer_
};

// Splits a header line honouring double quotes ("a ""b""" -> a "b").
std::vector<std::string> SplitHeader(std::string_view line, char delimiter) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  bool was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field.push_back('"');
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field.push_back(c);
      }
    } else if (c == '"' && Trim(field).empty()) {
      quoted = true;
      was_quoted = true;
      field.clear();
    } else if (c == delimiter) {
      fields.push_back(was_quoted ? field : std::string(Trim(field)));
      field.clear();
      was_quoted = false;
    } else if (!(was_quoted && IsBlank(c))) {
      field.push_back(c);
    }
  }
  fields.push_back(was_quoted ? field : std::string(Trim(field)));
  return fields;
}

char SniffDelimiter(std::string_view header) {
  std::size_t comma = 0, semicolon = 0, tab = 0;
  bool quoted = false;
  for (char c : header) {
    if (c == '"') quoted = !quoted;
    if (quoted) continue;
    comma += c == ',';
    semicolon += c == ';';
    tab += c == '\t';
  }
  if (tab > comma && tab >= semicolon) return '\t';
  if (semicolon > comma) return ';';
  return ',';
}

std::string AvailableColumns(const std::vector<std::string>& header) {
  std::string out;
  for (std::size_t i = 0; i < header.size() && i < kShownColumns; ++i) {
    out += (out.empty() ? "'" : ", '") + Shown(header[i]) + "'";
  }
  if (header.size() > kShownColumns) {
    out += " and " + std::to_string(header.size() - kShownColumns) + " more";
  }
  return out;
}

// Delimiters in [p, end) outside double quotes.
std::size_t CountDelimiters(const char* p, const char* end, char delimiter) {
  std::size_t n = 0;
  bool quoted = false;
  for (; p < end; ++p) {
    if (*p == '"') quoted = !quoted;
    n += !quoted && *p == delimiter;
  }
  return n;
}

// A header name or a used cell longer than kMaxCellBytes.
void CheckCellLength(std::string_view cell, const std::string& path, std::size_t line,
                     const std::string& column) {
  if (cell.size() > kMaxCellBytes) {
    throw InputError(path, line, column,
                     "cell of " + std::to_string(cell.size()) + " bytes, longer than " +
                         std::to_string(kMaxCellBytes) + " (the reader's bound): '" + Shown(cell) +
                         "'");
  }
}

enum class Cell { kOk, kEmpty, kNotNumber, kNaN, kInfinite };

// Parses one cell as a double; accepts surrounding blanks and quotes, a
// leading '+', and a decimal comma when the delimiter is not a comma.
Cell ParseCell(std::string_view cell, char delimiter, double* value) {
  cell = Trim(cell);
  if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"') {
    cell = Trim(cell.substr(1, cell.size() - 2));
  }
  if (cell.empty()) return Cell::kEmpty;
  if (cell.front() == '+') cell.remove_prefix(1);
  const char* first = cell.data();
  const char* last = first + cell.size();
  auto [ptr, ec] = std::from_chars(first, last, *value);
  char copy[64];
  if (ptr != last && ec == std::errc() && delimiter != ',' && *ptr == ',' &&
      cell.size() < sizeof(copy)) {
    std::memcpy(copy, first, cell.size());
    std::replace(copy, copy + cell.size(), ',', '.');
    auto retry = std::from_chars(copy, copy + cell.size(), *value);
    ptr = first + (retry.ptr - copy);
    ec = retry.ec;
  }
  if (ec == std::errc::result_out_of_range && cell.size() < sizeof(copy)) {
    // Overflow becomes ±HUGE_VAL (rejected below), underflow 0 or subnormal.
    std::memcpy(copy, first, cell.size());
    copy[cell.size()] = '\0';
    char* end = nullptr;
    *value = std::strtod(copy, &end);
    ptr = first + (end - copy);
    ec = std::errc();
  }
  if (ec != std::errc() || ptr != last) return Cell::kNotNumber;
  if (std::isnan(*value)) return Cell::kNaN;
  if (std::isinf(*value)) return Cell::kInfinite;
  return Cell::kOk;
}

std::string CellMessage(Cell kind, std::string_view cell) {
  switch (kind) {
    case Cell::kEmpty:
      return "empty cell";
    case Cell::kNotNumber:
      return "not a number: '" + Shown(Trim(cell)) + "'";
    case Cell::kNaN:
      return "NaN value: '" + Shown(Trim(cell)) + "'";
    case Cell::kInfinite:
      return "infinite value: '" + Shown(Trim(cell)) + "'";
    case Cell::kOk:
      break;
  }
  return "";
}

// One column of the file that is read: its field index and values. The
// values are stored as a 1 x capacity matrix: Eigen grows and shrinks that
// shape by realloc (conservativeResize keeps the rows), and reshaping it to
// N x 1 (resize, same size) keeps the values, so a column becomes a matrix
// of the dataset without a copy and growth does not re-touch its pages.
struct Slot {
  std::size_t field = 0;
  std::string name;
  Eigen::MatrixXd values;  // 1 x capacity
  int uses = 0;            // axis quantities still to take their values from here
};

// Where an axis quantity comes from: a slot or a constant.
struct Source {
  int slot = -1;
  double constant = 0;
};

class Resolver {
 public:
  Resolver(const std::string& path, std::size_t header_line, std::vector<std::string> header)
      : path_(path), line_(header_line), header_(std::move(header)) {}

  // Field index of `name` (exact, else unique case-insensitive match), or -1.
  int Find(const std::string& name) const {
    const std::string_view wanted = Trim(name);
    int found = -1;
    for (std::size_t f = 0; f < header_.size(); ++f) {
      if (header_[f] != wanted) continue;
      if (found >= 0) {
        throw InputError(path_, line_, std::string(wanted),
                         "column name appears twice in the header (fields " +
                             std::to_string(found + 1) + " and " + std::to_string(f + 1) + ")");
      }
      found = static_cast<int>(f);
    }
    if (found >= 0) return found;
    const std::string lower = Lower(wanted);
    int matches = 0;
    for (std::size_t f = 0; f < header_.size(); ++f) {
      if (Lower(header_[f]) == lower) {
        found = static_cast<int>(f);
        ++matches;
      }
    }
    return matches == 1 ? found : -1;
  }

  int Require(const std::string& name, const char* role) {
    const int field = Find(name);
    if (field < 0) {
      throw InputError(path_, line_, name,
                       std::string("no such ") + role +
                           " column; available columns: " + AvailableColumns(header_));
    }
    return SlotFor(static_cast<std::size_t>(field));
  }

  int TimeSlot(const std::string& name) {
    if (!name.empty()) return Require(name, "time");
    for (std::string_view candidate : kTimeNames) {
      for (std::size_t f = 0; f < header_.size(); ++f) {
        if (NormalisedName(header_[f]) == candidate) return SlotFor(f);
      }
    }
    throw InputError(path_, line_, "",
                     "no time column found (looked for time, t, timestamp, 'Time (s)', time_s, "
                     "seconds, ...; name it explicitly); available columns: " +
                         AvailableColumns(header_));
  }

  // A reference entry: a column, or else a number literal (constant setpoint).
  Source Reference(const std::string& name) {
    if (Find(name) < 0) {
      double value = 0;
      if (ParseCell(name, ',', &value) == Cell::kOk) return {-1, value};
    }
    return {Require(name, "reference"), 0};
  }

  std::vector<Slot>& slots() { return slots_; }

 private:
  int SlotFor(std::size_t field) {
    for (std::size_t s = 0; s < slots_.size(); ++s) {
      if (slots_[s].field == field) return static_cast<int>(s);
    }
    slots_.push_back({field, header_[field], {}, 0});
    return static_cast<int>(slots_.size()) - 1;
  }

  std::string path_;
  std::size_t line_;
  std::vector<std::string> header_;
  std::vector<Slot> slots_;
};

void CheckSpec(const std::string& path, const ColumnSpec& c) {
  const bool positions = !c.reference.empty() || !c.state.empty();
  if (positions && !c.error.empty()) {
    throw InputError(path, 0, "",
                     "give either reference + state columns or error columns, not both");
  }
  if (!positions && c.error.empty()) {
    throw InputError(path, 0, "", "no axes: give reference + state columns or error columns");
  }
  auto same = [&](const std::vector<std::string>& a, const char* an,
                  const std::vector<std::string>& b, const char* bn) {
    if (a.size() != b.size()) {
      throw InputError(path, 0, "",
                       std::to_string(a.size()) + " " + an + " column(s) but " +
                           std::to_string(b.size()) + " " + bn + " column(s); give one per axis");
    }
  };
  if (positions) {
    same(c.reference, "reference", c.state, "state");
    if (!c.error_rate.empty() || !c.error_accel.empty()) {
      throw InputError(path, 0, "", "error_rate / error_accel columns need error columns");
    }
    if (!c.reference_rate.empty()) same(c.state, "state", c.reference_rate, "reference_rate");
    if (!c.reference_accel.empty()) same(c.state, "state", c.reference_accel, "reference_accel");
  } else {
    if (!c.reference_rate.empty() || !c.reference_accel.empty()) {
      throw InputError(path, 0, "",
                       "reference_rate / reference_accel columns need reference + state columns; "
                       "with error columns give the reference's motion as input columns");
    }
    if (!c.error_rate.empty()) same(c.error, "error", c.error_rate, "error_rate");
    if (!c.error_accel.empty()) same(c.error, "error", c.error_accel, "error_accel");
  }
}

}  // namespace
}  // namespace data

Dataset LoadCsv(const std::string& path, const ColumnSpec& columns, const LoadOptions& options) {
  using data::Cell;
  data::CheckOptions(options, path);
  data::CheckSpec(path, columns);
  data::Sha256 hash;
  data::LineReader reader(path, &hash);

  // Header: the first non-blank line.
  std::string_view line;
  bool have_header = false;
  bool first_line = true;
  while (reader.Next(&line)) {
    if (first_line) {
      first_line = false;
      if (line.size() >= 2 &&
          ((line[0] == '\xff' && line[1] == '\xfe') || (line[0] == '\xfe' && line[1] == '\xff'))) {
        throw InputError(path, 1, "", "UTF-16 text is not supported; save the file as UTF-8");
      }
      if (line.substr(0, 3) == "\xef\xbb\xbf") line.remove_prefix(3);
    }
    if (!data::Trim(line).empty()) {
      have_header = true;
      break;
    }
  }
  if (!have_header) throw InputError(path, 0, "", "empty file: no header line");
  const std::size_t header_line = reader.line_number();
  const char delimiter = options.delimiter != '\0' ? options.delimiter : data::SniffDelimiter(line);
  std::vector<std::string> header = data::SplitHeader(line, delimiter);
  for (std::size_t f = 0; f < header.size(); ++f) {
    data::CheckCellLength(header[f], path, header_line, "field " + std::to_string(f + 1));
  }
  const std::size_t header_fields = header.size();
  data::Resolver resolver(path, header_line, std::move(header));

  const int time_slot = resolver.TimeSlot(columns.time);
  const bool positions = !columns.state.empty();
  std::vector<data::Source> reference, state, error, rate, accel, ref_rate, ref_accel, input;
  for (std::size_t k = 0; k < columns.reference.size(); ++k) {
    reference.push_back(resolver.Reference(columns.reference[k]));
    state.push_back({resolver.Require(columns.state[k], "state"), 0});
  }
  for (const auto& name : columns.error) error.push_back({resolver.Require(name, "error"), 0});
  for (const auto& name : columns.error_rate)
    rate.push_back({resolver.Require(name, "error_rate"), 0});
  for (const auto& name : columns.error_accel)
    accel.push_back({resolver.Require(name, "error_accel"), 0});
  for (const auto& name : columns.reference_rate)
    ref_rate.push_back({resolver.Require(name, "reference_rate"), 0});
  for (const auto& name : columns.reference_accel)
    ref_accel.push_back({resolver.Require(name, "reference_accel"), 0});
  for (const auto& name : columns.input) input.push_back({resolver.Require(name, "input"), 0});

  // Field index -> slot (or -1), and the last field needed on each row.
  std::vector<data::Slot>& slots = resolver.slots();
  std::size_t last_field = 0;
  for (const auto& s : slots) last_field = std::max(last_field, s.field);
  std::vector<int> slot_of_field(last_field + 1, -1);
  for (std::size_t s = 0; s < slots.size(); ++s)
    slot_of_field[slots[s].field] = static_cast<int>(s);
  std::vector<std::string_view> cells(slots.size());
  std::vector<double> row(slots.size());
  // Fast path: a used cell that is a plain number directly followed by the
  // delimiter or the line end is parsed while splitting (one pass, no
  // trimming). Anything else (blanks, quotes, '+', decimal commas, NaN, Inf,
  // overflow, garbage) takes the general path, which owns every message.
  // Only for delimiters that cannot occur inside a number.
  const bool fast_delimiter =
      delimiter == ',' || delimiter == ';' || delimiter == '\t' || delimiter == '|';
  std::vector<char> parsed(slots.size());
  Eigen::Index kept = 0;  // rows stored in every slot
  // The time column is kept as a vector (the dataset's time stamps).
  Eigen::VectorXd times;
  auto grow = [&](Eigen::Index capacity) {
    const auto fresh =
        sizeof(double) * static_cast<std::size_t>(std::max<Eigen::Index>(0, capacity - kept));
    times.conservativeResize(capacity);
    if (capacity > kept) data::PrefaultForWrite(times.data() + kept, fresh);
    for (std::size_t s = 0; s < slots.size(); ++s) {
      if (static_cast<int>(s) == time_slot) continue;
      slots[s].values.conservativeResize(1, capacity);
      if (capacity > kept) data::PrefaultForWrite(slots[s].values.data() + kept, fresh);
    }
  };
  grow(static_cast<Eigen::Index>(data::kRowsForEstimate));

  std::size_t rows_read = 0, rows_skipped = 0, rows_outside = 0;
  bool have_time = false;
  double last_time = 0;
  std::size_t last_time_line = 0;
  while (reader.Next(&line)) {
    if (data::Trim(line).empty()) continue;
    ++rows_read;
    const std::size_t line_no = reader.line_number();
    // Split up to the last needed field; quoted fields may hold delimiters.
    const char* p = line.data();
    const char* const end = p + line.size();
    std::size_t field = 0;
    bool ragged = false;
    bool line_done = false;
    for (; field <= last_field; ++field) {
      if (line_done) {
        ragged = true;
        break;
      }
      const int slot = slot_of_field[field];
      const char* cell_end = nullptr;
      if (slot >= 0) parsed[static_cast<std::size_t>(slot)] = 0;
      if (slot >= 0 && fast_delimiter && p < end &&
          ((*p >= '0' && *p <= '9') || *p == '-' || *p == '.')) {
        double v = 0;
        const auto [ptr, ec] = std::from_chars(p, end, v);
        if (ec == std::errc() && (ptr == end || *ptr == delimiter) && std::isfinite(v)) {
          row[static_cast<std::size_t>(slot)] = v;
          parsed[static_cast<std::size_t>(slot)] = 1;
          cell_end = ptr;
        }
      }
      if (cell_end != nullptr) {
        // parsed on the fast path; cell_end is at the delimiter or line end
      } else if (p < end && *p == '"') {
        const char* q = p + 1;
        while (q < end && !(*q == '"' && (q + 1 == end || q[1] != '"'))) q += (*q == '"') ? 2 : 1;
        const void* d =
            q < end ? std::memchr(q, delimiter, static_cast<std::size_t>(end - q)) : nullptr;
        cell_end = d ? static_cast<const char*>(d) : end;
      } else {
        const void* d =
            p < end ? std::memchr(p, delimiter, static_cast<std::size_t>(end - p)) : nullptr;
        cell_end = d ? static_cast<const char*>(d) : end;
      }
      if (slot >= 0) {
        cells[static_cast<std::size_t>(slot)] =
            std::string_view(p, static_cast<std::size_t>(cell_end - p));
        data::CheckCellLength(cells[static_cast<std::size_t>(slot)], path, line_no,
                              slots[static_cast<std::size_t>(slot)].name);
      }
      if (cell_end == end) {
        line_done = true;
      } else {
        p = cell_end + 1;
      }
    }
    // Fields of the row: those split above, plus the rest of the line
    // (delimiters outside quotes), counted only when something is left.
    std::size_t fields = field;
    if (!ragged && !line_done) fields += 1 + data::CountDelimiters(p, end, delimiter);
    // A last line without a line break is a row cut off (a disconnect, a
    // writer still writing) when it is short of the header's fields or its
    // last cell is empty or ends in '.': never data (docs/data.md). It is
    // counted among the skipped rows.
    if (!reader.terminated()) {
      const std::string_view trimmed = data::Trim(line);
      if (fields < header_fields ||
          (!trimmed.empty() && (trimmed.back() == '.' || trimmed.back() == delimiter))) {
        ++rows_skipped;
        continue;
      }
    }
    if (fields > header_fields && !options.allow_extra_fields) {
      throw InputError(path, line_no, "",
                       std::to_string(fields) + " fields but the header has " +
                           std::to_string(header_fields) +
                           (delimiter == ',' ? " (a decimal comma, like 99,9856, in a "
                                               "comma-delimited file?)"
                                             : "") +
                           "; allow_extra_fields ignores extra fields");
    }
    if (ragged) {
      if (options.skip_bad_rows) {
        ++rows_skipped;
        continue;
      }
      std::string missing;
      for (const auto& s : slots) {
        if (s.field >= field) missing += (missing.empty() ? "'" : ", '") + s.name + "'";
      }
      throw InputError(path, line_no, "",
                       "ragged row: " + std::to_string(field) + " field" + (field == 1 ? "" : "s") +
                           ", need at least " + std::to_string(last_field + 1) + " (missing " +
                           missing + ")");
    }
    // Time first: ordering is checked on every row, the window before the
    // other cells are parsed.
    double t = row[static_cast<std::size_t>(time_slot)];
    const Cell time_cell =
        parsed[static_cast<std::size_t>(time_slot)]
            ? Cell::kOk
            : data::ParseCell(cells[static_cast<std::size_t>(time_slot)], delimiter, &t);
    if (time_cell != Cell::kOk) {
      if (options.skip_bad_rows) {
        ++rows_skipped;
        continue;
      }
      throw InputError(path, line_no, slots[static_cast<std::size_t>(time_slot)].name,
                       data::CellMessage(time_cell, cells[static_cast<std::size_t>(time_slot)]));
    }
    if (have_time && !(t > last_time)) {
      throw InputError(path, line_no, slots[static_cast<std::size_t>(time_slot)].name,
                       std::string(t == last_time ? "repeated time stamp" : "time goes backwards") +
                           ": '" +
                           data::Shown(data::Trim(cells[static_cast<std::size_t>(time_slot)])) +
                           "' after line " + std::to_string(last_time_line) +
                           " (time must be strictly increasing)");
    }
    have_time = true;
    last_time = t;
    last_time_line = line_no;
    if ((options.from && t < *options.from) || (options.to && t > *options.to)) {
      ++rows_outside;
      continue;
    }
    bool bad = false;
    for (std::size_t s = 0; s < slots.size() && !bad; ++s) {
      if (static_cast<int>(s) == time_slot) {
        row[s] = t;
        continue;
      }
      if (parsed[s]) continue;
      const Cell kind = data::ParseCell(cells[s], delimiter, &row[s]);
      if (kind == Cell::kOk) continue;
      if (!options.skip_bad_rows) {
        throw InputError(path, line_no, slots[s].name, data::CellMessage(kind, cells[s]));
      }
      bad = true;
    }
    if (bad) {
      ++rows_skipped;
      continue;
    }
    if (kept == times.size()) grow(2 * kept);
    times[kept] = t;
    for (std::size_t s = 0; s < slots.size(); ++s) {
      if (static_cast<int>(s) != time_slot) slots[s].values(0, kept) = row[s];
    }
    ++kept;
  }
  if (rows_read == 0) {
    throw InputError(path, header_line, "", "header only: no data rows after the header");
  }

  // Hand the columns over to the shared path. A slot's values are taken
  // over by the first matrix that uses them when they are its first column
  // (no copy), else copied; a slot is freed after its last use.
  const Eigen::Index n = kept;
  grow(n);
  for (const auto* sources :
       {&reference, &state, &error, &rate, &accel, &ref_rate, &ref_accel, &input}) {
    for (const auto& src : *sources) {
      if (src.slot >= 0) ++slots[static_cast<std::size_t>(src.slot)].uses;
    }
  }
  auto matrix = [&](const std::vector<data::Source>& sources) {
    const auto m = static_cast<Eigen::Index>(sources.size());
    Eigen::MatrixXd out;
    std::size_t k = 0;
    if (sources[0].slot >= 0 && sources[0].slot != time_slot &&
        slots[static_cast<std::size_t>(sources[0].slot)].uses == 1) {
      data::Slot& slot = slots[static_cast<std::size_t>(sources[0].slot)];
      out = std::move(slot.values);
      out.resize(n, 1);              // same size: a reshape, values kept
      out.conservativeResize(n, m);  // more columns: values kept
      slot.uses = 0;
      k = 1;
    } else {
      out.resize(n, m);
    }
    for (; k < sources.size(); ++k) {
      const data::Source& src = sources[k];
      auto column = out.col(static_cast<Eigen::Index>(k));
      if (src.slot < 0) {
        column.setConstant(src.constant);
        continue;
      }
      if (src.slot == time_slot) {
        column = times;
        continue;
      }
      data::Slot& slot = slots[static_cast<std::size_t>(src.slot)];
      column = slot.values.row(0).transpose();
      if (--slot.uses == 0) slot.values.resize(0, 0);
    }
    return out;
  };
  RawSeries series;
  series.source = path;
  series.axes = positions ? columns.state : columns.error;
  if (positions) {
    series.reference = matrix(reference);
    series.state = matrix(state);
    if (!ref_rate.empty()) series.reference_rate = matrix(ref_rate);
    if (!ref_accel.empty()) series.reference_accel = matrix(ref_accel);
  } else {
    series.error = matrix(error);
    if (!rate.empty()) series.error_rate = matrix(rate);
    if (!accel.empty()) series.error_accel = matrix(accel);
  }
  if (!input.empty()) {
    series.input = matrix(input);
    series.input_names = columns.input;
  }
  series.time = std::move(times);
  slots.clear();

  // Rows were windowed and validated above; the shared path finds nothing
  // more to drop.
  Dataset out =
      data::BuildDataset(std::move(series), options, {rows_read, rows_skipped, rows_outside, true});
  out.input_sha256 = hash.HexDigest();
  return out;
}

}  // namespace lyapcert
