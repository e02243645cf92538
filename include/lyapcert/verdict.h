// lyapcert — outcomes are values.
#pragma once

#include <string_view>

namespace lyapcert {

/// The answer of the verifier. `kNotRun` is the state of a result that has
/// not been computed yet.
enum class Verdict { kNotRun, kCertified, kNotCertified, kInconclusive };

/// "not_run", "certified", "not_certified", "inconclusive" (as in the JSON).
[[nodiscard]] std::string_view to_string(Verdict verdict);
/// Inverse of to_string; throws InputError on an unknown name.
[[nodiscard]] Verdict VerdictFromString(std::string_view name);

}  // namespace lyapcert
