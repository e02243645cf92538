// Certify: a learner proposes, the verifier decides (DESIGN.md).
#include "lyapcert/certify.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "certify/summary_lines.h"
#include "learn/neural/objectives.h"
#include "learn/neural/scaled_rows.h"
#include "lyapcert/error.h"
#include "support/option_check.h"

namespace lyapcert {
namespace {

// Rate the learner trains at when λ is not given, in scaled time units
// (1/rate_scale ≈ the loop's oscillation period / 2π): slow enough for
// lightly damped loops (V decays at ≈ 2ζ in these units). The verdict does
// not use it: it comes from the best certifiable rate of the learned Q.
constexpr double kDefaultTrainingRateScaled = 0.1;

// A second training runs at the rate of the free motion fitted to the log
// (−2·max Re λ(Â): the best rate of a quadratic V for that linear model),
// when the fit explains at least half of the accelerations' variance and
// that rate is well above the default: a Q learned near the loop's own rate
// certifies more of it (docs/learner.md). It only proposes candidates.
constexpr double kRefitMinRSquared = 0.5;
constexpr double kRefitMinRatio = 1.5;
// Salt of the second training's seed (its restarts differ from the first's).
constexpr std::uint64_t kRefitSeedSalt = 0x9e3779b97f4a7c15ULL;

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

int ResolveThreads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw > 0 ? static_cast<int>(hw) : 1;
}

std::vector<std::string> StateNames(const std::vector<std::string>& axes) {
  std::vector<std::string> names;
  names.reserve(2 * axes.size());
  const bool one = axes.size() == 1;
  for (const auto& a : axes) names.push_back(one ? "e" : "e_" + a);
  for (const auto& a : axes) names.push_back(one ? "ė" : "ė_" + a);
  return names;
}

// Orders candidates: certified first, then by the figure the user cares about.
struct Candidate {
  Eigen::MatrixXd q;
  int run = -1;
  double refit_rate = 0;  // > 0: from the second training, at this rate (1/s)
  double rate = 0;        // best certifiable λ of this Q
  Verification verification;
  double final_loss = std::numeric_limits<double>::infinity();
};

double WorstBoundRatio(const Verification& v) {
  double worst = 0;
  for (const auto& a : v.axes) worst = std::max(worst, a.bound_ratio);
  return worst;
}

int VerdictRank(Verdict v) {
  switch (v) {
    case Verdict::kCertified:
      return 0;
    case Verdict::kInconclusive:
      return 1;
    case Verdict::kNotCertified:
      return 2;
    case Verdict::kNotRun:
      return 3;
  }
  return 3;
}

// Best certifiable rates already searched, by exact Q: a rate search costs
// ≈ 15 verdicts, and the same Q often comes back (the chosen candidate, the
// convex cross-check's Q under --method convex). Each search starts from the
// best rate found so far (the candidates' rates are alike), else `hint`.
class RateMemo {
 public:
  RateMemo(const Verifier& verifier, const VerifyOptions& options, double hint)
      : verifier_(verifier), options_(options), hint_(hint) {}
  double operator()(const Eigen::MatrixXd& q) {
    for (const auto& [known, rate] : known_) {
      if (known.rows() == q.rows() && known.cols() == q.cols() && known == q) return rate;
    }
    const double rate = verifier_.CertifiableRate(q, options_, best_ > 0 ? best_ : hint_);
    Remember(q, rate);
    return rate;
  }
  void Remember(const Eigen::MatrixXd& q, double rate) {
    known_.emplace_back(q, rate);
    best_ = std::max(best_, rate);
  }

