// Fuzz target: the ULog reader. The whole input is the file; it is read
// three ways: as a dataset (LoadLog with state and reference series of the
// test files' names), as the topics listing and as the message dump. Bad
// input must be an InputError, nothing else: any other exception, a crash
// or a sanitizer report is a finding.
#include <cstddef>
#include <cstdint>

#include "fuzz_support.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"
#include "lyapcert/ulog.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const lyapcert::fuzz::MemoryFile file(data, size);
  lyapcert::ColumnSpec columns;
  columns.reference = {"vehicle_local_position_setpoint.z"};
  columns.state = {"vehicle_local_position.z"};
  columns.reference_rate = {"vehicle_local_position_setpoint.vz"};
  columns.input = {"sensor_accel[1].x"};
  try {
    const lyapcert::UlogSummary s = lyapcert::ReadUlogSummary(file.path());
    (void)s.Text();
    (void)s.Json();
  } catch (const lyapcert::InputError&) {
  }
  try {
    (void)lyapcert::UlogDumpJson(file.path());
  } catch (const lyapcert::InputError&) {
  }
  try {
    lyapcert::LoadOptions options;
    options.min_samples = 1;
    const lyapcert::Dataset d = lyapcert::LoadLog(file.path(), columns, options);
    (void)d;
  } catch (const lyapcert::InputError&) {
  }
  return 0;
}
