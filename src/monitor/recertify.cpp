#include "monitor/recertify.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "lyapcert/error.h"
#include "lyapcert/input_model.h"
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

// Growth the log's own reference and inputs do not explain needs no
// confirmation: the confirmation and the persistence guard against a Q
// learned elsewhere and against a push the log does not hold (a setpoint
// move beside precomputed errors), and here the log holds what drives the
// error. A sparse log (a sample every 20-70 s) could not alert within a
// minute otherwise. (The orbit evidence is not exempt: on the first seconds
// of a stable two-axis loop its free-motion fit can come out undamped.)
bool StandsAtOnce(const CertifyResult& result, const Dataset& data) {
  const bool drivers_logged = data.reference.size() > 0 || data.input.cols() > 0;
  return result.verdict == Verdict::kNotCertified && result.verification.growth.decisive &&
         drivers_logged;
}

}  // namespace

Recertifier::Recertifier(CertifyOptions options, int relearn_every, double guard_seconds,
                         double confirm_seconds)
    : options_(std::move(options)),
      relearn_every_(relearn_every),
      guard_seconds_(guard_seconds),
      confirm_seconds_(confirm_seconds) {
  options_.progress = {};
}

Recertifier::~Recertifier() { (void)AwaitLearning(); }

void Recertifier::Reset() {
  (void)AwaitLearning();
  job_ = {};
  fresh_.reset();
  failed_.reset();
  certified_.reset();
  gain_columns_.clear();
  gain_rows_ = 0;
  backoff_ = cold_wait_ = 0;
  since_learning_ = 0;
  not_certified_since_.reset();
  last_.reset();
}

