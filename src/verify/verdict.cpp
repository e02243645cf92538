#include "lyapcert/verdict.h"

#include <string>

#include "lyapcert/error.h"

namespace lyapcert {

std::string_view to_string(Verdict verdict) {
  switch (verdict) {
    case Verdict::kNotRun:
      return "not_run";
    case Verdict::kCertified:
      return "certified";
    case Verdict::kNotCertified:
      return "not_certified";
    case Verdict::kInconclusive:
      return "inconclusive";
  }
  return "not_run";
}

Verdict VerdictFromString(std::string_view name) {
  for (Verdict v :
       {Verdict::kNotRun, Verdict::kCertified, Verdict::kNotCertified, Verdict::kInconclusive}) {
    if (to_string(v) == name) return v;
  }
  throw InputError("unknown verdict '" + std::string(name) + "'");
}

}  // namespace lyapcert