 private:
  const Verifier& verifier_;
  const VerifyOptions& options_;
  double hint_ = 0;
  double best_ = 0;
  std::vector<std::pair<Eigen::MatrixXd, double>> known_;
};

// Q̃ = ToScaled(q) normalised to tr Q̃ = n, the learners' normalisation.
Eigen::MatrixXd NormalisedScaled(const ScaledData& scaled, const Eigen::MatrixXd& q) {
  Eigen::MatrixXd qs = ToScaled(scaled, q);
  qs *= static_cast<double>(qs.rows()) / qs.trace();
  return qs;
}

// max_i c̃_i of the normalised Q̃ (c̃ is linear in Q̃).
double ScaledEpsilon(const ScaledData& scaled, const Eigen::MatrixXd& q, double lambda_scaled) {
  const Eigen::MatrixXd qs = NormalisedScaled(scaled, q);
  const Eigen::MatrixXd xq = scaled.xi * qs;
  const Eigen::VectorXd c =
      (xq.cwiseProduct(2.0 * scaled.xi_dot + lambda_scaled * scaled.xi)).rowwise().sum();
  return c.maxCoeff();
}

// `solved`: the max-objective solve at the same rate, when the learner already ran it.
ConvexCrossCheck CrossCheck(const Dataset& data, const ScaledData& scaled, double lambda_scaled,
                            const Eigen::MatrixXd& learned_q, const CertifyOptions& options,
                            const std::optional<ConvexResult>& solved, RateMemo& rate_of,
                            const LearnResult& learning) {
  ConvexCrossCheck check;
  const ConvexResult convex =
      solved ? *solved : SolveConvex(scaled, data.time, lambda_scaled, options.convex);
  check.status = convex.status;
  check.message = convex.message;
  check.epsilon_scaled = convex.epsilon_scaled;
  if (convex.q_scaled.size() > 0 && convex.q_scaled.allFinite()) {
    check.q = ToPhysical(scaled, convex.q_scaled);
    check.lambda_max = rate_of(check.q);
    check.hinge_loss =
        internal::HingeLoss(scaled, convex.q_scaled, lambda_scaled, options.neural.gamma);
    if (learned_q.size() > 0 && learned_q.allFinite() && learned_q.trace() > 0) {
      check.gap_scaled = ScaledEpsilon(scaled, learned_q, lambda_scaled) - convex.epsilon_scaled;
    }
  }
  if (convex.epsilon_scaled > 0 && convex.witness_bound > 0) {
    check.witness = convex.witness;
    check.witness_bound = convex.witness_bound;
  }
  const ConvexRate rate = SolveConvexRate(scaled, options.convex);
  check.lambda_strict = rate.lambda_scaled * scaled.rate_scale;
  // The neural optimiser's best, the lowest loss any restart reached (each
  // candidate is its run's lowest-loss Q; the verdict then picks by rate),
  // against the exact optimum of that loss. Nothing to compare if every
  // restart diverged.
  double lowest = std::numeric_limits<double>::infinity();
  for (const TrainingRun& run : learning.runs) {
    if (run.diverged) continue;
    for (double loss : run.loss) lowest = std::min(lowest, loss);
  }
  if (options.method == Method::kNeural && std::isfinite(lowest)) {
    ConvexOptions co = options.convex;
    co.objective = ConvexObjective::kHinge;
    co.hinge_gamma = options.neural.gamma;
    // The optimum of the loss the learner minimised: on the same samples.
    const ConvexResult hinge =
        SolveConvex(LossSamples(scaled, options.neural.loss_samples), lambda_scaled, co);
    check.hinge_status = hinge.status;
    check.hinge_optimum = hinge.objective_scaled;
    check.hinge_learned = lowest;
  }
  return check;
}

}  // namespace

std::string_view to_string(Method method) {
  switch (method) {
    case Method::kNeural:
      return "neural";
    case Method::kPaper:
      return "paper";
    case Method::kConvex:
      return "convex";
  }
  return "neural";
}

Method MethodFromString(std::string_view name) {
  for (Method m : {Method::kNeural, Method::kPaper, Method::kConvex}) {
    if (to_string(m) == name) return m;
  }
  throw InputError("", 0, "method",
                   "unknown method '" + std::string(name) + "' (expected neural, paper or convex)");
}

