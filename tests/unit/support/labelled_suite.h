// Test support: the whole labelled suite (the original cases, then the
// extended ones), the error series with the reference's exact motion as
// inputs, and gtest names for the cases.
#pragma once

#include <gtest/gtest.h>

#include <cctype>
#include <cstddef>
#include <string>
#include <vector>

#include "lyapcert/simulate.h"

namespace lyapcert::testing {

// LabelledSuite() followed by ExtendedSuite(), built once.
inline const std::vector<LabelledCase>& WholeSuite() {
  static const std::vector<LabelledCase> suite = [] {
    std::vector<LabelledCase> all = LabelledSuite();
    for (LabelledCase& c : ExtendedSuite()) all.push_back(std::move(c));
    return all;
  }();
  return suite;
}

// The log as errors with the exact ṙ, r̈ given as inputs (--input).
inline RawSeries ErrorsWithReferenceInputs(const SimulatedLog& log) {
  RawSeries errors = ToErrorSeries(log.positions);
  const Eigen::Index m = errors.error.cols();
  errors.input.resize(errors.time.size(), 2 * m);
  errors.input << log.reference_rate, log.reference_accel;
  return errors;
}

// A gtest parameter name: the case's name with non-alphanumerics as '_'.
inline std::string CaseName(const ::testing::TestParamInfo<std::size_t>& info) {
  std::string name = WholeSuite()[info.param].spec.name;
  for (char& ch : name) {
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  }
  return name;
}

}  // namespace lyapcert::testing