double Recertifier::AwaitLearning() {
  if (!job_.valid()) return 0;
  const auto start = std::chrono::steady_clock::now();
  job_.wait();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

Eigen::MatrixXd Recertifier::GainFor(const Dataset& data) const {
  std::vector<std::string> names;
  Eigen::MatrixXd gain(data.dimension(), 0);
  if (gain_rows_ == data.dimension() && !gain_columns_.empty()) {
    gain.resize(data.dimension(), static_cast<Eigen::Index>(gain_columns_.size()));
    Eigen::Index j = 0;
    for (const auto& [name, column] : gain_columns_) {
      names.push_back(name);
      gain.col(j++) = column;
    }
  }
  return GainForInputs(data, names, gain);
}

Eigen::MatrixXd Recertifier::WindowGain(const Dataset& data) const {
  if (gain_cache_data_ == &data && gain_cache_samples_ == data.samples()) return gain_cache_;
  // B as Certify would identify it on this window (least squares on the
  // accelerations, knowing nothing of V): a window holding a large move
  // identifies its own gain best. An input this window cannot identify (it
  // hardly moves here) keeps the gain of the last certificate for it.
  Eigen::MatrixXd gain = GainFor(data);
  if (data.input.cols() > 0) {
    const InputModel own = IdentifyInputModel(data);
    for (Eigen::Index j = 0; j < own.gain.cols() && j < gain.cols(); ++j) {
      const auto s = static_cast<std::size_t>(j);
      if (s < own.identified.size() && own.identified[s]) gain.col(j) = own.gain.col(j);
    }
  }
  gain_cache_data_ = &data;
  gain_cache_samples_ = data.samples();
  gain_cache_ = gain;
  return gain;
}

void Recertifier::RememberGain(const InputModel& input) {
  if (input.gain.rows() != gain_rows_) {
    gain_columns_.clear();
    gain_rows_ = input.gain.rows();
  }
  for (Eigen::Index j = 0; j < input.gain.cols(); ++j) {
    const auto s = static_cast<std::size_t>(j);
    if (s >= input.names.size()) break;
    // A column the window could not identify (the input never moved) keeps
    // what an earlier window identified.
    if (s < input.identified.size() && !input.identified[s]) continue;
    gain_columns_[input.names[s]] = input.gain.col(j);
  }
}

std::optional<CertifyResult> Recertifier::TryQ(const Dataset& data, const Eigen::MatrixXd& q,
                                               double lambda_hint, bool certified_only) const {
  if (q.rows() != data.dimension() || data.samples() < 4) return std::nullopt;
  const Eigen::MatrixXd gain = WindowGain(data);
  // The rate the certificate is stated at: the user's λ, or — as Certify
  // does — half the best rate this Q certifies on the window. Verify
  // computes that best rate; the hint (the previous stated rate) is tried
  // first and kept while it stays within 10 % of half of it.
  double lambda = options_.lambda.value_or(lambda_hint);
  const Verifier verifier(data, gain);
  Verification verification = verifier.Verify(q, lambda, options_.verify);
  if (!options_.lambda) {
    const double half = 0.5 * verification.lambda_max;
    if (!(half > 0) && certified_only) return std::nullopt;
    if (half > 0 && std::abs(lambda - half) > kRestateTolerance * half) {
      // The rate search is not repeated: λ_max does not depend on the λ
      // the certificate is stated at.
      lambda = half;
      VerifyOptions at_half = options_.verify;
      at_half.compute_rate = false;
      const double lambda_max = verification.lambda_max;
      verification = verifier.Verify(q, lambda, at_half);
      verification.lambda_max = lambda_max;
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
  result.verify_options = options_.verify;
  result.input.names = data.input_names;
  result.input.gain = gain;
  result.input.identified.assign(data.input_names.size(), false);
  for (std::size_t j = 0; j < data.input_names.size(); ++j) {
    result.input.identified[j] = gain.col(static_cast<Eigen::Index>(j)).squaredNorm() > 0;
  }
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

void Recertifier::StartLearning(const RawSeries& series, const LoadOptions& load) {
  CertifyOptions options = options_;
  // One core stays free for the evaluations (and the system being watched).
  if (options.threads == 0) {
    options.threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) - 1);
  }
  since_learning_ = 0;
  job_ = std::async(std::launch::async, [series, load, options]() {
    Learned learned;
    // The differentiator window is chosen from the data here, off the
    // evaluation path; the evaluations keep it until the next learning.
    const Dataset data = MakeDataset(series, load);
    learned.axis_windows = data.axis_windows;
    learned.result = Certify(data, options);
    return learned;
  });
}

void Recertifier::AdoptLearning() {
  if (!job_.valid()) return;
  if (job_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
  try {
    Learned learned = job_.get();
    const CertifyResult& r = learned.result;
    if (!learned.axis_windows.empty()) axis_windows_ = learned.axis_windows;
    if (r.q.size() > 0 && r.q.allFinite() && r.q.norm() > 0) {
      RememberGain(r.input);
      fresh_ = Candidate{r.q, r.lambda, "the certificate learned on a recent window"};
    }
  } catch (const std::exception&) {
    // A window too small to learn from: nothing to adopt (retried later).
  }
  job_ = {};
}

Recertifier::Window Recertifier::PrepareWindow(const RawSeries& series, const LoadOptions& load) {
  Window w;
  w.series = &series;
  gain_cache_data_ = nullptr;
  // The differentiator window is chosen from the data when learning and
  // kept for the evaluations in between (choosing it is most of the cost
  // of building a dataset; noise and sampling rate change slowly).
  w.fixed = load;
  if (!load.smooth_seconds) w.fixed.axis_smooth_seconds = axis_windows_;
  dataset_ = MakeDataset(series, w.fixed);
  if (!load.smooth_seconds && axis_windows_.empty()) {
    axis_windows_ = dataset_->axis_windows;  // the first window's choice, until a learning
    w.fixed.axis_smooth_seconds = axis_windows_;
  }
  const Dataset& data = *dataset_;
  if (fresh_ && fresh_->q.rows() != data.dimension()) fresh_.reset();
  if (certified_ && certified_->q.rows() != data.dimension()) certified_.reset();
  if (failed_ && failed_->q.rows() != data.dimension()) failed_.reset();
  w.t_end = data.samples() > 0 ? data.time(data.samples() - 1) : 0;
  w.t_begin = data.samples() > 0 ? data.time(0) : 0;
  w.judged_until = w.t_end;
  return w;
}

// A window that ends in a fresh excursion (a setpoint step, a gust) holds
// large-V samples whose decay has not happened yet: no quadratic V can be
// shown to decrease there. Before calling that an alarm, the window is
// judged without its newest `guard` seconds; the result says so.
std::optional<CertifyResult> Recertifier::TryGuarded(const Candidate& c, Window& w) {
  const double guard = GuardSeconds(c.lambda);
  if (!(guard > 0) || w.t_end - guard - w.t_begin < kMinGuardedShare * (w.t_end - w.t_begin)) {
    return std::nullopt;
  }
  // Derivatives are estimated afresh on the shorter window: the fresh
  // excursion must not leak into them through the local fits.
  if (guard != w.head_guard) {
    w.head_guard = guard;
    w.head.reset();
    try {
      w.head = MakeDataset(HeadSeries(*w.series, w.t_end - guard), w.fixed);
    } catch (const InputError&) {
      return std::nullopt;
    }
  }
  if (!w.head) return std::nullopt;
  std::optional<CertifyResult> result = TryQ(*w.head, c.q, c.lambda, true);
  if (result) {
    w.judged_until = w.head->time(w.head->samples() - 1);
    w.guarded = *w.head;
    result->notes.push_back("monitor: the newest " + std::to_string(w.t_end - w.judged_until) +
                            " s (a fresh excursion) are not judged yet");
  }
  return result;
}

std::optional<CertifyResult> Recertifier::JudgeCandidates(Window& w, const Candidate** chosen) {
  *chosen = nullptr;
  // At most two: the failed candidate only stands in for a missing one.
  std::vector<Candidate*> candidates;
  for (std::optional<Candidate>* c : {&fresh_, &certified_, &failed_}) {
    if (*c && candidates.size() < 2) candidates.push_back(&**c);
  }
  std::optional<CertifyResult> primary;
  for (Candidate* c : candidates) {
    std::optional<CertifyResult> r = TryQ(*dataset_, c->q, c->lambda, false);
    if (!r) continue;
    if (r->verdict == Verdict::kCertified) {
      *chosen = c;
      return r;
    }
    // The trailing guard is tried with the newest candidate only (each
    // try costs a dataset and a verification).
    const bool newest = !primary;
    if (!primary) primary = std::move(r);
    if (!newest) continue;
    if (std::optional<CertifyResult> g = TryGuarded(*c, w)) {
      *chosen = c;
      return g;
    }
  }
  return primary;
}

void Recertifier::ScheduleLearning(bool certified, bool was_fresh, bool no_candidates,
                                   const RawSeries& series, const LoadOptions& load) {
  if (job_.valid()) return;
  if (!certified) {
    if (no_candidates || cold_wait_ == 0) {
      StartLearning(series, load);
    } else if (!was_fresh) {
      --cold_wait_;
    }
  } else if (relearn_every_ > 0 && since_learning_ >= relearn_every_) {
    StartLearning(series, load);
  }
}

void Recertifier::ApplyPersistence(bool provisional, bool stands_at_once, double t_end,
                                   MonitorEvaluation* evaluation) {
  if (evaluation->status == Verdict::kNotCertified) {
    if (!not_certified_since_) not_certified_since_ = t_end;
  } else {
    not_certified_since_.reset();
  }
  if (stands_at_once) {
    // StandsAtOnce: nothing to confirm.
  } else if (provisional) {
    evaluation->status = Verdict::kInconclusive;
    evaluation->reason = "the previous certificate fails here (" + evaluation->reason +
                         "); a Q is being learned on this window to confirm";
  } else if (evaluation->status == Verdict::kNotCertified &&
             last_status_ != Verdict::kNotCertified &&
             t_end - *not_certified_since_ < confirm_seconds_) {
    // Only a turn to not_certified waits to be confirmed: one that continues
    // a standing alert (growth that stood at once, say) is the same alert.
    evaluation->status = Verdict::kInconclusive;
    evaluation->reason = "not certified since t = " + FormatTime(*not_certified_since_) + " (" +
                         evaluation->reason + "); an alert needs it to last " +
                         FormatTime(confirm_seconds_) + " s";
  }
  last_status_ = evaluation->status;
}

MonitorEvaluation Recertifier::Evaluate(const RawSeries& series, const LoadOptions& load) {
  MonitorEvaluation evaluation;
  AdoptLearning();
  Window w = PrepareWindow(series, load);
  const bool no_candidates = !fresh_ && !certified_ && !failed_;
  const bool certified_first = !fresh_ && certified_.has_value();
  const bool was_fresh = fresh_.has_value();

  const Candidate* chosen = nullptr;
  std::optional<CertifyResult> result = JudgeCandidates(w, &chosen);
  const bool certified = chosen != nullptr;
  if (certified) {
    evaluation.warm = !(was_fresh && chosen == &*fresh_);
    certified_ = Candidate{chosen->q, result->lambda, chosen->what};
    result->notes.push_back(evaluation.warm ? "monitor: the previous certificate re-verified"
                                            : "monitor: a certificate learned in the background, "
                                              "verified on this window");
    backoff_ = 0;
    cold_wait_ = 0;
    ++since_learning_;
  } else if (result) {
    evaluation.warm = !was_fresh;
  }
  // A turn to not_certified decided by a Q learned on an older window (the
  // last certified one) is confirmed, at the next evaluation, by a Q learned
  // on this window: until then it is inconclusive (one evaluation of delay).
  bool provisional = false;
  if (!certified && result && result->verdict == Verdict::kNotCertified && !was_fresh &&
      last_status_ != Verdict::kNotCertified && certified_first) {
    provisional = true;
    if (!job_.valid()) cold_wait_ = 0;  // the confirmation needs a learning now
  }
  if (was_fresh) {
    // The fresh candidate has been tried: it certified (it is now the
    // certified one) or it becomes the failed one, and learning backs off.
    if (!certified) {
      failed_ = fresh_;
      backoff_ = std::min(2 * backoff_ + 1, kMaxBackoff);
      cold_wait_ = backoff_;
    }
    fresh_.reset();
  }
  ScheduleLearning(certified, was_fresh, no_candidates, series, load);
  evaluation.learning = job_.valid();

  evaluation.samples = dataset_->samples();
  evaluation.judged_until = w.judged_until;
  if (!result) {
    evaluation.status = Verdict::kInconclusive;
    evaluation.reason = "no certificate to verify yet: the first one is being learned";
    window_dataset_.reset();
    return evaluation;
  }
  FillEvaluation(*result, &evaluation);
  ApplyPersistence(provisional, StandsAtOnce(*result, *dataset_), w.t_end, &evaluation);
  if (evaluation.judged_until < w.t_end && evaluation.status == Verdict::kCertified) {
    evaluation.reason = "certified up to t = " + FormatTime(evaluation.judged_until) +
                        "; the newest " + FormatTime(w.t_end - evaluation.judged_until) +
                        " s hold a fresh excursion, not judged yet";
  }
  last_ = std::move(result);
  // The certificate file describes the data its verdict rests on.
  if (evaluation.judged_until < w.t_end && w.guarded) {
    window_dataset_ = std::move(dataset_);
    dataset_ = std::move(w.guarded);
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
  out.reference_rate = head(series.reference_rate);
  out.reference_accel = head(series.reference_accel);
  out.input = head(series.input);
  out.input_names = series.input_names;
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
