// Re-verification of a stored certificate with the verifier's thresholds.
#include "lyapcert/reverify.h"

#include <cmath>

#include "lyapcert/error.h"
#include "lyapcert/input_model.h"
#include "support/option_check.h"

namespace lyapcert {
namespace {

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
  using internal::RequireOption;
  RequireOption(t.violation_budget >= 0 && t.violation_budget < 1, "violation_budget", "in [0, 1)",
                t.violation_budget);
  RequireOption(t.confidence > 0 && t.confidence < 1, "confidence", "in (0, 1)", t.confidence);
  RequireOption(t.max_bound_ratio > 0 && std::isfinite(t.max_bound_ratio), "max_bound_ratio",
                "a finite number > 0", t.max_bound_ratio);
  RequireOption(t.max_condition > 1 && std::isfinite(t.max_condition), "max_condition",
                "a finite number > 1", t.max_condition);
  RequireOption(t.min_signal_to_noise >= 0 && std::isfinite(t.min_signal_to_noise),
                "min_signal_to_noise", "a finite number >= 0", t.min_signal_to_noise);
  RequireOption(t.max_violation_bound > 0 && t.max_violation_bound <= 1, "max_violation_bound",
                "in (0, 1]", t.max_violation_bound);
  RequireOption(t.floor_sigmas >= 0 && std::isfinite(t.floor_sigmas), "floor_sigmas",
                "a finite number >= 0", t.floor_sigmas);
  RequireOption(t.clean_sigmas > 0 && std::isfinite(t.clean_sigmas), "clean_sigmas",
                "a finite number > 0", t.clean_sigmas);
  RequireOption(t.growth_factor > 1 && std::isfinite(t.growth_factor), "growth_factor",
                "a finite number > 1", t.growth_factor);
}

std::vector<std::string> ThresholdDifferences(const VerifyOptions& issued,
                                              const VerifyOptions& used) {
  std::vector<std::string> out;
  for (const Threshold& t : kThresholds) {
    const double a = issued.*t.field;
    const double b = used.*t.field;
    if (a == b) continue;
    const bool stricter = t.smaller_is_stricter ? b < a : b > a;
    out.push_back(std::string(t.words) + ": issued with " + internal::OptionValue(a) +
                  ", judged with " + internal::OptionValue(b) +
                  (stricter ? " (stricter here)" : " (looser here)"));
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
