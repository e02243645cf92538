// lyapcert — the exact convex learner (docs/convex.md).
#include "lyapcert/convex.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>

#include "learn/convex/epigraph_sdp.h"
#include "lyapcert/error.h"
#include "support/option_check.h"

namespace lyapcert {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// Rows per block when evaluating all samples: keeps the temporaries in cache
// instead of allocating N x n.
constexpr Index kChunk = 2048;
// Samples added per constraint-generation round, per unknown: a round costs
// one O(N n²) pass, so several constraints per pass pay off.
constexpr int kAddPerUnknown = 2;
// The working set is pruned once it exceeds this many rows per unknown, of
// rows with no dual weight whose c̃ is below ε_k by more than
// kPruneSlack·(1 + |ε_k|).
constexpr int kPruneAbove = 4;
constexpr double kPruneSlack = 1e-3;
// Slack between the working-set optimum and a sample before it counts as
// violated, in multiples of the solver's tolerance: the solver's own error is
// about tolerance·(1 + |ε|), and samples within it must not trigger rounds.
constexpr double kViolationSlack = 0.5;
// The interior-point solver is asked for this fraction of the tolerance, so
// that the certified gap (solver + constraint generation) stays within it.
constexpr double kSolverShare = 0.1;
// Samples added in one round are at least this many indices apart: the most
// violated samples are neighbours in time with nearly the same row, and one
// of them per round is enough (the others join later if still violated).
constexpr Index kSpread = 8;
// kCvar and kHinge: logs up to this many samples are solved whole; larger
// ones start from a solve on this many evenly spaced samples.
constexpr Index kSubsample = 4000;
// kMax: logs longer than kCoarseAbove are first solved on every
// kCoarseStride-th sample.
constexpr Index kCoarseAbove = 20000;
constexpr Index kCoarseStride = 10;

std::string Format(const char* format, double a, double b = 0, double c = 0) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, format, a, b, c);
  return buffer;
}

void Validate(const ScaledData& data, double lambda, const ConvexOptions& options) {
  const Index n = data.xi.cols();
  if (data.xi.rows() == 0 || n == 0) throw InputError("convex: the dataset holds no samples");
  if (data.xi_dot.rows() != data.xi.rows() || data.xi_dot.cols() != n) {
    throw InputError("convex: xi_dot is " + std::to_string(data.xi_dot.rows()) + " x " +
                     std::to_string(data.xi_dot.cols()) + " but xi is " +
                     std::to_string(data.xi.rows()) + " x " + std::to_string(n));
  }
  if (!data.xi.allFinite() || !data.xi_dot.allFinite()) {
    throw InputError("convex: the dataset holds NaN or Inf values");
  }
  using internal::RequireOption;
  RequireOption(std::isfinite(lambda), "lambda", "finite", lambda);
  internal::RequireMaxCondition("convex.max_condition", options.max_condition, static_cast<int>(n),
                                true);
  RequireOption(options.tolerance > 0 && options.tolerance <= 1e-2, "convex.tolerance",
                "in (0, 1e-2]", options.tolerance);
  RequireOption(options.max_iterations >= 1, "convex.max_iterations", ">= 1",
                options.max_iterations);
  RequireOption(options.max_rounds >= 1, "convex.max_rounds", ">= 1", options.max_rounds);
  RequireOption(options.cvar_beta > 0 && options.cvar_beta <= 1, "convex.cvar_beta", "in (0, 1]",
                options.cvar_beta);
  RequireOption(std::isfinite(options.hinge_gamma), "convex.hinge_gamma", "finite",
                options.hinge_gamma);
}

internal::SdpParams Params(int n, const ConvexOptions& options) {
  internal::SdpParams params;
  params.n = n;
  params.delta = n / options.max_condition;
  params.tolerance = kSolverShare * options.tolerance;
  params.max_iterations = options.max_iterations;
  return params;
}

// c_i = ξᵢᵀQ(2ξ̇ᵢ + λξᵢ) for samples [begin, begin + rows), rows ≤ kBlock:
// column sums of axpys over the block (in cache), no N × n temporaries and
// no GEMM packing (which dominated at n = 12).
constexpr Index kBlock = 256;
void EvaluateBlock(const ScaledData& data, const MatrixXd& q, double lambda, Index begin,
                   Index rows, Eigen::Ref<VectorXd> out) {
  const Index n = data.xi.cols();
  const auto xi = data.xi.middleRows(begin, rows);
  const auto xi_dot = data.xi_dot.middleRows(begin, rows);
  Eigen::Array<double, kBlock, 1> z, acc;
  acc.head(rows).setZero();
  for (Index k = 0; k < n; ++k) {
    z.head(rows) = q(0, k) * xi.col(0).array();
    for (Index j = 1; j < n; ++j) z.head(rows) += q(j, k) * xi.col(j).array();
    acc.head(rows) += z.head(rows) * (2 * xi_dot.col(k).array() + lambda * xi.col(k).array());
  }
  out = acc.head(rows).matrix();
}

// A zero weight removes the sample from the programme.
void ApplyWeights(const VectorXd& weights, Index begin, Eigen::Ref<VectorXd> c) {
  for (Index r = 0; r < c.size(); ++r) {
    const double w = weights(begin + r);
    c(r) = w > 0 ? c(r) * w : -std::numeric_limits<double>::infinity();
  }
}