// Fields are named as the CLI's flags (one `epochs` for either learner), so
// the CLI can name the flag; the learners check what depends on the data
// (max_condition against the dimension) with their own field names.
void CertifyOptions::Validate() const {
  using internal::RequireOption;
  if (lambda) {
    RequireOption(std::isfinite(*lambda) && *lambda >= 0, "lambda", "a finite number >= 0",
                  *lambda);
  }
  RequireOption(threads >= 0, "threads", ">= 0 (0 = all cores)", threads);
  RequireOption(neural.epochs >= 1, "epochs", ">= 1", neural.epochs);
  RequireOption(neural.restarts >= 1, "restarts", ">= 1", neural.restarts);
  RequireOption(neural.gamma >= 0, "gamma", ">= 0", neural.gamma);
  RequireOption(neural.learning_rate > 0, "learning_rate", "> 0", neural.learning_rate);
  if (neural.hidden.empty()) throw InputError("", 0, "hidden", "needs at least one hidden layer");
  for (int w : neural.hidden) RequireOption(w >= 1 && w <= 4096, "hidden", "in [1, 4096]", w);
  RequireOption(paper.epochs >= 1, "epochs", ">= 1", paper.epochs);
  RequireOption(paper.max_restarts >= 1, "restarts", ">= 1", paper.max_restarts);
  RequireOption(verify.violation_budget >= 0 && verify.violation_budget < 1, "violation_budget",
                "in [0, 1)", verify.violation_budget);
  RequireOption(verify.confidence > 0 && verify.confidence < 1, "confidence", "in (0, 1)",
                verify.confidence);
  RequireOption(verify.max_bound_ratio > 0, "max_bound_ratio", "> 0", verify.max_bound_ratio);
}

CertifyOptions CertifySettings::Options() const {
  if (optimizer != "adam" && optimizer != "gd") {
    throw InputError("", 0, "optimizer",
                     "unknown optimizer '" + optimizer + "' (expected adam or gd)");
  }
  CertifyOptions o;
  o.method = MethodFromString(method);
  o.lambda = lambda;
  o.seed = seed;
  o.threads = threads;
  if (o.method == Method::kPaper) {
    if (gamma) o.paper.gamma = *gamma;
    if (epochs) o.paper.epochs = *epochs;
    if (restarts) o.paper.max_restarts = *restarts;
    if (learning_rate) o.paper.learning_rate = *learning_rate;
    if (!hidden.empty()) o.paper.hidden = hidden;
    if (lambda) o.paper.lambda = *lambda;
  } else {
    if (gamma) o.neural.gamma = *gamma;
    if (epochs) o.neural.epochs = *epochs;
    if (restarts) o.neural.restarts = *restarts;
    if (learning_rate) o.neural.learning_rate = *learning_rate;
    if (!hidden.empty()) o.neural.hidden = hidden;
  }
  o.neural.optimizer = optimizer == "gd" ? Optimizer::kGradientDescent : Optimizer::kAdam;
  o.verify.violation_budget = violation_budget;
  o.verify.confidence = confidence;
  o.cross_check = !no_cross_check;
  return o;
}

std::string FormatQuadratic(const Eigen::MatrixXd& q, const std::vector<std::string>& axes) {
  const std::vector<std::string> names = StateNames(axes);
  std::ostringstream s;
  s.precision(4);
  s << "V = ";
  bool first = true;
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    for (Eigen::Index j = i; j < q.cols(); ++j) {
      const double coeff = (i == j ? 1.0 : 2.0) * q(i, j);
      if (coeff == 0) continue;
      s << (first ? (coeff < 0 ? "-" : "") : (coeff < 0 ? " - " : " + ")) << std::abs(coeff) << "·";
      const auto& a = names[static_cast<std::size_t>(i)];
      const auto& b = names[static_cast<std::size_t>(j)];
      if (i == j) {
        s << a << "²";
      } else {
        s << a << "·" << b;
      }
      first = false;
    }
  }
  if (first) s << "0";
  return s.str();
}

