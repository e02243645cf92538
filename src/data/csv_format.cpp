#include "data/csv_format.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <system_error>

#include "lyapcert/error.h"

namespace lyapcert::data {
namespace {

// Characters of a cell or name a message shows.
constexpr std::size_t kShownChars = 40;
// Columns named in a message about a missing column.
constexpr std::size_t kShownColumns = 20;

std::string Lower(std::string_view v) {
  std::string out(v);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

}  // namespace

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

std::string NormalisedName(std::string_view v) {
  std::string out;
  for (char c : Lower(v)) {
    if (!IsBlank(c)) out.push_back(c);
  }
  return out;
}

std::string Shown(std::string_view text) {
  std::string out;
  const std::string_view head = text.substr(0, kShownChars);
  for (const char c : head) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte >= 0x7f) {
      constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 15];
    } else {
      out.push_back(c);
    }
  }
  if (text.size() > kShownChars) out += "...";
  return out;
}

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

std::string DelimiterName(char delimiter) {
  return delimiter == '\t' ? std::string("tab") : std::string(1, delimiter);
}

void SplitFields(std::string_view line, char delimiter, std::vector<std::string_view>* fields) {
  fields->clear();
  const char* p = line.data();
  const char* const end = p + line.size();
  while (true) {
    const char* q = p;
    while (q < end && IsBlank(*q)) ++q;
    if (q < end && *q == '"') {  // quoted: the delimiter may appear inside
      ++q;
      while (q < end && !(*q == '"' && (q + 1 == end || q[1] != '"'))) q += (*q == '"') ? 2 : 1;
    }
    const void* d =
        q < end ? std::memchr(q, delimiter, static_cast<std::size_t>(end - q)) : nullptr;
    const char* cell_end = d ? static_cast<const char*>(d) : end;
    fields->emplace_back(p, static_cast<std::size_t>(cell_end - p));
    if (cell_end == end) return;
    p = cell_end + 1;
  }
}

int FindColumn(const std::vector<std::string>& header, std::string_view name,
               const std::string& source, std::size_t line) {
  const std::string_view wanted = Trim(name);
  int found = -1;
  for (std::size_t f = 0; f < header.size(); ++f) {
    if (header[f] != wanted) continue;
    if (found >= 0) {
      throw InputError(source, line, std::string(wanted),
                       "column name appears twice in the header (fields " +
                           std::to_string(found + 1) + " and " + std::to_string(f + 1) + ")");
    }
    found = static_cast<int>(f);
  }
  if (found >= 0) return found;
  const std::string normalised = NormalisedName(wanted);
  int matches = 0;
  for (std::size_t f = 0; f < header.size(); ++f) {
    if (NormalisedName(header[f]) == normalised) {
      found = static_cast<int>(f);
      ++matches;
    }
  }
  return matches == 1 ? found : -1;
}

int FindTimeColumn(const std::vector<std::string>& header) {
  for (std::string_view candidate : kTimeNames) {
    for (std::size_t f = 0; f < header.size(); ++f) {
      if (NormalisedName(header[f]) == candidate) return static_cast<int>(f);
    }
  }
  return -1;
}

std::string NoTimeColumnMessage(const std::vector<std::string>& header) {
  return "no time column found (looked for time, t, timestamp, 'Time (s)', time_s, seconds, "
         "...; name it explicitly); available columns: " +
         AvailableColumns(header);
}

}  // namespace lyapcert::data