// c_i = ⟨M_i, Q⟩ for every sample, times weight_i if weights are given.
VectorXd Evaluate(const ScaledData& data, const MatrixXd& q, double lambda,
                  const VectorXd* weights = nullptr) {
  const Index count = data.xi.rows();
  VectorXd c(count);
  for (Index begin = 0; begin < count; begin += kBlock) {
    const Index rows = std::min(kBlock, count - begin);
    EvaluateBlock(data, q, lambda, begin, rows, c.segment(begin, rows));
    if (weights != nullptr) ApplyWeights(*weights, begin, c.segment(begin, rows));
  }
  return c;
}

// V_i = ξᵢᵀQξᵢ and V̇_i = 2ξᵢᵀQξ̇ᵢ.
void EvaluateV(const ScaledData& data, const MatrixXd& q, VectorXd& v, VectorXd& v_dot) {
  const Index count = data.xi.rows();
  v.resize(count);
  v_dot.resize(count);
  MatrixXd w;
  for (Index begin = 0; begin < count; begin += kChunk) {
    const Index rows = std::min(kChunk, count - begin);
    const auto xi = data.xi.middleRows(begin, rows);
    w.noalias() = xi * q;
    v.segment(begin, rows) = w.cwiseProduct(xi).rowwise().sum();
    v_dot.segment(begin, rows) =
        2 * w.cwiseProduct(data.xi_dot.middleRows(begin, rows)).rowwise().sum();
  }
}

// Packed M_i = sym(ξ yᵀ), y = 2ξ̇ + λξ: (ξ_j y_j; ξ_j y_k + ξ_k y_j).
void PackRow(const ScaledData& data, Index i, double lambda, double weight,
             Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> a) {
  const int n = static_cast<int>(data.xi.cols());
  const auto xi = data.xi.row(i);
  const Eigen::RowVectorXd y = 2 * data.xi_dot.row(i) + lambda * xi;
  for (int j = 0; j < n; ++j) {
    a(j) = weight * xi(j) * y(j);
    for (int k = j + 1; k < n; ++k) {
      a(internal::PackedIndex(n, j, k)) = weight * (xi(j) * y(k) + xi(k) * y(j));
    }
  }
}

// Packed row (M_jj; 2M_jk) to the symmetric M.
MatrixXd RowToMatrix(const Eigen::RowVectorXd& a, int n) {
  MatrixXd m(n, n);
  for (int j = 0; j < n; ++j) {
    m(j, j) = a(j);
    for (int k = j + 1; k < n; ++k) m(j, k) = m(k, j) = 0.5 * a(internal::PackedIndex(n, j, k));
  }
  return m;
}

// DSDP's "short steps" near the optimum still give a usable point: the
// certified gap (JudgeGap) decides.
bool Usable(ConvexStatus status) {
  return status == ConvexStatus::kOptimal || status == ConvexStatus::kInaccurate;
}

// kOptimal iff objective − proven lower bound ≤ tolerance·(1 + |objective|).
void JudgeGap(const ConvexOptions& options, const std::string& solver_message,
              ConvexResult& result) {
  if (!Usable(result.status)) return;
  const double gap = result.objective_scaled - result.lower_bound;
  const double allowed = options.tolerance * (1 + std::abs(result.objective_scaled));
  if (gap <= allowed) {
    result.status = ConvexStatus::kOptimal;
    result.message.clear();
  } else {
    result.status = ConvexStatus::kInaccurate;
    result.message = Format("certified gap %.3g exceeds the tolerance %.3g (objective %.9g)", gap,
                            allowed, result.objective_scaled) +
                     (solver_message.empty() ? "" : "; " + solver_message);
  }
}

struct WorkingSet {
  std::vector<Index> samples;
  std::vector<char> member;
  std::vector<char> dropped;  // a sample is dropped at most once: no cycling
  void Add(Index i) {
    if (member[i]) return;
    member[i] = 1;
    samples.push_back(i);
  }
};

// The indices of the `count` largest entries of c among `candidates`.
std::vector<Index> Largest(const VectorXd& c, std::vector<Index> candidates, std::size_t count) {
  count = std::min(count, candidates.size());
  std::nth_element(candidates.begin(), candidates.begin() + count, candidates.end(),
                   [&](Index a, Index b) { return c(a) > c(b); });
  candidates.resize(count);
  return candidates;
}

// Up to `count` of the candidates with the largest c, each at least kSpread
// indices from the others chosen.
std::vector<Index> LargestSpread(const VectorXd& c, std::vector<Index> candidates,
                                 std::size_t count) {
  const std::size_t pool = std::min(candidates.size(), count * (2 * kSpread + 1));
  candidates = Largest(c, std::move(candidates), pool);
  std::sort(candidates.begin(), candidates.end(), [&](Index a, Index b) { return c(a) > c(b); });
  std::vector<Index> chosen;
  for (Index i : candidates) {
    if (chosen.size() >= count) break;
    const bool near = std::any_of(chosen.begin(), chosen.end(),
                                  [&](Index j) { return std::abs(i - j) < kSpread; });
    if (!near) chosen.push_back(i);
  }
  return chosen;
}