namespace {

// The rate the learners train at: the user's λ, the reference method's
// own fixed question (λ = 0.1 /s), or a default in scaled units.
struct TrainingRate {
  bool given = false;
  double fixed = 0;   // the given λ (physical)
  double scaled = 0;  // λ̃ the learners use
};

TrainingRate ChooseTrainingRate(const CertifyOptions& options, const ScaledData& scaled) {
  const std::optional<double> given =
      options.lambda
          ? options.lambda
          : (options.method == Method::kPaper ? std::optional<double>(options.paper.lambda)
                                              : std::nullopt);
  // A plain pair of values from here on (GCC 12 misreads the optional as
  // maybe-uninitialised once the ranking lambda is inlined).
  TrainingRate rate;
  rate.given = given.has_value();
  rate.fixed = given.value_or(0.0);
  rate.scaled = rate.given ? rate.fixed / scaled.rate_scale : kDefaultTrainingRateScaled;
  return rate;
}

std::vector<Candidate> NeuralCandidates(const ScaledData& scaled, double lambda_scaled,
                                        const CertifyOptions& options, const Dataset& data,
                                        CertifyResult* result) {
  result->learning = LearnNeural(scaled, lambda_scaled, options.neural, options.seed,
                                 result->timings.threads, options.progress);
  if (result->learning.loss_samples < data.samples()) {
    result->notes.push_back("neural: the loss read an even stride of " +
                            std::to_string(result->learning.loss_samples) + " of the " +
                            std::to_string(data.samples()) +
                            " samples (the search); the verifier read every sample");
  }
  std::vector<Candidate> candidates;
  for (std::size_t r = 0; r < result->learning.runs.size(); ++r) {
    const TrainingRun& run = result->learning.runs[r];
    if (run.diverged || !run.q_physical.allFinite()) continue;
    Candidate c;
    c.q = run.q_physical;
    c.run = static_cast<int>(r);
    if (!run.loss.empty()) c.final_loss = run.loss.back();
    candidates.push_back(std::move(c));
  }
  return candidates;
}

// The second training (kRefit*): its lowest-loss run, learned at the rate
// of the free motion fitted to the log (`fit`, the verifier's); none when
// the fit does not explain the log or its rate is not well above
// `lambda_scaled`. One run only: each candidate costs a full verification
// (the rate search), and the restarts of one training differ little in rate.
std::optional<Candidate> RefitCandidate(const ScaledData& scaled, double lambda_scaled,
                                        const CertifyOptions& options, const AutonomousFit& fit,
                                        int threads) {
  const double fitted = -2 * fit.spectral_abscissa;  // 1/s
  const double fitted_scaled = fitted / scaled.rate_scale;
  if (!(fit.r_squared >= kRefitMinRSquared) || !(fitted_scaled > kRefitMinRatio * lambda_scaled)) {
    return std::nullopt;
  }
  const LearnResult refit =
      LearnNeural(scaled, fitted_scaled, options.neural, options.seed ^ kRefitSeedSalt, threads);
  const TrainingRun* best = nullptr;
  for (const TrainingRun& run : refit.runs) {
    if (run.diverged || !run.q_physical.allFinite() || run.loss.empty()) continue;
    if (best == nullptr || run.loss.back() < best->loss.back()) best = &run;
  }
  if (best == nullptr) return std::nullopt;
  Candidate c;
  c.q = best->q_physical;
  c.refit_rate = fitted;
  c.final_loss = best->loss.back();
  return c;
}

// The reference reports the Q of its accepted run (else of its last try).
std::vector<Candidate> PaperCandidates(const Dataset& data, const CertifyOptions& options,
                                       CertifyResult* result) {
  result->learning = LearnPaper(data, options.paper, options.seed, options.progress);
  int chosen = -1;
  for (std::size_t r = 0; r < result->learning.runs.size(); ++r) {
    if (result->learning.runs[r].accepted) chosen = static_cast<int>(r);
  }
  if (chosen < 0) {
    chosen = static_cast<int>(result->learning.runs.size()) - 1;
    result->notes.push_back("paper: no restart passed the reference's acceptance test");
  } else {
    result->notes.push_back("paper: restart " + std::to_string(chosen + 1) +
                            " passed the reference's acceptance test");
  }
  std::vector<Candidate> candidates;
  if (chosen >= 0) {
    const TrainingRun& run = result->learning.runs[static_cast<std::size_t>(chosen)];
    if (!run.diverged && run.q_physical.allFinite()) {
      Candidate c;
      c.q = run.q_physical;
      c.run = chosen;
      candidates.push_back(std::move(c));
    } else {
      result->notes.push_back("paper: training diverged (NaN/Inf) on the raw data");
    }
  }
  return candidates;
}

// Both the paper's max criterion and its CVaR relaxation at the violation
// budget; the verifier picks (docs/convex.md). `convex_max`: the max
// solve, reused by the cross-check.
std::vector<Candidate> ConvexCandidates(const Dataset& data, const ScaledData& scaled,
                                        const TrainingRate& rate, const CertifyOptions& options,
                                        std::optional<ConvexResult>* convex_max,
                                        CertifyResult* result) {
  std::vector<Candidate> candidates;
  for (ConvexObjective objective : {ConvexObjective::kMax, ConvexObjective::kCvar}) {
    ConvexOptions co = options.convex;
    co.objective = objective;
    co.cvar_beta = std::max(options.verify.violation_budget, 1e-3);
    ConvexResult convex = SolveConvex(scaled, data.time, rate.scaled, co);
    if (convex.q_scaled.size() > 0 && convex.q_scaled.allFinite()) {
      Candidate c;
      c.q = ToPhysical(scaled, convex.q_scaled);
      c.final_loss = convex.objective_scaled;
      candidates.push_back(std::move(c));
    }
    if (objective == ConvexObjective::kMax) *convex_max = convex;
    if (convex.status != ConvexStatus::kOptimal) {
      result->notes.push_back(
          std::string("convex (") + (objective == ConvexObjective::kMax ? "max" : "cvar") +
          "): " + std::string(to_string(convex.status)) + ": " + convex.message);
    }
  }
  // Without a given λ the question is the best rate: the Q of the exact
  // rate programme (Dinkelbach) is a candidate too. On clean data it
  // attains the best quadratic rate, which a Q optimal at one fixed λ need not.
  if (!rate.given) {
    const ConvexRate best = SolveConvexRate(scaled, options.convex);
    if (best.q_scaled.size() > 0 && best.q_scaled.allFinite() && best.lambda_scaled > 0) {
      Candidate c;
      c.q = ToPhysical(scaled, best.q_scaled);
      c.final_loss = -best.lambda_scaled;
      candidates.push_back(std::move(c));
    }
  }
  return candidates;
}

// Nothing to verify: an honest "not certified" with the reason.
void NoCandidate(const Dataset& data, const TrainingRate& rate, const ScaledData& scaled,
                 CertifyResult* result) {
  result->verdict = Verdict::kNotCertified;
  result->verification.verdict = Verdict::kNotCertified;
  result->verification.reason = "the learner produced no usable Q (diverged or failed)";
  result->lambda = rate.given ? rate.fixed : rate.scaled * scaled.rate_scale;
  result->q = Eigen::MatrixXd::Zero(data.dimension(), data.dimension());
  result->l = result->q;
}

// The best verified candidate wins: by verdict and bound at a given λ,
// else by certifiable rate; then by loss.
void ChooseCandidate(std::vector<Candidate>& candidates, const TrainingRate& rate,
                     const ScaledData& scaled, const Verifier& verifier, RateMemo& rate_of,
                     const CertifyOptions& options, CertifyResult* result) {
  for (Candidate& c : candidates) {
    if (rate.given) {
      c.verification = verifier.Verify(c.q, rate.fixed, options.verify);
      c.rate = c.verification.lambda_max;
      rate_of.Remember(c.q, c.rate);
    } else {
      c.rate = rate_of(c.q);
    }
  }
  const auto better = [&](const Candidate& a, const Candidate& b) {
    if (rate.given) {
      const int ra = VerdictRank(a.verification.verdict);
      const int rb = VerdictRank(b.verification.verdict);
      if (ra != rb) return ra < rb;
      const double wa = WorstBoundRatio(a.verification);
      const double wb = WorstBoundRatio(b.verification);
      if (wa != wb) return wa < wb;
    } else if (a.rate != b.rate) {
      return a.rate > b.rate;
    }
    return a.final_loss < b.final_loss;
  };
  const Candidate* best = &candidates.front();
  for (const Candidate& c : candidates) {
    if (better(c, *best)) best = &c;
  }
  result->best_run = best->run;
  result->q = best->q;
  if (best->refit_rate > 0) {
    std::ostringstream note;
    note << "neural: the certificate's Q is from a second training at lambda = " << best->refit_rate
         << " /s (the rate of the free motion fitted to the log; the runs "
         << "listed trained at " << rate.scaled * scaled.rate_scale << " /s)";
    result->notes.push_back(note.str());
  }
  result->verify_options = options.verify;
  if (rate.given) {
    result->lambda = rate.fixed;
    result->verification = best->verification;
  } else {
    // Without a given λ the certificate is stated at half the best
    // certifiable rate: a margin on the rate and a tighter bound (docs/verdict.md).
    VerifyOptions rank_options = options.verify;
    rank_options.compute_rate = false;
    result->lambda = best->rate > 0 ? 0.5 * best->rate : rate.scaled * scaled.rate_scale;
    result->verification = verifier.Verify(result->q, result->lambda, rank_options);
    result->verification.lambda_max = best->rate;
    HoldToReportedRate(&result->verification);  // no candidate's rate: λ_train is not shown
  }
  result->verdict = result->verification.verdict;
  result->l = result->q.llt().matrixL();
  if (options.method == Method::kPaper) {
    std::ostringstream note;
    note << "paper: the reference would report epsilon = max(0, max_i c_i) = "
         << std::max(0.0, result->verification.epsilon_max) << " at lambda = " << result->lambda
         << " /s; the verdict above is lyapcert's verifier on the reference's (last-sample) Q";
    result->notes.push_back(note.str());
  }
}

}  // namespace

