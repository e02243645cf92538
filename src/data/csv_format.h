// lyapcert — internal: the CSV format, one rule for every reader (LoadCsv
// and the monitor's row parser): delimiter sniffing, header fields, column
// names, the time column, cells as numbers, and how cells are shown in
// messages (docs/data.md, "CSV format").
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace lyapcert::data {

/// Longest line and longest cell the readers accept (docs/data.md, "Reader
/// bounds"): a longer one is an error, so a stream without line breaks
/// (/dev/zero, a flood of bytes) never grows a buffer beyond ~2 lines.
inline constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;
inline constexpr std::size_t kMaxCellBytes = 4096;

[[nodiscard]] bool IsBlank(char c);
/// Without leading and trailing blanks (spaces, tabs).
[[nodiscard]] std::string_view Trim(std::string_view text);
/// Lower case, blanks removed: how names are compared ("Time (s)" = "time(s)").
[[nodiscard]] std::string NormalisedName(std::string_view name);
/// A cell or a name as messages show it: at most 40 characters ("..."
/// beyond), control bytes and non-ASCII as \xNN, so no untrusted byte
/// reaches a terminal raw.
[[nodiscard]] std::string Shown(std::string_view text);
/// "tab" or the character.
[[nodiscard]] std::string DelimiterName(char delimiter);

/// The delimiter of a header line: the most frequent of tab, ';' and ','
/// outside double quotes (',' when none).
[[nodiscard]] char SniffDelimiter(std::string_view header);
/// Header fields, honouring double quotes ("a ""b""" -> a "b"), trimmed.
[[nodiscard]] std::vector<std::string> SplitHeader(std::string_view line, char delimiter);
/// Data fields, unparsed (a quoted field may hold the delimiter).
void SplitFields(std::string_view line, char delimiter, std::vector<std::string_view>* fields);

/// The header field `name` names: an exact match, else the one field whose
/// NormalisedName equals name's; -1 if none or several. Throws InputError
/// (`source`, `line`) when the exact name appears twice.
[[nodiscard]] int FindColumn(const std::vector<std::string>& header, std::string_view name,
                             const std::string& source, std::size_t line);
/// The first field with a conventional time name (time, t, timestamp,
/// "Time (s)", seconds, ...), -1 if none.
[[nodiscard]] int FindTimeColumn(const std::vector<std::string>& header);
/// "no time column found (...)" — what both readers say when FindTimeColumn fails.
[[nodiscard]] std::string NoTimeColumnMessage(const std::vector<std::string>& header);
/// The header's first 20 names, for messages about a missing column.
[[nodiscard]] std::string AvailableColumns(const std::vector<std::string>& header);

enum class Cell { kOk, kEmpty, kNotNumber, kNaN, kInfinite };
/// One cell as a double: surrounding blanks and quotes, a leading '+', and
/// a decimal comma when the delimiter is not a comma are accepted.
[[nodiscard]] Cell ParseCell(std::string_view cell, char delimiter, double* value);
/// "empty cell", "not a number: '...'", ...
[[nodiscard]] std::string CellMessage(Cell kind, std::string_view cell);

}  // namespace lyapcert::data
