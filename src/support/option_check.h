// lyapcert — internal: bad option values in one message style,
//   column 'FIELD': must be RULE, got VALUE
// with FIELD the option's name in its options struct (neural.epochs,
// convex.tolerance); the CLI names the flag that sets it. CertifyOptions and
// MonitorOptions::Validate write the same form.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

#include "lyapcert/error.h"

namespace lyapcert::internal {

/// A value as the messages show it (six significant digits, nan, inf).
template <typename T>
[[nodiscard]] std::string OptionValue(T value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

/// Throws the InputError above unless `ok`.
template <typename T>
void RequireOption(bool ok, const std::string& field, const std::string& rule, T value) {
  if (!ok) throw InputError("", 0, field, "must be " + rule + ", got " + OptionValue(value));
}

/// The condition bound of a Q with tr Q = n and Q ≽ (n/max_condition)·I:
/// finite and at least n (below n no Q is feasible; at n only Q = I, which
/// the neural learner's parametrisation reaches). `interior`: above n, for
/// the convex learner's interior point, which needs a feasible set with an
/// interior.
inline void RequireMaxCondition(const std::string& field, double max_condition, int n,
                                bool interior) {
  const bool ok = interior ? max_condition > n : max_condition >= n;
  RequireOption(std::isfinite(max_condition) && ok, field,
                std::string("finite and ") + (interior ? "> " : ">= ") +
                    "n = " + std::to_string(n) + " (tr Q = n, Q >= (n/max_condition) I)",
                max_condition);
}

}  // namespace lyapcert::internal
