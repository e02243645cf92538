// Re-verification of a stored certificate with the verifier's thresholds.
#include "lyapcert/reverify.h"

#include <cmath>
#include <sstream>

#include "lyapcert/error.h"
#include "lyapcert/input_model.h"

namespace lyapcert {
namespace {

std::string Number(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

// One threshold: its name in words, and which way is stricter.
struct Threshold {
  const char* words;
  double VerifyOptions::*field;
  bool smaller_is_stricter;
};

constexpr Threshold kThresholds[] = {
    {"violation budget", &VerifyOptions::violation_budget, true},
    {"confidence", &VerifyOptions::confidence, false},
    {"max bound ratio", &VerifyOptions::max_bound_ratio, true},
    {"max condition number", &VerifyOptions::max_condition, true},
    {"min signal-to-noise", &VerifyOptions::min_signal_to_noise, false},
    {"certifying limit on the violation bound", &VerifyOptions::max_violation_bound, true},
    {"noise floor (sigmas)", &VerifyOptions::floor_sigmas, false},
    {"clean-sample distance (sigmas)", &VerifyOptions::clean_sigmas, false},
    {"growth factor", &VerifyOptions::growth_factor, false},
};

}  // namespace

void ValidateThresholds(const VerifyOptions& t) {
  const auto fail = [](const char* field, const std::string& what) {
    throw InputError("", 0, field, what);
  };
  if (!(t.violation_budget >= 0 && t.violation_budget < 1))
    fail("violation_budget", "must be in [0, 1), got " + Number(t.violation_budget));
  if (!(t.confidence > 0 && t.confidence < 1))
    fail("confidence", "must be in (0, 1), got " + Number(t.confidence));
  if (!(t.max_bound_ratio > 0 && std::isfinite(t.max_bound_ratio)))
    fail("max_bound_ratio", "must be a finite number > 0, got " + Number(t.max_bound_ratio));
  if (!(t.max_condition > 1 && std::isfinite(t.max_condition)))
    fail("max_condition", "must be a finite number > 1, got " + Number(t.max_condition));
  if (!(t.min_signal_to_noise >= 0 && std::isfinite(t.min_signal_to_noise)))
    fail("min_signal_to_noise",
         "must be a finite number >= 0, got " + Number(t.min_signal_to_noise));
  if (!(t.max_violation_bound > 0 && t.max_violation_bound <= 1))
    fail("max_violation_bound", "must be in (0, 1], got " + Number(t.max_violation_bound));
  if (!(t.floor_sigmas >= 0 && std::isfinite(t.floor_sigmas)))
    fail("floor_sigmas", "must be a finite number >= 0, got " + Number(t.floor_sigmas));
  if (!(t.clean_sigmas > 0 && std::isfinite(t.clean_sigmas)))
    fail("clean_sigmas", "must be a finite number > 0, got " + Number(t.clean_sigmas));
  if (!(t.growth_factor > 1 && std::isfinite(t.growth_factor)))
    fail("growth_factor", "must be a finite number > 1, got " + Number(t.growth_factor));
}

std::vector<std::string> ThresholdDifferences(const VerifyOptions& issued,
                                              const VerifyOptions& used) {
  std::vector<std::string> out;
  for (const Threshold& t : kThresholds) {
    const double a = issued.*t.field;
    const double b = used.*t.field;
    if (a == b) continue;
    const bool stricter = t.smaller_is_stricter ? b < a : b > a;
    out.push_back(std::string(t.words) + ": issued with " + Number(a) + ", judged with " +
                  Number(b) + (stricter ? " (stricter here)" : " (looser here)"));
  }
  return out;
}

Reverification Reverify(const StoredCertificate& certificate, const Dataset& data,
                        const VerifyOptions& thresholds) {
  ValidateThresholds(thresholds);
  if (data.dimension() != certificate.q.rows()) {
    throw InputError(data.source, 0, "",
                     "the certificate has dimension " + std::to_string(certificate.q.rows()) +
                         " but the data has dimension " + std::to_string(data.dimension()));
  }
  Reverification r;
  // The input enters through the certificate's own gain, laid out by name
  // for this data's input columns.
  r.gain = GainForInputs(data, certificate.input_names, certificate.input_gain);
  r.verification = Verify(data, certificate.q, certificate.lambda, thresholds, r.gain);
  r.thresholds = thresholds;
  r.issued = certificate.verify;
  r.issued_verdict = certificate.verdict;
  r.threshold_differences = ThresholdDifferences(r.issued, r.thresholds);
  return r;
}

}  // namespace lyapcert
