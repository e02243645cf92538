// Streaming CSV reader: one pass over the bytes (hashed as they are read),
// keeping only the cells of the columns in use.
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "data/build.h"
#include "data/csv_format.h"
#include "data/sha256.h"
#include "lyapcert/error.h"
#include "support/option_check.h"

namespace lyapcert {
namespace data {
namespace {

// Read block: large enough that read() calls cost nothing, small enough that
// its first-touch page faults do not show on small files.
constexpr std::size_t kBlockBytes = 1 << 18;
// Rows reserved at first; the columns then grow by doubling. Never from the
// file's apparent size: a sparse file (truncate -s 64G) or a device reports
// a size its rows do not have.
constexpr std::size_t kRowsForEstimate = 1024;
// Reads lines from a file in large blocks, hashing every byte.
class LineReader {
 public:
  // `timeout`: seconds a read may wait for a byte (a FIFO or pipe whose
  // writer is silent) before it is an error; unset: wait.
  LineReader(const std::string& path, Sha256* hash, std::optional<double> timeout = {})
      : fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC | (timeout ? O_NONBLOCK : 0))),
        timeout_(timeout),
        hash_(hash),
        buffer_(new char[kBlockBytes]),  // not zeroed: only the bytes read are touched
        capacity_(kBlockBytes) {
    if (fd_ < 0)
      throw InputError(path, 0, "", std::string("cannot open file: ") + std::strerror(errno));
    path_ = path;
  }
  ~LineReader() { ::close(fd_); }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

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
    const std::size_t got = Read(buffer_.get() + end_, capacity_ - end_);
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
    if (got == 0) eof_ = true;
  }

