#include "monitor/recertify.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <utility>

#include "lyapcert/scaling.h"
#include "lyapcert/verify.h"

namespace lyapcert::monitor {
namespace {

// A warm certificate keeps its stated rate while it is within this relative
// distance of λ_max/2 (re-stating costs a second pass of the verifier).
constexpr double kRestateTolerance = 0.1;

}  // namespace

Recertifier::Recertifier(CertifyOptions options, int relearn_every)
    : options_(std::move(options)), relearn_every_(relearn_every) {
  options_.progress = {};
}

void Recertifier::Reset() {
  q_.resize(0, 0);
  lambda_ = 0;
  since_learning_ = 0;
  last_.reset();
}

std::optional<CertifyResult> Recertifier::TryWarm(const Dataset& data) {
  if (q_.rows() != data.dimension()) return std::nullopt;
  if (relearn_every_ > 0 && since_learning_ >= relearn_every_) return std::nullopt;
  // The rate the certificate is stated at: the user's λ, or — as Certify
  // does — half the best rate this Q certifies on the window. Verify
  // computes that best rate; the previous window's stated rate is tried
  // first and kept while it stays within 10 % of half of it.
  double lambda = options_.lambda.value_or(lambda_);
  Verification verification = Verify(data, q_, lambda, options_.verify);
  if (!options_.lambda) {
    const double half = 0.5 * verification.lambda_max;
    if (!(half > 0)) return std::nullopt;
    if (std::abs(lambda - half) > kRestateTolerance * half) {
      lambda = half;
      verification = Verify(data, q_, lambda, options_.verify);
    }
  }
  if (verification.verdict != Verdict::kCertified) return std::nullopt;

  CertifyResult result;
  result.verdict = verification.verdict;
  result.method = options_.method;
  result.lambda = lambda;
  result.q = q_;
  result.l = q_.llt().matrixL();
  result.verification = std::move(verification);
  result.scaling = Scale(data);
  result.scaling.xi.resize(0, 0);
  result.scaling.xi_dot.resize(0, 0);
  result.notes.push_back(
      "monitor: the previous window's certificate re-verified on this window (no re-learning)");
  return result;
}

MonitorEvaluation Recertifier::Evaluate(const Dataset& data) {
  MonitorEvaluation evaluation;
  std::optional<CertifyResult> result = TryWarm(data);
  evaluation.warm = result.has_value();
  if (result) {
    ++since_learning_;
  } else {
    result = Certify(data, options_);
    since_learning_ = 0;
  }
  if (result->verdict == Verdict::kCertified) {
    q_ = result->q;
    lambda_ = result->lambda;
  }
  FillEvaluation(*result, &evaluation);
  evaluation.samples = data.samples();
  last_ = std::move(result);
  return evaluation;
}

void FillEvaluation(const CertifyResult& result, MonitorEvaluation* evaluation) {
  const Verification& v = result.verification;
  evaluation->status = result.verdict;
  evaluation->lambda = result.lambda;
  evaluation->lambda_max = v.lambda_max;
  evaluation->epsilon = v.epsilon;
  evaluation->level = v.level;
  evaluation->violation_rate = v.violation_rate;
  evaluation->ultimate_bound.clear();
  for (const AxisEvidence& axis : v.axes) evaluation->ultimate_bound.push_back(axis.ultimate_bound);
  evaluation->reason = v.reason;
  evaluation->q = result.q;
}

}  // namespace lyapcert::monitor