// The samples do not determine Q̃ when they span fewer than n directions or
// give fewer constraints than unknowns: the optimum is then not unique.
std::string Degeneracy(const ScaledData& data) {
  const Index n = data.xi.cols();
  const Index unknowns = n * (n + 1) / 2 + 1;
  if (data.xi.rows() < unknowns) {
    return "degenerate data: " + std::to_string(data.xi.rows()) + " samples for " +
           std::to_string(unknowns) + " unknowns; Q is not determined by the data";
  }
  const MatrixXd gram = data.xi.transpose() * data.xi;
  const VectorXd eig =
      Eigen::SelfAdjointEigenSolver<MatrixXd>(gram, Eigen::EigenvaluesOnly).eigenvalues();
  // Relative to the largest eigenvalue, beyond what rounding in the Gram
  // matrix can produce.
  const double floor = eig(n - 1) * 1e3 * std::numeric_limits<double>::epsilon() * n;
  const Index rank = (eig.array() > floor).count();
  if (rank < n) {
    return "degenerate data: the samples of xi span " + std::to_string(rank) + " of " +
           std::to_string(n) +
           " directions (e.g. identical or proportional samples); Q is not determined in the "
           "others";
  }
  return {};
}

void WitnessFromDual(const ScaledData& data, double lambda, const internal::SdpParams& params,
                     const VectorXd* weights, ConvexResult& result) {
  const int n = params.n;
  const Index count = data.xi.rows();
  // Clip the solver's tiny negative weights, renormalise to the simplex.
  double total = 0;
  for (double& mu : result.dual_weights) total += (mu = std::max(mu, 0.0));
  Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(n * (n + 1) / 2);
  Eigen::RowVectorXd a(n * (n + 1) / 2);
  if (total > 0) {
    for (Index i = 0; i < count; ++i) {
      double& mu = result.dual_weights[i];
      mu /= total;
      if (mu == 0) continue;
      PackRow(data, i, lambda, weights ? (*weights)(i) : 1.0, a);
      g += mu * a;
    }
  }
  const MatrixXd gm = RowToMatrix(g, n);
  const VectorXd eig =
      Eigen::SelfAdjointEigenSolver<MatrixXd>(gm, Eigen::EigenvaluesOnly).eigenvalues();
  const double norm = std::max(std::abs(eig(0)), std::abs(eig(n - 1)));
  result.witness_bound = params.delta * gm.trace() + n * (1 - params.delta) * eig(0);
  result.witness_min_eigenvalue = norm > 0 ? eig(0) / norm : 0;
  result.lower_bound = result.witness_bound;
}

// Every stride-th sample (and weight), the coarse log of the coarse-to-fine starts.
ScaledData EveryKth(const ScaledData& data, Index stride, const VectorXd* weights = nullptr,
                    VectorXd* coarse_weights = nullptr) {
  const Index count = (data.xi.rows() + stride - 1) / stride;
  ScaledData coarse;
  coarse.scale = data.scale;
  coarse.rate_scale = data.rate_scale;
  coarse.xi.resize(count, data.xi.cols());
  coarse.xi_dot.resize(count, data.xi.cols());
  if (weights != nullptr) coarse_weights->resize(count);
  for (Index r = 0; r < count; ++r) {
    coarse.xi.row(r) = data.xi.row(r * stride);
    coarse.xi_dot.row(r) = data.xi_dot.row(r * stride);
    if (weights != nullptr) (*coarse_weights)(r) = (*weights)(r * stride);
  }
  return coarse;
}

// min_Q max_i w_i c_i(Q) on F by constraint generation (docs/convex.md,
// "Constraint generation", kMax) or, without it, one full solve: a start
// (the coarse level's samples, or the worst at Q̃ = I and an even spread),
// then rounds of Solve → Evaluate all samples → Prune and add the violated,
// and the Result with its certified gap.
class MaxSolver {
 public:
  MaxSolver(const ScaledData& data, double lambda, const ConvexOptions& options, WorkingSet& set,
            const VectorXd* weights, bool economical)
      : data_(data),
        lambda_(lambda),
        options_(options),
        set_(set),
        weights_(weights),
        economical_(economical),
        n_(static_cast<int>(data.xi.cols())),
        count_(data.xi.rows()),
        packed_(n_ * (n_ + 1) / 2),
        params_(Params(n_, options)) {}

  ConvexResult Solve() {
    if (set_.member.empty()) {
      set_.member.assign(count_, 0);
      set_.dropped.assign(count_, 0);
    }
    if (!options_.constraint_generation) {
      for (Index i = 0; i < count_; ++i) {
        if (InProgramme(i)) set_.Add(i);
      }
    }
    MatrixXd start_q = MatrixXd::Identity(n_, n_);
    if (options_.constraint_generation && set_.samples.empty()) start_q = Start();
    if (result_.rounds > 0) solution_.q = start_q;  // warm start from the coarse level
    for (int round = result_.rounds + 1;; ++round) {
      SolveRound(round);
      if (!Usable(solution_.status)) break;
      if (!options_.constraint_generation) break;  // every sample is in the programme
      if (!AddViolated(round)) break;
    }
    return Result();
  }

 private:
  // A zero weight removes the sample from the programme.
  bool InProgramme(Index i) const { return weights_ == nullptr || (*weights_)(i) > 0; }
  double Weight(Index i) const { return weights_ ? (*weights_)(i) : 1.0; }
  std::size_t Added() const {
    return static_cast<std::size_t>(kAddPerUnknown) * static_cast<std::size_t>(packed_);
  }