CertifyResult Certify(const Dataset& data, const CertifyOptions& options) {
  options.Validate();
  const auto t0 = Clock::now();
  if (data.dimension() == 0 || data.samples() < 4) {
    throw InputError(data.source, 0, "",
                     "too few samples to certify (" + std::to_string(data.samples()) + ")");
  }
  CertifyResult result;
  result.method = options.method;
  result.timings.threads = ResolveThreads(options.threads);
  // The input's share of ξ̇ is identified once; the learners fit Q to what
  // it does not explain (ξ̇ − Bw), the verifier checks V̇ − 2ξᵀQBw.
  result.input = IdentifyInputModel(data);
  const Eigen::MatrixXd& gain = result.input.gain;
  const double work = static_cast<double>(data.samples()) * data.dimension() * data.dimension();
  const bool cross_check = options.cross_check && work <= options.cross_check_max_work;
  // Every sample only where a convex programme reads them; else the stride
  // the neural loss reads (the paper's learner reads the dataset itself), so
  // a large log is not copied (docs/performance.md, "Memory at scale").
  const bool every_sample = options.method == Method::kConvex || cross_check;
  ScaledData scaled = internal::ScaleRows(
      data, gain, every_sample ? data.samples() : Eigen::Index{options.neural.loss_samples});
  const TrainingRate rate = ChooseTrainingRate(options, scaled);

  // The verifier's Q-independent parts (the fitted free motion among them,
  // which the second training reads) are computed once, before the search.
  const Verifier verifier(data, gain);

  // Search: the learner's candidates.
  std::vector<Candidate> candidates;
  std::optional<ConvexResult> convex_max;  // reused by the cross-check
  switch (options.method) {
    case Method::kNeural:
      candidates = NeuralCandidates(scaled, rate.scaled, options, data, &result);
      if (!rate.given) {
        std::optional<Candidate> refit = RefitCandidate(
            scaled, rate.scaled, options, verifier.autonomous(), result.timings.threads);
        if (refit) candidates.push_back(std::move(*refit));
      }
      break;
    case Method::kPaper:
      candidates = PaperCandidates(data, options, &result);
      break;
    case Method::kConvex:
      candidates = ConvexCandidates(data, scaled, rate, options, &convex_max, &result);
      break;
  }
  const auto t1 = Clock::now();
  result.timings.learn_seconds = Seconds(t0, t1);

  // Verification: every candidate on the whole log.
  RateMemo rate_of(verifier, options.verify, rate.scaled * scaled.rate_scale);
  if (candidates.empty()) {
    NoCandidate(data, rate, scaled, &result);
  } else {
    ChooseCandidate(candidates, rate, scaled, verifier, rate_of, options, &result);
  }
  result.lambda_train = rate.scaled * scaled.rate_scale;
  if (cross_check) {
    result.convex = CrossCheck(data, scaled, rate.scaled, result.q, options, convex_max, rate_of,
                               result.learning);
  } else if (options.cross_check) {
    result.notes.push_back("convex cross-check skipped: " + std::to_string(data.samples()) +
                           " samples at n = " + std::to_string(data.dimension()) +
                           " is above its size limit (use --method convex)");
  }
  scaled.xi.resize(0, 0);
  scaled.xi_dot.resize(0, 0);
  result.scaling = std::move(scaled);
  const auto t2 = Clock::now();
  result.timings.verify_seconds = Seconds(t1, t2);
  result.timings.total_seconds = Seconds(t0, t2);
  return result;
}

