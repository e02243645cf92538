// lyapcert — the small CSV fixtures of tests/data/suite/ (golden CLI tests).
// Written by tools/make_fixtures; tests/unit/simulate_test.cpp checks that
// the checked-in files still match these specs.
#pragma once

#include <string>
#include <vector>

#include "lyapcert/simulate.h"
#include "lyapcert/verdict.h"

namespace lyapcert::internal {

struct Fixture {
  std::string file;  ///< name inside tests/data/suite/
  SimulationSpec spec;
  bool error_mode = false;  ///< written as `time,<axis>_err` instead of positions
  Verdict expected = Verdict::kNotRun;
  std::string description;
};

/// The fixtures, in the order of tests/data/suite/expected.csv.
[[nodiscard]] std::vector<Fixture> Fixtures();

/// Writes every fixture and expected.csv into `directory`.
void WriteFixtures(const std::string& directory);

}  // namespace lyapcert::internal