  // Step 1: the first working set, and the Q̃ it was chosen at.
  MatrixXd Start() {
    MatrixXd start_q = MatrixXd::Identity(n_, n_);
    if (economical_ && count_ > kCoarseAbove) StartFromCoarseLevel(start_q);
    const VectorXd c = Evaluate(data_, start_q, lambda_, weights_);
    const std::size_t initial = Added() + 16;
    if (set_.samples.empty()) {
      // Start from the samples worst for Q = I, and an even spread of the log.
      std::vector<Index> all(count_);
      std::iota(all.begin(), all.end(), Index{0});
      for (Index i : Largest(c, all, initial)) {
        if (InProgramme(i)) set_.Add(i);
      }
      const Index stride = std::max<Index>(1, count_ / static_cast<Index>(initial));
      for (Index i = 0; i < count_; i += stride) {
        if (InProgramme(i)) set_.Add(i);
      }
    } else {
      // From the coarse optimum: its samples and the most violated others.
      std::vector<Index> others;
      for (Index i = 0; i < count_; ++i) {
        if (!set_.member[i] && InProgramme(i)) others.push_back(i);
      }
      for (Index i : LargestSpread(c, std::move(others), initial)) set_.Add(i);
    }
    return start_q;
  }

  // Coarse level: the same programme on every kCoarseStride-th sample
  // (recursively) gives a near-optimal Q̃ and the samples that matter there,
  // so that the rounds over all N samples (each a pass over the data) only
  // add what the coarse log lacked.
  void StartFromCoarseLevel(MatrixXd& start_q) {
    VectorXd coarse_weights;
    const ScaledData coarse = EveryKth(data_, kCoarseStride, weights_, &coarse_weights);
    WorkingSet coarse_set;
    const ConvexResult level = MaxSolver(coarse, lambda_, options_, coarse_set,
                                         weights_ != nullptr ? &coarse_weights : nullptr, true)
                                   .Solve();
    result_.rounds += level.rounds;
    result_.iterations += level.iterations;
    if (Usable(level.status) && level.q_scaled.size() > 0) {
      start_q = level.q_scaled;
      for (Index r : coarse_set.samples) set_.Add(r * kCoarseStride);
    }
  }

  // Step 2: the programme on the working set, warm-started at the previous Q̃.
  void SolveRound(int round) {
    // Rows are appended: samples only ever join the working set.
    const Index k = static_cast<Index>(set_.samples.size());
    rows_.conservativeResize(k, packed_);
    for (Index r = rows_built_; r < k; ++r) {
      const Index i = set_.samples[r];
      PackRow(data_, i, lambda_, Weight(i), rows_.row(r));
    }
    rows_built_ = k;
    if (!options_.constraint_generation) {
      // The reference: DSDP on every sample, independent of the interior
      // point below.
      solution_ = internal::SolveEpigraph(rows_, params_);
    } else {
      internal::SdpParams round_params = params_;
      const MatrixXd previous = solution_.q;
      if (economical_ && previous.size() > 0) round_params.start = &previous;
      solution_ = internal::SolveInteriorPoint(rows_, ConvexObjective::kMax, 0, 0, round_params);
      if (!Usable(solution_.status)) {
        // Should not happen; DSDP (dual scaling) is the safety net.
        result_.iterations += solution_.iterations;
        solution_ = internal::SolveEpigraph(rows_, params_);
      }
    }
    result_.rounds = round;
    result_.iterations += solution_.iterations;
    result_.working_set = k;
    c_.resize(0);  // of the previous Q̃
  }

  // Step 3: c̃_i at the new Q̃ for all N samples; adds the most violated
  // outside the working set (pruning it first). False: stop.
  bool AddViolated(int round) {
    const double primal = solution_.primal;
    const double threshold = primal + kViolationSlack * options_.tolerance * (1 + std::abs(primal));
    c_ = Evaluate(data_, solution_.q, lambda_, weights_);
    std::vector<Index> violated;
    for (Index i = 0; i < count_; ++i) {
      if (!set_.member[i] && c_(i) > threshold) violated.push_back(i);
    }
    if (violated.empty()) return false;
    if (round >= options_.max_rounds) {
      solution_.status = ConvexStatus::kIterationLimit;
      solution_.message =
          "constraint generation: " + std::to_string(violated.size()) +
          " samples still violated after max_rounds = " + std::to_string(options_.max_rounds) +
          " rounds";
      return false;
    }
    if (economical_ && static_cast<Index>(set_.samples.size()) > kPruneAbove * packed_) Prune();
    for (Index i : LargestSpread(c_, std::move(violated), Added())) set_.Add(i);
    return true;
  }

  // Keeps the working set at O(n²) rows: drops rows with no dual weight that
  // are clearly slack (they can rejoin later if violated again).
  void Prune() {
    const VectorXd& mu = solution_.mu;
    const double mu_max = mu.size() > 0 ? mu.maxCoeff() : 0.0;
    const double slack_floor = solution_.primal - kPruneSlack * (1 + std::abs(solution_.primal));
    std::vector<Index> kept;
    for (std::size_t r = 0; r < set_.samples.size(); ++r) {
      const Index i = set_.samples[r];
      const bool active =
          static_cast<Index>(r) < mu.size() && mu(static_cast<Index>(r)) > 1e-6 * mu_max;
      if (active || c_(i) > slack_floor || set_.dropped[i]) {
        kept.push_back(i);
      } else {
        set_.member[i] = 0;
        set_.dropped[i] = 1;
      }
    }
    set_.samples = std::move(kept);
    rows_built_ = 0;  // rebuild the rows in the new order
  }