std::string CertifyResult::BriefReport() const {
  std::ostringstream s;
  s.precision(4);
  s << "verdict: " << to_string(verdict) << "\n";
  if (verdict == Verdict::kNotRun) return s.str();
  s << "  why: " << verification.reason << "\n";
  std::vector<std::string> axes;
  for (const auto& a : verification.axes) axes.push_back(a.name);
  if (q.size() > 0 && q.allFinite() && q.norm() > 0) s << "  " << FormatQuadratic(q, axes) << "\n";
  certify::WriteRateLine(s, lambda, verification.lambda_max);
  certify::WriteLevelLine(s, verification.level, verification.epsilon, verification.violations,
                          verification.samples_outside, verification.violation_rate);
  s << "  confidence: " << ConfidenceStatement(verification, verify_options) << "\n";
  if (input.inputs() > 0) {
    const Eigen::MatrixXd per_unit = ErrorPerUnitInput(q, input.gain, lambda);
    s << "  input (the reference's motion and logged inputs): "
      << 100 * verification.input_explained_share
      << "% of V's growth outside the set is explained by it\n";
    for (Eigen::Index j = 0; j < per_unit.cols(); ++j) {
      if (!input.identified[static_cast<std::size_t>(j)]) continue;
      s << "    " << input.names[static_cast<std::size_t>(j)]
        << " of 1 unit can hold the error at up to";
      for (Eigen::Index k = 0; k < per_unit.rows(); ++k) {
        s << (k ? ", " : " ") << "|" << verification.axes[static_cast<std::size_t>(k)].name << "| "
          << per_unit(k, j);
      }
      s << "\n";
    }
  }
  if (verification.growth.decisive || verification.growth.orbit) {
    s << "  evidence against contraction: error grew " << verification.growth.factor
      << "x (t = " << verification.growth.start_time << " to " << verification.growth.peak_time
      << "), " << (verification.growth.recovered ? "recovered" : "never recovered")
      << (verification.growth.orbit ? "; the orbit does not shrink" : "") << "\n";
  }
  for (const auto& a : verification.axes) {
    certify::WriteBoundLine(s, a.name, a.ultimate_bound, a.max_abs_error, a.bound_ratio,
                            to_string(a.verdict));
  }
  s << "  paper's epsilon (max over all samples) = " << verification.epsilon_max << "\n";
  if (convex.status != ConvexStatus::kNotRun) {
    s << "  convex optimum at lambda = " << lambda_train
      << " /s: epsilon~ = " << convex.epsilon_scaled << " (learned Q: +" << convex.gap_scaled
      << ", scaled units); its lambda_max = " << convex.lambda_max << " /s; ";
    if (convex.lambda_strict > 0) {
      s << "strict decrease on every sample up to " << convex.lambda_strict << " /s";
    } else {
      s << "no constant Q decreases on every sample (noise: worst growth " << -convex.lambda_strict
        << " /s)";
    }
    if (convex.status != ConvexStatus::kOptimal) s << " [" << to_string(convex.status) << "]";
    s << "\n";
    if (convex.hinge_status != ConvexStatus::kNotRun) {
      s << "  learner's lowest loss: " << convex.hinge_learned << ", exact optimum "
        << convex.hinge_optimum;
      if (convex.hinge_optimum > 0) {
        // Within the solver's tolerance the learner can land a hair below.
        double percent = 100 * (convex.hinge_learned / convex.hinge_optimum - 1);
        if (percent < 0 && percent > -5e-3) percent = 0;
        std::ostringstream above;
        above << std::fixed << std::setprecision(2) << percent;
        s << " (" << above.str() << "% above)";
      }
      if (convex.hinge_status != ConvexStatus::kOptimal)
        s << " [" << to_string(convex.hinge_status) << "]";
      s << "\n";
    }
    if (!convex.witness.empty() && verdict != Verdict::kCertified) {
      s << "  witness: no quadratic V decreases at that rate on every sample; decisive spans:";
      for (std::size_t i = 0; i < std::min<std::size_t>(3, convex.witness.size()); ++i) {
        s << " [" << convex.witness[i].begin << ", " << convex.witness[i].end << "]";
      }
      s << "\n";
    }
  }
  for (const auto& n : notes) s << "  note: " << n << "\n";
  s << "  method " << to_string(method) << ", " << timings.total_seconds << " s on "
    << timings.threads << " thread" << (timings.threads == 1 ? "" : "s") << "\n";
  return s.str();
}

