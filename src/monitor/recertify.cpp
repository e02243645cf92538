#include "monitor/recertify.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "lyapcert/error.h"
#include "lyapcert/scaling.h"
#include "lyapcert/verify.h"

namespace lyapcert::monitor {
namespace {

// A warm certificate keeps its stated rate while it is within this relative
// distance of λ_max/2 (re-stating costs a second pass of the verifier).
constexpr double kRestateTolerance = 0.1;
// Most evaluations between two learning attempts while nothing certifies
// (the back-off doubles from 1 up to this).
constexpr int kMaxBackoff = 7;
// The guarded window must keep at least this share of the window.
constexpr double kMinGuardedShare = 0.5;

std::string FormatTime(double seconds) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", seconds);
  return buffer;
}

}  // namespace

Recertifier::Recertifier(CertifyOptions options, int relearn_every, double guard_seconds)
    : options_(std::move(options)), relearn_every_(relearn_every), guard_seconds_(guard_seconds) {
  options_.progress = {};
}

void Recertifier::Reset() {
  q_.resize(0, 0);
  failed_q_.resize(0, 0);
  backoff_ = cold_wait_ = 0;
  lambda_ = 0;
  since_learning_ = 0;
  last_.reset();
}

std::optional<CertifyResult> Recertifier::TryQ(const Dataset& data, const Eigen::MatrixXd& q,
                                               double lambda_hint, bool certified_only) const {
  if (q.rows() != data.dimension() || data.samples() < 4) return std::nullopt;
  // The rate the certificate is stated at: the user's λ, or — as Certify
  // does — half the best rate this Q certifies on the window. Verify
  // computes that best rate; the hint (the previous stated rate) is tried
  // first and kept while it stays within 10 % of half of it.
  double lambda = options_.lambda.value_or(lambda_hint);
  Verification verification = Verify(data, q, lambda, options_.verify);
  if (!options_.lambda) {
    const double half = 0.5 * verification.lambda_max;
    if (!(half > 0) && certified_only) return std::nullopt;
    if (half > 0 && std::abs(lambda - half) > kRestateTolerance * half) {
      lambda = half;
      verification = Verify(data, q, lambda, options_.verify);
    }
  }
  if (verification.verdict != Verdict::kCertified && certified_only) return std::nullopt;

  CertifyResult result;
  result.verdict = verification.verdict;
  result.method = options_.method;
  result.lambda = lambda;
  result.q = q;
  result.l = q.llt().matrixL();
  result.verification = std::move(verification);
  result.scaling = Scale(data);
  result.scaling.xi.resize(0, 0);
  result.scaling.xi_dot.resize(0, 0);
  return result;
}

double Recertifier::GuardSeconds(double lambda) const {
  // Long enough for a fresh excursion to show its decay: V falls by e in
  // 1/λ at the stated rate.
  double guard = guard_seconds_;
  if (lambda > 0) guard = std::max(guard, 1 / lambda);
  return guard;
}