  // ε over all N samples at the last Q̃, the dual witness, and the certified gap.
  ConvexResult Result() {
    ConvexResult& result = result_;
    result.status = solution_.status;
    result.message = solution_.message;
    if (solution_.q.size() == 0 || !solution_.q.allFinite()) {
      result.status = ConvexStatus::kNumericalError;
      if (result.message.empty()) result.message = "the interior point returned no finite solution";
      return result;
    }
    result.q_scaled = solution_.q;
    if (c_.size() != count_) c_ = Evaluate(data_, solution_.q, lambda_, weights_);
    result.epsilon_scaled = c_.maxCoeff();
    result.objective_scaled = result.epsilon_scaled;
    result.dual_weights.assign(count_, 0.0);
    const Index weighted =
        std::min<Index>(static_cast<Index>(set_.samples.size()), solution_.mu.size());
    for (Index r = 0; r < weighted; ++r) result.dual_weights[set_.samples[r]] = solution_.mu(r);
    WitnessFromDual(data_, lambda_, params_, weights_, result);
    JudgeGap(options_, solution_.message, result);
    return result;
  }

  const ScaledData& data_;
  const double lambda_;
  const ConvexOptions& options_;
  WorkingSet& set_;
  const VectorXd* const weights_;
  const bool economical_;
  const int n_;
  const Index count_;
  const int packed_;
  const internal::SdpParams params_;
  ConvexResult result_;
  MatrixXd rows_;  // the working set's packed rows, in its order
  Index rows_built_ = 0;
  VectorXd c_;  // c̃ of all samples at the last Q̃ (empty: not evaluated)
  internal::SdpSolution solution_;
};

ConvexResult SolveMax(const ScaledData& data, double lambda, const ConvexOptions& options,
                      WorkingSet& set, const VectorXd* weights, bool economical) {
  return MaxSolver(data, lambda, options, set, weights, economical).Solve();
}

// Pruning and warm starts make most solves several times faster but can
// leave DSDP short of the gap on degenerate working sets; then the plain
// method (rows only added, cold starts) is run from scratch.
ConvexResult SolveMaxRobust(const ScaledData& data, double lambda, const ConvexOptions& options,
                            WorkingSet& set, const VectorXd* weights) {
  ConvexResult result = SolveMax(data, lambda, options, set, weights, true);
  if (result.status == ConvexStatus::kOptimal || !options.constraint_generation) return result;
  WorkingSet fresh;
  ConvexResult plain = SolveMax(data, lambda, options, fresh, weights, false);
  plain.iterations += result.iterations;
  plain.rounds += result.rounds;
  set = std::move(fresh);
  return plain;
}

// CVaR_β of c and its weights (1/(βN) on the ⌊βN⌋ largest, the rest of the
// unit mass on the next one).
double Cvar(const VectorXd& c, double beta, std::vector<std::pair<Index, double>>* weights) {
  const Index count = c.size();
  const double mass = beta * static_cast<double>(count);
  const Index whole = std::min<Index>(count, static_cast<Index>(std::floor(mass)));
  std::vector<Index> order(count);
  std::iota(order.begin(), order.end(), Index{0});
  const Index keep = std::min<Index>(count, whole + 1);
  std::nth_element(order.begin(), order.begin() + (keep - 1), order.end(),
                   [&](Index a, Index b) { return c(a) > c(b); });
  if (weights) weights->clear();
  double sum = 0;
  if (whole == 0) {  // βN < 1: CVaR is the maximum
    const Index i = *std::max_element(order.begin(), order.end(),
                                      [&](Index a, Index b) { return c(a) < c(b); });
    if (weights) weights->push_back({i, 1.0});
    return c(i);
  }
  for (Index r = 0; r < whole; ++r) {
    sum += c(order[r]);
    if (weights) weights->push_back({order[r], 1.0 / mass});
  }
  const double rest = mass - static_cast<double>(whole);
  if (rest > 0 && keep > whole) {
    sum += rest * c(order[whole]);
    if (weights) weights->push_back({order[whole], rest / mass});
  }
  return sum / mass;
}

// The objective of kCvar / kHinge at c over all samples.
double SlackedObjective(const VectorXd& c, const ConvexOptions& options) {
  if (options.objective == ConvexObjective::kCvar) return Cvar(c, options.cvar_beta, nullptr);
  return (c.array() + options.hinge_gamma).max(0.0).sum() / static_cast<double>(c.size());
}

// Weight κ of each sample's slack: 1/(βN) for kCvar, 1/N for kHinge.
double Kappa(Index count, const ConvexOptions& options) {
  const double total = static_cast<double>(count);
  return options.objective == ConvexObjective::kCvar ? 1 / (options.cvar_beta * total) : 1 / total;
}

