// Fuzz target: the CSV reader (LoadCsv). The first byte's low nibble picks
// the columns and options (bits 0-1: positions r,x / errors e / two axes with
// rates / a constant reference; bit 2: skip bad rows; bit 3: allow extra
// fields); the rest is the file. Bad input must be an InputError, nothing
// else: any other exception, a crash or a sanitizer report is a finding.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const unsigned mode = data[0] & 0x0f;
  const lyapcert::ColumnSpec columns = lyapcert::fuzz::ColumnsForMode(mode);
  lyapcert::LoadOptions options;
  options.skip_bad_rows = (mode & 4) != 0;
  options.allow_extra_fields = (mode & 8) != 0;
  const lyapcert::fuzz::MemoryFile file(data + 1, size - 1);
  try {
    const lyapcert::Dataset d = lyapcert::LoadCsv(file.path(), columns, options);
    (void)d;
  } catch (const lyapcert::InputError&) {
  }
  return 0;
}