MonitorEvaluation Recertifier::Evaluate(const RawSeries& series, const LoadOptions& load) {
  MonitorEvaluation evaluation;
  const bool may_warm = q_.size() > 0 && (relearn_every_ <= 0 || since_learning_ < relearn_every_);
  // The differentiator window is chosen from the data when learning and
  // kept for the warm checks in between (choosing it is most of the cost of
  // building a dataset; noise and sampling rate change slowly).
  LoadOptions fixed = load;
  if (!load.smooth_seconds && smooth_seconds_ > 0) fixed.smooth_seconds = smooth_seconds_;
  const LoadOptions& warm_load = may_warm ? fixed : load;
  dataset_ = MakeDataset(series, warm_load);
  if (!may_warm) smooth_seconds_ = dataset_->smoothing_window;
  const Dataset& data = *dataset_;
  const double t_end = data.samples() > 0 ? data.time(data.samples() - 1) : 0;
  const double t_begin = data.samples() > 0 ? data.time(0) : 0;
  evaluation.judged_until = t_end;
  std::optional<Dataset> guarded_dataset;

  // A window that ends in a fresh excursion (a setpoint step, a gust) holds
  // large-V samples whose decay has not happened yet: no quadratic V can be
  // shown to decrease there. Before calling that an alarm, the window is
  // judged without its newest `guard` seconds; the result says so.
  const auto guarded = [&](const Eigen::MatrixXd& q,
                           double lambda) -> std::optional<CertifyResult> {
    const double guard = GuardSeconds(lambda);
    if (!(guard > 0) || t_end - guard - t_begin < kMinGuardedShare * (t_end - t_begin)) {
      return std::nullopt;
    }
    // Derivatives are estimated afresh on the shorter window: the fresh
    // excursion must not leak into them through the local fits.
    Dataset head;
    try {
      head = MakeDataset(HeadSeries(series, t_end - guard), fixed);
    } catch (const InputError&) {
      return std::nullopt;
    }
    std::optional<CertifyResult> result = TryQ(head, q, lambda, true);
    if (result) {
      evaluation.judged_until = head.time(head.samples() - 1);
      guarded_dataset = std::move(head);
      result->notes.push_back("monitor: the newest " +
                              std::to_string(t_end - evaluation.judged_until) +
                              " s (a fresh excursion) are not judged yet");
    }
    return result;
  };

  std::optional<CertifyResult> result;
  if (may_warm) {
    result = TryQ(data, q_, lambda_, true);
    if (!result) result = guarded(q_, lambda_);
    if (result) {
      evaluation.warm = true;
      result->notes.push_back(
          "monitor: the previous window's certificate re-verified (no re-learning)");
      ++since_learning_;
    }
  }
  if (!result && cold_wait_ > 0 && failed_q_.rows() == data.dimension()) {
    // Learning failed on a recent window: until the back-off has passed,
    // the candidate it produced is re-verified instead (the verdict is still
    // the verifier's on this window; only the search is skipped).
    --cold_wait_;
    result = TryQ(data, failed_q_, failed_lambda_, false);
    if (result && result->verdict != Verdict::kCertified) {
      if (std::optional<CertifyResult> head = guarded(failed_q_, failed_lambda_)) result = head;
    }
    if (result) {
      evaluation.warm = true;
      result->notes.push_back(
          "monitor: the last learned candidate re-verified (learning backs off)");
    }
  }
  if (!result) {
    if (may_warm && !load.smooth_seconds) {
      dataset_ = MakeDataset(series, load);
      smooth_seconds_ = dataset_->smoothing_window;
      fixed.smooth_seconds = smooth_seconds_;
    }
    CertifyResult learned = Certify(data, options_);
    since_learning_ = 0;
    const bool usable = learned.q.size() > 0 && learned.q.allFinite() && learned.q.norm() > 0;
    if (learned.verdict != Verdict::kCertified && usable) {
      result = guarded(learned.q, learned.lambda);
    }
    if (!result && learned.verdict != Verdict::kCertified && usable) {
      failed_q_ = learned.q;
      failed_lambda_ = learned.lambda;
      backoff_ = std::min(2 * backoff_ + 1, kMaxBackoff);
      cold_wait_ = backoff_;
    }
    if (!result) {
      evaluation.judged_until = t_end;
      result = std::move(learned);
    }
  }
  if (result->verdict == Verdict::kCertified) {
    q_ = result->q;
    lambda_ = result->lambda;
    backoff_ = 0;
    cold_wait_ = 0;
  }
  FillEvaluation(*result, &evaluation);
  if (evaluation.judged_until < t_end && evaluation.status == Verdict::kCertified) {
    evaluation.reason = "certified up to t = " + FormatTime(evaluation.judged_until) +
                        "; the newest " + FormatTime(t_end - evaluation.judged_until) +
                        " s hold a fresh excursion, not judged yet";
  }
  evaluation.samples = data.samples();
  last_ = std::move(result);
  // The certificate file describes the data its verdict rests on.
  if (evaluation.judged_until < t_end && guarded_dataset) {
    window_dataset_ = std::move(dataset_);
    dataset_ = std::move(guarded_dataset);
  } else {
    window_dataset_.reset();
  }
  return evaluation;
}

RawSeries HeadSeries(const RawSeries& series, double until) {
  const Eigen::Index n = series.time.size();
  Eigen::Index k = 0;
  while (k < n && series.time(k) <= until) ++k;
  RawSeries out;
  out.source = series.source;
  out.axes = series.axes;
  out.time = series.time.head(k);
  const auto head = [&](const Eigen::MatrixXd& m) {
    return m.rows() == n ? Eigen::MatrixXd(m.topRows(k)) : m;
  };
  out.reference = head(series.reference);
  out.state = head(series.state);
  out.error = head(series.error);
  out.error_rate = head(series.error_rate);
  out.error_accel = head(series.error_accel);
  return out;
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