// A proven lower bound on min_F of the kCvar / kHinge objective from any
// multipliers of the working-set samples: w is moved into the dual set
// (0 ≤ w_i ≤ κ; Σw_i = 1 for kCvar), where for every Q̃ ∈ F
//   CVaR_β(c̃(Q̃)) ≥ Σ w_i c̃_i(Q̃),  (1/N)Σ max(0, c̃_i + γ) ≥ Σ w_i (c̃_i + γ),
// and Σ w_i c̃_i(Q̃) = ⟨G, Q̃⟩ ≥ δ·tr G + n(1−δ)·λ_min(G), G = Σ w_i M_i.
double SlackedBound(const ScaledData& data, double lambda, const ConvexOptions& options,
                    const std::vector<Index>& samples, const VectorXd& mu) {
  const int n = static_cast<int>(data.xi.cols());
  const double kappa = Kappa(data.xi.rows(), options);
  const double delta = n / options.max_condition;
  VectorXd w = mu.cwiseMax(0.0).cwiseMin(kappa);
  if (options.objective == ConvexObjective::kCvar) {
    const double sum = w.sum();
    if (sum > 1) {
      w /= sum;
    } else {
      const double room = (kappa - w.array()).sum();
      if (room < 1 - sum) return -std::numeric_limits<double>::infinity();
      w.array() += (1 - sum) / room * (kappa - w.array());
    }
  }
  Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(n * (n + 1) / 2);
  Eigen::RowVectorXd a(n * (n + 1) / 2);
  for (std::size_t r = 0; r < samples.size(); ++r) {
    if (w(static_cast<Index>(r)) == 0) continue;
    PackRow(data, samples[r], lambda, 1.0, a);
    g += w(static_cast<Index>(r)) * a;
  }
  const MatrixXd gm = RowToMatrix(g, n);
  const double lowest =
      Eigen::SelfAdjointEigenSolver<MatrixXd>(gm, Eigen::EigenvaluesOnly).eigenvalues()(0);
  double bound = delta * gm.trace() + n * (1 - delta) * lowest;
  if (options.objective == ConvexObjective::kHinge) bound += options.hinge_gamma * w.sum();
  return bound;
}

// kCvar and kHinge on a working set W: dropping samples from either sum of
// nonnegative terms gives a lower bound, and W is exact once no sample
// outside it has a positive term (c̃_i > t, resp. c̃_i > −γ) at its optimum.
// Each round solves the exact LP of W (one slack per member) by the interior
// point and adds every sample outside W whose term is positive.
ConvexResult SolveSlacked(const ScaledData& data, double lambda, const ConvexOptions& options) {
  const int n = static_cast<int>(data.xi.cols());
  const Index count = data.xi.rows();
  const int packed = n * (n + 1) / 2;
  const internal::SdpParams params = Params(n, options);
  const double kappa = Kappa(count, options);
  const bool cvar = options.objective == ConvexObjective::kCvar;
  ConvexResult result;
  WorkingSet set;
  set.member.assign(count, 0);
  // Start: small logs go into the programme whole. Larger ones are first
  // solved on an evenly spaced subsample (the same objective on fewer
  // samples, a good Q̃); W then holds the samples largest at that Q̃: those
  // with a positive term and a fifth more, at least 2p + 16.
  MatrixXd q = MatrixXd::Identity(n, n);
  VectorXd c;
  std::vector<Index> all(count);
  std::iota(all.begin(), all.end(), Index{0});
  if (count <= kSubsample) {
    set.samples = all;
    std::fill(set.member.begin(), set.member.end(), 1);
  } else {
    // Coarse to fine, as for kMax: the same objective on every stride-th
    // sample (recursively, down to at most kSubsample taken whole).
    const Index stride = std::min(kCoarseStride, (count + kSubsample - 1) / kSubsample);
    const ConvexResult level = SolveSlacked(EveryKth(data, stride), lambda, options);
    result.rounds = level.rounds;
    result.iterations = level.iterations;
    if (level.q_scaled.size() > 0 && level.q_scaled.allFinite()) q = level.q_scaled;
    c = Evaluate(data, q, lambda);
    // Every positive term at that Q̃ (kCvar: the βN largest) and a fifth more.
    double above = static_cast<double>((c.array() > -options.hinge_gamma).count());
    if (cvar) above = options.cvar_beta * static_cast<double>(count);
    const std::size_t initial = static_cast<std::size_t>(
        std::min<double>(static_cast<double>(count), 1.2 * above + 2 * packed + 16));
    for (Index i : Largest(c, all, initial)) set.Add(i);
  }
  if (c.size() != count) c = Evaluate(data, q, lambda);
  MatrixXd best_q = q;
  double best = SlackedObjective(c, options);
  double lower = -std::numeric_limits<double>::infinity();
  MatrixXd rows;
  Index rows_built = 0;
  internal::SdpSolution solution;
  std::string solver_message;
  for (int round = result.rounds + 1;; ++round) {
    const Index k = static_cast<Index>(set.samples.size());
    rows.conservativeResize(k, packed);
    for (Index r = rows_built; r < k; ++r) PackRow(data, set.samples[r], lambda, 1.0, rows.row(r));
    rows_built = k;
    internal::SdpParams round_params = params;
    round_params.start = &q;
    solution = internal::SolveInteriorPoint(rows, options.objective, kappa, options.hinge_gamma,
                                            round_params);
    result.rounds = round;
    result.iterations += solution.iterations;
    result.working_set = k;
    if (!Usable(solution.status)) {
      result.status = solution.status;
      solver_message = solution.message;
      break;
    }
    q = solution.q;
    c = Evaluate(data, q, lambda);
    const double value = SlackedObjective(c, options);
    if (value < best) {
      best = value;
      best_q = q;
    }
    lower = std::max(lower, SlackedBound(data, lambda, options, set.samples, solution.mu));
    result.status = solution.status;
    solver_message = solution.message;
    if (best - lower <= options.tolerance * (1 + std::abs(best))) break;
    // Positive terms outside W (beyond the solver's own error).
    const double level = (cvar ? solution.t : -options.hinge_gamma) +
                         kViolationSlack * options.tolerance * (1 + std::abs(best));
    std::vector<Index> violated;
    for (Index i = 0; i < count; ++i) {
      if (!set.member[i] && c(i) > level) violated.push_back(i);
    }
    if (violated.empty()) break;  // W is exact: the gap is the solver's (JudgeGap)
    if (round >= options.max_rounds) {
      result.status = ConvexStatus::kIterationLimit;
      solver_message =
          "working set: " + std::to_string(violated.size()) +
          " samples still outside after max_rounds = " + std::to_string(options.max_rounds) +
          " rounds";
      break;
    }
    // At most doubling W per round (the most violated first): a poor Q̃_k
    // must not pull in most of the log.
    const std::size_t room = std::max<std::size_t>(set.samples.size(), 2 * packed + 16);
    for (Index i : Largest(c, std::move(violated), room)) set.Add(i);
  }
  result.q_scaled = best_q;
  const VectorXd c_best = Evaluate(data, best_q, lambda);
  result.epsilon_scaled = c_best.maxCoeff();
  result.objective_scaled = SlackedObjective(c_best, options);
  result.lower_bound = lower;
  if (!Usable(result.status) && result.status != ConvexStatus::kIterationLimit) {
    result.message = solver_message;
    return result;
  }
  if (result.status == ConvexStatus::kIterationLimit) {
    result.message = solver_message +
                     Format(" (gap %.3g, objective %.9g, bound %.9g)", best - lower, best, lower);
    return result;
  }
  JudgeGap(options, solver_message, result);
  return result;
}