  // Up to `size` bytes (0 at the end). With a timeout, waits for them with
  // poll(): a FIFO with no writer yet reports nothing (and reads as an end).
  std::size_t Read(char* into, std::size_t size) {
    for (;;) {
      if (timeout_) {
        pollfd p{fd_, POLLIN, 0};
        const int ready = ::poll(&p, 1, static_cast<int>(std::ceil(*timeout_ * 1000)));
        if (ready == 0) {
          throw InputError(path_, line_number_ + 1, "",
                           "nothing to read for " + internal::OptionValue(*timeout_) +
                               " s (read_timeout): is anything writing to it?");
        }
        if (ready < 0 && errno == EINTR) continue;
      }
      const ssize_t got = ::read(fd_, into, size);
      if (got >= 0) return static_cast<std::size_t>(got);
      if (errno == EINTR || errno == EAGAIN) continue;
      throw InputError(path_, line_number_, "", std::string("read error: ") + std::strerror(errno));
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

  int fd_;
  std::optional<double> timeout_;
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

  // Field index of `name` (FindColumn: exact, else one normalised match), or -1.
  int Find(const std::string& name) const { return FindColumn(header_, name, path_, line_); }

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
    const int field = FindTimeColumn(header_);
    if (field < 0) throw InputError(path_, line_, "", NoTimeColumnMessage(header_));
    return SlotFor(static_cast<std::size_t>(field));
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

namespace data {
namespace {

// The steps of LoadCsv, as docs/data.md describes the input format: the
// header (a BOM, UTF-16 refused, the delimiter sniffed), the columns in use,
// then each row split up to its last used field (plain numbers parsed while
// splitting), checked (cut-off last row, extra fields, ragged rows, time
// order, the from/to window, bad cells) and stored; last the columns are
// handed over to the shared path (BuildDataset).
class CsvLoader {
 public:
  CsvLoader(const std::string& path, const ColumnSpec& columns, const LoadOptions& options)
      : path_(path),
        columns_(columns),
        options_(options),
        reader_(path, &hash_, options.read_timeout) {}

  Dataset Load() {
    ReadHeader();
    ResolveColumns();
    Grow(static_cast<Eigen::Index>(kRowsForEstimate));
    std::string_view line;
    while (reader_.Next(&line)) {
      if (Trim(line).empty()) continue;
      ++rows_read_;
      ReadRow(line, reader_.line_number());
    }
    if (rows_read_ == 0) {
      throw InputError(path_, header_line_, "", "header only: no data rows after the header");
    }
    // Rows were windowed and validated above; the shared path finds nothing
    // more to drop.
    Dataset out =
        BuildDataset(HandOver(), options_, {rows_read_, rows_skipped_, rows_outside_, true});
    out.input_sha256 = hash_.HexDigest();
    return out;
  }

 private:
  // Header: the first non-blank line.
  void ReadHeader() {
    std::string_view line;
    bool have_header = false;
    bool first_line = true;
    while (reader_.Next(&line)) {
      if (first_line) {
        first_line = false;
        if (line.size() >= 2 && ((line[0] == '\xff' && line[1] == '\xfe') ||
                                 (line[0] == '\xfe' && line[1] == '\xff'))) {
          throw InputError(path_, 1, "", "UTF-16 text is not supported; save the file as UTF-8");
        }
        if (line.substr(0, 3) == "\xef\xbb\xbf") line.remove_prefix(3);
      }
      if (!Trim(line).empty()) {
        have_header = true;
        break;
      }
    }
    if (!have_header) throw InputError(path_, 0, "", "empty file: no header line");
    header_line_ = reader_.line_number();
    delimiter_ = options_.delimiter != '\0' ? options_.delimiter : SniffDelimiter(line);
    std::vector<std::string> header = SplitHeader(line, delimiter_);
    for (std::size_t f = 0; f < header.size(); ++f) {
      CheckCellLength(header[f], path_, header_line_, "field " + std::to_string(f + 1));
    }
    header_fields_ = header.size();
    resolver_.emplace(path_, header_line_, std::move(header));
  }

  // The columns in use: a slot per used field, the sources of each quantity.
  void ResolveColumns() {
    Resolver& resolver = *resolver_;
    time_slot_ = resolver.TimeSlot(columns_.time);
    for (std::size_t k = 0; k < columns_.reference.size(); ++k) {
      reference_.push_back(resolver.Reference(columns_.reference[k]));
      state_.push_back({resolver.Require(columns_.state[k], "state"), 0});
    }
    const auto require = [&](const std::vector<std::string>& names, const char* role,
                             std::vector<Source>* sources) {
      for (const auto& name : names) sources->push_back({resolver.Require(name, role), 0});
    };
    require(columns_.error, "error", &error_);
    require(columns_.error_rate, "error_rate", &rate_);
    require(columns_.error_accel, "error_accel", &accel_);
    require(columns_.reference_rate, "reference_rate", &ref_rate_);
    require(columns_.reference_accel, "reference_accel", &ref_accel_);
    require(columns_.input, "input", &input_);
    // Field index -> slot (or -1), and the last field needed on each row.
    std::vector<Slot>& slots = resolver.slots();
    for (const auto& slot : slots) last_field_ = std::max(last_field_, slot.field);
    slot_of_field_.assign(last_field_ + 1, -1);
    for (std::size_t k = 0; k < slots.size(); ++k)
      slot_of_field_[slots[k].field] = static_cast<int>(k);
    cells_.resize(slots.size());
    row_.resize(slots.size());
    parsed_.resize(slots.size());
    // Fast path: a used cell that is a plain number directly followed by the
    // delimiter or the line end is parsed while splitting (one pass, no
    // trimming). Anything else (blanks, quotes, '+', decimal commas, NaN, Inf,
    // overflow, garbage) takes the general path, which owns every message.
    // Only for delimiters that cannot occur inside a number.
    fast_delimiter_ =
        delimiter_ == ',' || delimiter_ == ';' || delimiter_ == '\t' || delimiter_ == '|';
  }

  std::vector<Slot>& slots() { return resolver_->slots(); }

  // The time column is kept as a vector (the dataset's time stamps), the
  // other slots as 1 x capacity rows.
  void Grow(Eigen::Index capacity) {
    const auto fresh =
        sizeof(double) * static_cast<std::size_t>(std::max<Eigen::Index>(0, capacity - kept_));
    times_.conservativeResize(capacity);
    if (capacity > kept_) PrefaultForWrite(times_.data() + kept_, fresh);
    std::vector<Slot>& all = slots();
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (static_cast<int>(k) == time_slot_) continue;
      all[k].values.conservativeResize(1, capacity);
      if (capacity > kept_) PrefaultForWrite(all[k].values.data() + kept_, fresh);
    }
  }

  struct Split {
    std::size_t fields = 0;  // fields split (up to the last used one)
    bool ragged = false;     // the line ended before the last used field
    bool line_done = false;  // the line ended at or before the last used field
    const char* rest = nullptr;
  };

  // Splits up to the last needed field; quoted fields may hold delimiters.
  Split SplitRow(std::string_view line, std::size_t line_no) {
    const char* p = line.data();
    const char* const end = p + line.size();
    Split split;
    std::size_t field = 0;
    for (; field <= last_field_; ++field) {
      if (split.line_done) {
        split.ragged = true;
        break;
      }
      const int slot = slot_of_field_[field];
      const char* cell_end = nullptr;
      if (slot >= 0) parsed_[static_cast<std::size_t>(slot)] = 0;
      if (slot >= 0 && fast_delimiter_ && p < end &&
          ((*p >= '0' && *p <= '9') || *p == '-' || *p == '.')) {
        double v = 0;
        const auto [ptr, ec] = std::from_chars(p, end, v);
        if (ec == std::errc() && (ptr == end || *ptr == delimiter_) && std::isfinite(v)) {
          row_[static_cast<std::size_t>(slot)] = v;
          parsed_[static_cast<std::size_t>(slot)] = 1;
          cell_end = ptr;
        }
      }
      if (cell_end != nullptr) {
        // parsed on the fast path; cell_end is at the delimiter or line end
      } else if (p < end && *p == '"') {
        const char* q = p + 1;
        while (q < end && !(*q == '"' && (q + 1 == end || q[1] != '"'))) q += (*q == '"') ? 2 : 1;
        const void* d =
            q < end ? std::memchr(q, delimiter_, static_cast<std::size_t>(end - q)) : nullptr;
        cell_end = d ? static_cast<const char*>(d) : end;
      } else {
        const void* d =
            p < end ? std::memchr(p, delimiter_, static_cast<std::size_t>(end - p)) : nullptr;
        cell_end = d ? static_cast<const char*>(d) : end;
      }
      if (slot >= 0) {
        cells_[static_cast<std::size_t>(slot)] =
            std::string_view(p, static_cast<std::size_t>(cell_end - p));
        CheckCellLength(cells_[static_cast<std::size_t>(slot)], path_, line_no,
                        slots()[static_cast<std::size_t>(slot)].name);
      }
      if (cell_end == end) {
        split.line_done = true;
      } else {
        p = cell_end + 1;
      }
    }
    split.fields = field;
    // Fields of the row: those split above, plus the rest of the line
    // (delimiters outside quotes), counted only when something is left.
    if (!split.ragged && !split.line_done) split.fields += 1 + CountDelimiters(p, end, delimiter_);
    split.rest = p;
    return split;
  }

  void ReadRow(std::string_view line, std::size_t line_no) {
    const Split split = SplitRow(line, line_no);
    // A last line without a line break is a row cut off (a disconnect, a
    // writer still writing) when it is short of the header's fields or its
    // last cell is empty or ends in '.': never data (docs/data.md). It is
    // counted among the skipped rows.
    if (!reader_.terminated()) {
      const std::string_view trimmed = Trim(line);
      if (split.fields < header_fields_ ||
          (!trimmed.empty() && (trimmed.back() == '.' || trimmed.back() == delimiter_))) {
        ++rows_skipped_;
        return;
      }
    }
    if (split.fields > header_fields_ && !options_.allow_extra_fields) {
      throw InputError(path_, line_no, "",
                       std::to_string(split.fields) + " fields but the header has " +
                           std::to_string(header_fields_) +
                           (delimiter_ == ',' ? " (a decimal comma, like 99,9856, in a "
                                                "comma-delimited file?)"
                                              : "") +
                           "; allow_extra_fields ignores extra fields");
    }
    if (split.ragged) {
      if (options_.skip_bad_rows) {
        ++rows_skipped_;
        return;
      }
      RaggedRow(split.fields, line_no);
    }
    double t = 0;
    if (!ReadTime(line_no, &t)) return;
    if ((options_.from && t < *options_.from) || (options_.to && t > *options_.to)) {
      ++rows_outside_;
      return;
    }
    if (!ReadCells(t, line_no)) {
      ++rows_skipped_;
      return;
    }
    Store(t);
  }

  [[noreturn]] void RaggedRow(std::size_t field, std::size_t line_no) {
    std::string missing;
    for (const auto& slot : slots()) {
      if (slot.field >= field) missing += (missing.empty() ? "'" : ", '") + slot.name + "'";
    }
    throw InputError(path_, line_no, "",
                     "ragged row: " + std::to_string(field) + " field" + (field == 1 ? "" : "s") +
                         ", need at least " + std::to_string(last_field_ + 1) + " (missing " +
                         missing + ")");
  }

  // Time first: ordering is checked on every row, the window before the
  // other cells are parsed. False: the row is skipped (skip_bad_rows).
  bool ReadTime(std::size_t line_no, double* time) {
    const auto slot = static_cast<std::size_t>(time_slot_);
    double t = row_[slot];
    const Cell time_cell = parsed_[slot] ? Cell::kOk : ParseCell(cells_[slot], delimiter_, &t);
    if (time_cell != Cell::kOk) {
      if (options_.skip_bad_rows) {
        ++rows_skipped_;
        return false;
      }
      throw InputError(path_, line_no, slots()[slot].name, CellMessage(time_cell, cells_[slot]));
    }
    if (have_time_ && !(t > last_time_)) {
      throw InputError(
          path_, line_no, slots()[slot].name,
          std::string(t == last_time_ ? "repeated time stamp" : "time goes backwards") + ": '" +
              Shown(Trim(cells_[slot])) + "' after line " + std::to_string(last_time_line_) +
              " (time must be strictly increasing)");
    }
    have_time_ = true;
    last_time_ = t;
    last_time_line_ = line_no;
    *time = t;
    return true;
  }

  // The other used cells; false: a bad cell and skip_bad_rows.
  bool ReadCells(double t, std::size_t line_no) {
    std::vector<Slot>& all = slots();
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (static_cast<int>(k) == time_slot_) {
        row_[k] = t;
        continue;
      }
      if (parsed_[k]) continue;
      const Cell kind = ParseCell(cells_[k], delimiter_, &row_[k]);
      if (kind == Cell::kOk) continue;
      if (!options_.skip_bad_rows) {
        throw InputError(path_, line_no, all[k].name, CellMessage(kind, cells_[k]));
      }
      return false;
    }
    return true;
  }

  void Store(double t) {
    if (kept_ == times_.size()) Grow(2 * kept_);
    times_[kept_] = t;
    std::vector<Slot>& all = slots();
    for (std::size_t k = 0; k < all.size(); ++k) {
      if (static_cast<int>(k) != time_slot_) all[k].values(0, kept_) = row_[k];
    }
    ++kept_;
  }

  // A quantity's columns as one matrix. A slot's values are taken over by
  // the first matrix that uses them when they are its first column (no
  // copy), else copied; a slot is freed after its last use.
  Eigen::MatrixXd Matrix(const std::vector<Source>& sources) {
    const Eigen::Index n = kept_;
    const auto m = static_cast<Eigen::Index>(sources.size());
    std::vector<Slot>& all = slots();
    Eigen::MatrixXd out;
    std::size_t k = 0;
    if (sources[0].slot >= 0 && sources[0].slot != time_slot_ &&
        all[static_cast<std::size_t>(sources[0].slot)].uses == 1) {
      Slot& slot = all[static_cast<std::size_t>(sources[0].slot)];
      out = std::move(slot.values);
      out.resize(n, 1);              // same size: a reshape, values kept
      out.conservativeResize(n, m);  // more columns: values kept
      slot.uses = 0;
      k = 1;
    } else {
      out.resize(n, m);
    }
    for (; k < sources.size(); ++k) {
      const Source& src = sources[k];
      auto column = out.col(static_cast<Eigen::Index>(k));
      if (src.slot < 0) {
        column.setConstant(src.constant);
        continue;
      }
      if (src.slot == time_slot_) {
        column = times_;
        continue;
      }
      Slot& slot = all[static_cast<std::size_t>(src.slot)];
      column = slot.values.row(0).transpose();
      if (--slot.uses == 0) slot.values.resize(0, 0);
    }
    return out;
  }

  // Hand the columns over to the shared path.
  RawSeries HandOver() {
    Grow(kept_);
    for (const auto* sources :
         {&reference_, &state_, &error_, &rate_, &accel_, &ref_rate_, &ref_accel_, &input_}) {
      for (const auto& src : *sources) {
        if (src.slot >= 0) ++slots()[static_cast<std::size_t>(src.slot)].uses;
      }
    }
    const bool positions = !columns_.state.empty();
    RawSeries series;
    series.source = path_;
    series.axes = positions ? columns_.state : columns_.error;
    if (positions) {
      series.reference = Matrix(reference_);
      series.state = Matrix(state_);
      if (!ref_rate_.empty()) series.reference_rate = Matrix(ref_rate_);
      if (!ref_accel_.empty()) series.reference_accel = Matrix(ref_accel_);
    } else {
      series.error = Matrix(error_);
      if (!rate_.empty()) series.error_rate = Matrix(rate_);
      if (!accel_.empty()) series.error_accel = Matrix(accel_);
    }
    if (!input_.empty()) {
      series.input = Matrix(input_);
      series.input_names = columns_.input;
    }
    series.time = std::move(times_);
    slots().clear();
    return series;
  }

  const std::string& path_;
  const ColumnSpec& columns_;
  const LoadOptions& options_;
  Sha256 hash_;
  LineReader reader_;
  std::size_t header_line_ = 0;
  std::size_t header_fields_ = 0;
  char delimiter_ = ',';
  std::optional<Resolver> resolver_;
  int time_slot_ = -1;
  std::vector<Source> reference_, state_, error_, rate_, accel_, ref_rate_, ref_accel_, input_;
  std::size_t last_field_ = 0;
  std::vector<int> slot_of_field_;
  std::vector<std::string_view> cells_;
  std::vector<double> row_;
  std::vector<char> parsed_;
  bool fast_delimiter_ = false;
  Eigen::Index kept_ = 0;  // rows stored in every slot
  Eigen::VectorXd times_;
  std::size_t rows_read_ = 0, rows_skipped_ = 0, rows_outside_ = 0;
  bool have_time_ = false;
  double last_time_ = 0;
  std::size_t last_time_line_ = 0;
};

}  // namespace
}  // namespace data

Dataset LoadCsv(const std::string& path, const ColumnSpec& columns, const LoadOptions& options) {
  data::CheckOptions(options, path);
  data::CheckSpec(path, columns);
  return data::CsvLoader(path, columns, options).Load();
}

}  // namespace lyapcert