std::string CertifyResult::FullReport() const {
  std::ostringstream s;
  s.precision(6);
  s << BriefReport();
  s << "  samples " << verification.samples << ", V max " << verification.v_max
    << ", cond(Q) scaled " << verification.condition_scaled << "\n";
  s << "  dV/dt + lambda V quantiles: q50 " << verification.epsilon_q50 << ", q90 "
    << verification.epsilon_q90 << ", q99 " << verification.epsilon_q99 << ", max "
    << verification.epsilon_max << "\n";
  if (!verification.worst.empty()) {
    s << "  worst violations (time, V, excess):\n";
    for (const auto& w : verification.worst) {
      s << "    t = " << w.time << "  V = " << w.V << "  excess = " << w.excess << "\n";
    }
  }
  if (!learning.runs.empty()) {
    s << "  training runs:\n";
    for (std::size_t r = 0; r < learning.runs.size(); ++r) {
      const auto& run = learning.runs[r];
      s << "    run " << r << (static_cast<int>(r) == best_run ? " (best)" : "") << ": final loss "
        << (run.loss.empty() ? std::numeric_limits<double>::quiet_NaN() : run.loss.back())
        << (run.diverged ? " diverged" : "") << (run.accepted ? "" : " not accepted") << "\n";
    }
  }
  return s.str();
}

}  // namespace lyapcert