// kCvar / kHinge with every sample in one DSDP programme (the reference).
ConvexResult SolveSlackedFull(const ScaledData& data, double lambda, const ConvexOptions& options) {
  const int n = static_cast<int>(data.xi.cols());
  const Index count = data.xi.rows();
  const int packed = n * (n + 1) / 2;
  MatrixXd rows(count, packed);
  for (Index i = 0; i < count; ++i) PackRow(data, i, lambda, 1.0, rows.row(i));
  const double fixed_t = -options.hinge_gamma;
  const internal::SdpSolution solution =
      internal::SolveCvarExact(rows, Kappa(count, options), Params(n, options),
                               options.objective == ConvexObjective::kHinge ? &fixed_t : nullptr);
  ConvexResult result;
  result.status = solution.status;
  result.message = solution.message;
  result.rounds = 1;
  result.iterations = solution.iterations;
  result.working_set = count;
  if (solution.q.size() == 0 || !solution.q.allFinite()) {
    result.status = ConvexStatus::kNumericalError;
    return result;
  }
  result.q_scaled = solution.q;
  const VectorXd c = Evaluate(data, solution.q, lambda);
  result.epsilon_scaled = c.maxCoeff();
  result.objective_scaled = SlackedObjective(c, options);
  std::vector<Index> all(count);
  std::iota(all.begin(), all.end(), Index{0});
  result.lower_bound = solution.mu.size() == count
                           ? SlackedBound(data, lambda, options, all, solution.mu)
                           : -std::numeric_limits<double>::infinity();
  JudgeGap(options, solution.message, result);
  return result;
}

void MarkDegenerate(const ScaledData& data, ConvexStatus& status, std::string& message) {
  if (status != ConvexStatus::kOptimal) return;
  std::string degenerate = Degeneracy(data);
  if (degenerate.empty()) return;
  status = ConvexStatus::kDegenerate;
  message = std::move(degenerate);
}

// min_i (−V̇_i/V_i) over samples that carry a direction.
double Rate(const ScaledData& data, const MatrixXd& q, VectorXd* inverse_v = nullptr) {
  VectorXd v, v_dot;
  EvaluateV(data, q, v, v_dot);
  // Exact logs decay over many time constants: only V below the range of
  // doubles is uninformative.
  const double floor = v.maxCoeff() * 1e-200;
  double rate = std::numeric_limits<double>::infinity();
  if (inverse_v) inverse_v->resize(v.size());
  for (Index i = 0; i < v.size(); ++i) {
    const bool informative = v(i) > floor;
    if (informative) rate = std::min(rate, -v_dot(i) / v(i));
    if (inverse_v) (*inverse_v)(i) = informative ? 1 / v(i) : 0.0;
  }
  return rate;
}

}  // namespace

std::string_view to_string(ConvexStatus status) {
  switch (status) {
    case ConvexStatus::kNotRun:
      return "not run";
    case ConvexStatus::kOptimal:
      return "optimal";
    case ConvexStatus::kDegenerate:
      return "degenerate";
    case ConvexStatus::kInfeasible:
      return "infeasible";
    case ConvexStatus::kInaccurate:
      return "inaccurate";
    case ConvexStatus::kIterationLimit:
      return "iteration limit";
    case ConvexStatus::kNumericalError:
      return "numerical error";
  }
  std::abort();
}

