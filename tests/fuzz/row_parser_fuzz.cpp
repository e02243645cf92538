// Fuzz target: the monitor's row parser (src/monitor/row_parser.h), fed the
// input line by line as a stream. The first byte's low nibble picks the
// columns (bits 0-1, as csv_fuzz) and the delimiter (bit 2: ';' forced, else
// sniffed from the header); a line "#restart" starts a new stream. A bad
// header must be an InputError; a bad row is reported, never thrown.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "data/csv_format.h"
#include "fuzz_support.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"
#include "monitor/row_parser.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const unsigned mode = data[0] & 0x0f;
  const lyapcert::ColumnSpec columns = lyapcert::fuzz::ColumnsForMode(mode);
  lyapcert::monitor::RowParser parser(columns, (mode & 4) != 0 ? ';' : '\0', "<fuzz>");
  const std::string_view input(reinterpret_cast<const char*>(data + 1), size - 1);
  std::vector<std::string_view> fields;
  std::size_t begin = 0;
  bool header_next = true;  // the next non-blank line is a header
  while (begin <= input.size()) {
    std::size_t end = input.find('\n', begin);
    if (end == std::string_view::npos) end = input.size();
    const std::string_view line = input.substr(begin, end - begin);
    begin = end + 1;
    lyapcert::data::SplitFields(line, ',', &fields);
    double value = 0;
    for (const auto f : fields) (void)lyapcert::monitor::ParseFinite(f, ';', &value);
    (void)lyapcert::data::SniffDelimiter(line);
    if (line == "#restart") {
      parser.Restart();
      header_next = true;
      continue;
    }
    try {
      const auto result = parser.Feed(line);
      if (result == lyapcert::monitor::RowParser::Result::kHeader) header_next = false;
      if (result == lyapcert::monitor::RowParser::Result::kRow &&
          static_cast<int>(parser.values().size()) != parser.layout().width()) {
        std::abort();  // a row's values must fill the layout
      }
    } catch (const lyapcert::InputError&) {
      if (!header_next) std::abort();  // only a header may throw
      parser.Restart();
    }
  }
  return 0;
}