ConvexResult SolveConvex(const ScaledData& data, double lambda_scaled,
                         const ConvexOptions& options) {
  Validate(data, lambda_scaled, options);
  ConvexResult result;
  const internal::ScopedSingleThreadedBlas single_threaded_blas;
  if (options.objective != ConvexObjective::kMax) {
    result = options.constraint_generation ? SolveSlacked(data, lambda_scaled, options)
                                           : SolveSlackedFull(data, lambda_scaled, options);
  } else {
    WorkingSet set;
    result = SolveMaxRobust(data, lambda_scaled, options, set, nullptr);
  }
  MarkDegenerate(data, result.status, result.message);
  return result;
}

ConvexResult SolveConvex(const ScaledData& data, const Eigen::VectorXd& time, double lambda_scaled,
                         const ConvexOptions& options) {
  if (time.size() != data.xi.rows()) {
    throw InputError("convex: " + std::to_string(time.size()) + " time stamps for " +
                     std::to_string(data.xi.rows()) + " samples");
  }
  ConvexResult result = SolveConvex(data, lambda_scaled, options);
  if (!result.dual_weights.empty()) result.witness = WitnessSpans(time, result.dual_weights);
  return result;
}

std::vector<WitnessSpan> WitnessSpans(const Eigen::VectorXd& time,
                                      const std::vector<double>& weights, double relative_threshold,
                                      double max_gap) {
  if (static_cast<Index>(weights.size()) != time.size()) {
    throw InputError("convex: " + std::to_string(weights.size()) + " weights for " +
                     std::to_string(time.size()) + " time stamps");
  }
  std::vector<WitnessSpan> spans;
  if (weights.empty()) return spans;
  const double largest = *std::max_element(weights.begin(), weights.end());
  if (!(largest > 0)) return spans;
  const double threshold = relative_threshold * largest;
  for (Index i = 0; i < time.size(); ++i) {
    if (!(weights[i] > threshold)) continue;
    const bool extend = !spans.empty() && spans.back().last + 1 == i &&
                        (max_gap <= 0 || time(i) - time(i - 1) <= max_gap);
    if (extend) {
      spans.back().last = i;
      spans.back().end = time(i);
      spans.back().weight += weights[i];
    } else {
      spans.push_back({time(i), time(i), weights[i], i, i});
    }
  }
  std::stable_sort(spans.begin(), spans.end(),
                   [](const WitnessSpan& a, const WitnessSpan& b) { return a.weight > b.weight; });
  return spans;
}

ConvexRate SolveConvexRate(const ScaledData& data, const ConvexOptions& options) {
  Validate(data, 0.0, options);
  const internal::ScopedSingleThreadedBlas single_threaded_blas;
  const int n = static_cast<int>(data.xi.cols());
  ConvexOptions max_options = options;
  max_options.objective = ConvexObjective::kMax;
  ConvexRate rate;
  rate.q_scaled = MatrixXd::Identity(n, n);
  VectorXd inverse_v;
  rate.lambda_scaled = Rate(data, rate.q_scaled, &inverse_v);
  if (!std::isfinite(rate.lambda_scaled)) {
    rate.status = ConvexStatus::kDegenerate;
    rate.message = "degenerate data: every sample has xi = 0";
    rate.lambda_scaled = 0;
    return rate;
  }
  // Dinkelbach with the normalised rows (Crouzeix–Ferland–Schaible): at
  // λ_k minimise max_i (V̇_i + λ_k V_i)/V_i(Q_{k−1}); the optimum is 0 at λ*,
  // and λ_{k+1} = min_i −V̇_i/V_i at the new Q is again a rate certified by a
  // feasible Q, so λ_k increases to λ*. Samples join the working set once
  // (the set carries over between steps: the warm start).
  WorkingSet set;
  constexpr int kMaxSteps = 100;
  for (int step = 1; step <= kMaxSteps; ++step) {
    ConvexResult result = SolveMaxRobust(data, rate.lambda_scaled, max_options, set, &inverse_v);
    rate.steps = step;
    // A step short of the requested gap still yields a Q̃ whose rate is
    // measured exactly below; only a failed solve ends the iteration.
    if (!Usable(result.status) || result.q_scaled.size() == 0) {
      rate.status = result.status;
      rate.message = "step " + std::to_string(step) + ": " + result.message;
      return rate;
    }
    VectorXd next_inverse_v;
    const double next = Rate(data, result.q_scaled, &next_inverse_v);
    const double tolerance =
        kViolationSlack * options.tolerance * (1 + std::abs(rate.lambda_scaled));
    const double improvement = next - rate.lambda_scaled;
    if (improvement > 0) {
      rate.lambda_scaled = next;
      rate.q_scaled = result.q_scaled;
      inverse_v = std::move(next_inverse_v);
    }
    if (!(improvement > tolerance) || result.epsilon_scaled >= -tolerance) {
      rate.status = ConvexStatus::kOptimal;
      MarkDegenerate(data, rate.status, rate.message);
      return rate;
    }
  }
  rate.status = ConvexStatus::kIterationLimit;
  rate.message = "lambda_max: no convergence in " + std::to_string(kMaxSteps) + " Dinkelbach steps";
  return rate;
}

double ConvexLambdaMax(const ScaledData& data, const ConvexOptions& options) {
  return SolveConvexRate(data, options).lambda_scaled;
}

}  // namespace lyapcert
