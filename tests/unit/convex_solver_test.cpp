// Tests of the exact convex learner against known answers: linear loops with
// exact derivatives (poles, Lyapunov equation), full solves, dual witnesses.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "learn/neural/objectives.h"
#include "lyapcert/convex.h"
#include "lyapcert/error.h"

namespace lyapcert {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// A loop of m decoupled axes ë = −k e − d ė in state form ξ̇ = Aξ, A = [0 I; −K −D].
MatrixXd LoopMatrix(const std::vector<double>& k, const std::vector<double>& d) {
  const int m = static_cast<int>(k.size());
  MatrixXd a = MatrixXd::Zero(2 * m, 2 * m);
  for (int j = 0; j < m; ++j) {
    a(j, m + j) = 1;
    a(m + j, j) = -k[j];
    a(m + j, m + j) = -d[j];
  }
  return a;
}

struct Log {
  VectorXd time;
  ScaledData data;
};

// Exact samples ξ(t) = exp(At)ξ0, ξ̇ = Aξ, from several initial states,
// scaled as lyapcert's learning coordinates (unit RMS per component, time in
// units of 1/rate_scale).
Log Simulate(const MatrixXd& a, const std::vector<VectorXd>& initial, double duration,
             int steps_per_run) {
  const int n = static_cast<int>(a.rows());
  const int m = n / 2;
  const double dt = duration / steps_per_run;
  const MatrixXd step = (a * dt).exp();
  const int count = static_cast<int>(initial.size()) * steps_per_run;
  MatrixXd xi(count, n), xi_dot(count, n);
  Log log;
  log.time.resize(count);
  int row = 0;
  for (std::size_t run = 0; run < initial.size(); ++run) {
    VectorXd x = initial[run];
    for (int s = 0; s < steps_per_run; ++s, ++row) {
      xi.row(row) = x.transpose();
      xi_dot.row(row) = (a * x).transpose();
      log.time(row) = run * (duration + 1) + s * dt;
      x = step * x;
    }
  }
  ScaledData& data = log.data;
  data.scale = (xi.colwise().squaredNorm() / count).cwiseSqrt().transpose();
  data.rate_scale = 0;
  for (int j = 0; j < m; ++j) data.rate_scale += data.scale(m + j) / data.scale(j) / m;
  data.xi = xi * data.scale.cwiseInverse().asDiagonal();
  data.xi_dot = xi_dot * data.scale.cwiseInverse().asDiagonal() / data.rate_scale;
  return log;
}

std::vector<VectorXd> InitialStates(int n, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  std::vector<VectorXd> states;
  for (int s = 0; s < count; ++s) {
    VectorXd x(n);
    for (int j = 0; j < n; ++j) x(j) = normal(rng);
    states.push_back(x);
  }
  return states;
}

double SlowestDecay(const MatrixXd& a) { return -a.eigenvalues().real().maxCoeff(); }

// c̃_i at Q̃ for every sample, computed here independently of the library.
VectorXd Constraints(const ScaledData& data, const MatrixXd& q, double lambda) {
  VectorXd c(data.xi.rows());
  for (Eigen::Index i = 0; i < c.size(); ++i) {
    const VectorXd x = data.xi.row(i).transpose(), xd = data.xi_dot.row(i).transpose();
    c(i) = 2 * x.dot(q * xd) + lambda * x.dot(q * x);
  }
  return c;
}

void ExpectFeasible(const MatrixXd& q, double max_condition) {
  const int n = static_cast<int>(q.rows());
  EXPECT_NEAR(q.trace(), n, 1e-9 * n);
  EXPECT_LE((q - q.transpose()).norm(), 1e-12);
  const VectorXd eig = Eigen::SelfAdjointEigenSolver<MatrixXd>(q).eigenvalues();
  EXPECT_GE(eig(0), n / max_condition * (1 - 1e-7));
}

// Agreement of two optima, relative to the scale of the scaled programme
// (its values are O(1): unit-RMS data).
void ExpectSameOptimum(double a, double b, double relative) {
  EXPECT_NEAR(a, b, relative * std::max(1.0, std::abs(b)));
}

// kMax on a working set of samples against one DSDP solve on all of them.
void ExpectWorkingSetEqualsFullSolve(const ScaledData& data, double lambda) {
  ConvexOptions options;
  const ConvexResult generated = SolveConvex(data, lambda, options);
  options.constraint_generation = false;
  const ConvexResult full = SolveConvex(data, lambda, options);
  ASSERT_EQ(generated.status, ConvexStatus::kOptimal) << generated.message;
  ASSERT_EQ(full.status, ConvexStatus::kOptimal) << full.message;
  EXPECT_LT(generated.working_set, full.working_set);
  ExpectSameOptimum(generated.epsilon_scaled, full.epsilon_scaled, 1e-6);
  ExpectSameOptimum(generated.lower_bound, full.lower_bound, 1e-6);
}

TEST(ConvexSolve, StableLoopKnownAnswer) {
  const MatrixXd a = LoopMatrix({4.0}, {1.0});
  const Log log = Simulate(a, InitialStates(2, 4, 11), 10, 500);
  ConvexOptions options;
  const double lambda = 0.2;
  const ConvexResult result = SolveConvex(log.data, lambda, options);
  ASSERT_EQ(result.status, ConvexStatus::kOptimal) << result.message;
  ExpectFeasible(result.q_scaled, options.max_condition);
  // ε really is the largest c̃_i at the returned Q̃.
  const VectorXd c = Constraints(log.data, result.q_scaled, lambda);
  EXPECT_NEAR(result.epsilon_scaled, c.maxCoeff(), 1e-10);
  // Duality: the dual weights prove a lower bound equal to ε.
  EXPECT_LE(result.lower_bound, result.epsilon_scaled + 1e-9);
  EXPECT_NEAR(result.lower_bound, result.epsilon_scaled, 1e-6);
  // λ is well below the loop's rate 2·0.5 = 1: V̇ + λV < 0 everywhere.
  EXPECT_LT(result.epsilon_scaled, 0);
  double sum = 0;
  for (double mu : result.dual_weights) {
    EXPECT_GE(mu, 0);
    sum += mu;
  }
  EXPECT_NEAR(sum, 1, 1e-12);
}

TEST(ConvexSolve, LyapunovEquationSolutionIsOptimalForRotationalLoop) {
  // Poles −1 ± i√3 (equal real parts): the solution of AᵀQ + QA = −2Q exists
  // (all directions decay at 2·|Re p| = 2), so at λ = 2 the optimum is ε = 0,
  // attained by the Lyapunov solution; at λ < 2 it is negative (barely: the
  // samples near the origin have c̃ ≈ 0 for every Q̃).
  const MatrixXd a = LoopMatrix({4.0}, {2.0});
  const Log log = Simulate(a, InitialStates(2, 3, 12), 8, 400);
  ConvexOptions options;
  options.max_condition = 1e4;
  const double lambda = 2.0 / log.data.rate_scale;
  const ConvexResult result = SolveConvex(log.data, lambda, options);
  ASSERT_EQ(result.status, ConvexStatus::kOptimal) << result.message;
  EXPECT_NEAR(result.epsilon_scaled, 0, 1e-6);
  // The optimal Q̃ makes c̃ vanish on every sample: it solves the Lyapunov
  // equation Ãᵀ Q̃ + Q̃ Ã + λ̃ Q̃ = 0 (Ã the loop in scaled coordinates).
  const VectorXd c = Constraints(log.data, result.q_scaled, lambda);
  const double scale = Constraints(log.data, result.q_scaled, 0).cwiseAbs().maxCoeff();
  EXPECT_LT(c.cwiseAbs().maxCoeff(), 1e-5 * scale);
  const ConvexResult slower = SolveConvex(log.data, 0.5 * lambda, options);
  ASSERT_EQ(slower.status, ConvexStatus::kOptimal) << slower.message;
  EXPECT_LT(slower.epsilon_scaled, 0);
}

TEST(ConvexSolve, ConstraintGenerationEqualsFullSolve) {
  for (int axes : {1, 2}) {
    std::vector<double> k, d;
    for (int j = 0; j < axes; ++j) {
      k.push_back(3.0 + j);
      d.push_back(0.4 + 0.5 * j);
    }
    const MatrixXd a = LoopMatrix(k, d);
    const Log log = Simulate(a, InitialStates(2 * axes, 3, 20 + axes), 6, 300);
    for (double lambda : {0.0, 0.5, 3.0}) {
      ASSERT_NO_FATAL_FAILURE(ExpectWorkingSetEqualsFullSolve(log.data, lambda));
    }
  }
}

TEST(ConvexSolve, CvarWorkingSetEqualsFullSolve) {
  const MatrixXd a = LoopMatrix({2.0}, {0.3});
  Log log = Simulate(a, InitialStates(2, 2, 31), 10, 200);
  // Add deterministic "noise" on the rates so that CVaR and max differ.
  for (Eigen::Index i = 0; i < log.data.xi_dot.rows(); ++i) {
    log.data.xi_dot(i, 1) += 0.3 * std::sin(0.7 * i * i);
  }
  ConvexOptions options;
  options.objective = ConvexObjective::kCvar;
  options.cvar_beta = 0.1;
  options.tolerance = 1e-7;
  const double lambda = 0.3;
  const ConvexResult working = SolveConvex(log.data, lambda, options);
  options.constraint_generation = false;
  const ConvexResult exact = SolveConvex(log.data, lambda, options);
  ASSERT_EQ(working.status, ConvexStatus::kOptimal) << working.message;
  ASSERT_EQ(exact.status, ConvexStatus::kOptimal) << exact.message;
  ExpectFeasible(working.q_scaled, options.max_condition);
  ExpectSameOptimum(working.objective_scaled, exact.objective_scaled, 1e-5);
  EXPECT_LE(working.lower_bound, working.objective_scaled + 1e-9);
  // CVaR over a share of the samples never exceeds the max, and the max
  // objective's optimum is at most the CVaR solution's maximum.
  options.objective = ConvexObjective::kMax;
  options.constraint_generation = true;
  const ConvexResult max = SolveConvex(log.data, lambda, options);
  EXPECT_LE(exact.objective_scaled, max.epsilon_scaled + 1e-9);
  EXPECT_LE(max.epsilon_scaled, working.epsilon_scaled + 1e-9);
}

// Random points of F = {tr Q = n, Q ≽ δI}: δI + n(1−δ)·P/tr P, P = AAᵀ.
std::vector<MatrixXd> RandomFeasible(int n, double max_condition, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  const double delta = n / max_condition;
  std::vector<MatrixXd> points = {MatrixXd::Identity(n, n)};
  for (int s = 0; s < count; ++s) {
    MatrixXd a(n, n);
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) a(j, k) = normal(rng);
    }
    const MatrixXd p = a * a.transpose();
    points.push_back(delta * MatrixXd::Identity(n, n) + n * (1 - delta) * p / p.trace());
  }
  return points;
}

// A lightly damped loop with deterministic "noise" on the rates, so that
// many samples have c̃ > −γ and the hinge and CVaR optima are not trivial.
Log NoisyLog(int axes, int runs, int steps, std::uint64_t seed) {
  std::vector<double> k, d;
  for (int j = 0; j < axes; ++j) {
    k.push_back(2.0 + 1.5 * j);
    d.push_back(0.3 + 0.2 * j);
  }
  Log log = Simulate(LoopMatrix(k, d), InitialStates(2 * axes, runs, seed), 10, steps);
  for (Eigen::Index i = 0; i < log.data.xi_dot.rows(); ++i) {
    for (int j = 0; j < axes; ++j) {
      log.data.xi_dot(i, axes + j) += 0.3 * std::sin(0.7 * static_cast<double>(i * i + j));
    }
  }
  return log;
}

// What every kHinge / kCvar result must satisfy, whatever the solver did:
// the objective is the exact one at Q̃ over all samples, the lower bound is
// below the objective of every feasible Q̃, and the two meet.
void ExpectProvenOptimum(const Log& log, double lambda, const ConvexOptions& options,
                         const ConvexResult& result) {
  ASSERT_EQ(result.status, ConvexStatus::kOptimal) << result.message;
  const int n = static_cast<int>(log.data.xi.cols());
  ExpectFeasible(result.q_scaled, options.max_condition);
  const VectorXd c = Constraints(log.data, result.q_scaled, lambda);
  EXPECT_NEAR(result.epsilon_scaled, c.maxCoeff(), 1e-9 * std::max(1.0, c.maxCoeff()));
  const auto objective = [&](const MatrixXd& q) {
    if (options.objective == ConvexObjective::kHinge) {
      return internal::HingeLoss(log.data, q, lambda, options.hinge_gamma);
    }
    // CVaR_β: mean of the βN largest (βN is an integer in these tests).
    VectorXd values = Constraints(log.data, q, lambda);
    std::sort(values.data(), values.data() + values.size(), std::greater<>());
    const auto worst = static_cast<Eigen::Index>(std::lround(options.cvar_beta * values.size()));
    return values.head(worst).mean();
  };
  const double at_optimum = objective(result.q_scaled);
  EXPECT_NEAR(result.objective_scaled, at_optimum, 1e-10 * std::max(1.0, std::abs(at_optimum)));
  EXPECT_LE(result.lower_bound, result.objective_scaled);
  EXPECT_LE(result.objective_scaled - result.lower_bound,
            options.tolerance * (1 + std::abs(result.objective_scaled)));
  for (const MatrixXd& q : RandomFeasible(n, options.max_condition, 20, 7 + n)) {
    EXPECT_GE(objective(q), result.lower_bound);
  }
}

TEST(ConvexSolve, HingeEqualsFullSolveAndNeuralLoss) {
  for (int axes : {1, 2}) {
    const Log log = NoisyLog(axes, 2, 150, 100 + axes);
    const double lambda = 0.3;
    ConvexOptions options;
    options.objective = ConvexObjective::kHinge;
    options.hinge_gamma = 0.05;
    const ConvexResult working = SolveConvex(log.data, lambda, options);
    ExpectProvenOptimum(log, lambda, options, working);
    options.constraint_generation = false;  // DSDP, one slack per sample
    const ConvexResult full = SolveConvex(log.data, lambda, options);
    ExpectProvenOptimum(log, lambda, options, full);
    ExpectSameOptimum(working.objective_scaled, full.objective_scaled, 1e-6);
    // The hinge optimum never exceeds the hinge loss of the max optimum.
    options.objective = ConvexObjective::kMax;
    options.constraint_generation = true;
    const ConvexResult max = SolveConvex(log.data, lambda, options);
    EXPECT_LE(working.objective_scaled,
              internal::HingeLoss(log.data, max.q_scaled, lambda, 0.05) + 1e-9);
  }
}

TEST(ConvexSolve, LargeLogsStartFromASubsampleAndStayExact) {
  // More samples than the solver takes whole (4000): a subsample solve, then
  // working-set rounds; the optimum is proven by its own lower bound.
  const Log log = NoisyLog(1, 3, 2500, 120);
  const double lambda = 0.3;
  for (ConvexObjective objective : {ConvexObjective::kHinge, ConvexObjective::kCvar}) {
    ConvexOptions options;
    options.objective = objective;
    options.cvar_beta = 0.1;  // βN = 750
    const ConvexResult result = SolveConvex(log.data, lambda, options);
    ExpectProvenOptimum(log, lambda, options, result);
    EXPECT_LT(result.working_set, log.data.xi.rows());
    EXPECT_GE(result.rounds, 2);
  }
}

TEST(ConvexSolve, SixAxesConstraintGenerationEqualsFullSolve) {
  // n = 12 (78 unknowns): the working set with screening and the interior
  // point agree with one DSDP solve on every sample; kCvar and kHinge prove
  // their optimum.
  const Log log = NoisyLog(6, 2, 600, 130);
  const double lambda = 0.2;
  ASSERT_NO_FATAL_FAILURE(ExpectWorkingSetEqualsFullSolve(log.data, lambda));
  for (ConvexObjective objective : {ConvexObjective::kHinge, ConvexObjective::kCvar}) {
    ConvexOptions options;
    options.objective = objective;
    options.cvar_beta = 0.05;  // βN = 60
    const ConvexResult result = SolveConvex(log.data, lambda, options);
    ExpectProvenOptimum(log, lambda, options, result);
  }
}

TEST(ConvexSolve, ConditioningBoundIsRespectedOnSeveralAxes) {
  // An ill-scaled 3-axis loop: the bound must hold at the optimum.
  const MatrixXd a = LoopMatrix({1.0, 25.0, 400.0}, {0.2, 2.0, 5.0});
  const Log log = Simulate(a, InitialStates(6, 6, 41), 20, 400);
  for (double max_condition : {10.0, 1000.0}) {
    ConvexOptions options;
    options.max_condition = max_condition;
    const ConvexResult result = SolveConvex(log.data, 0.0, options);
    ASSERT_EQ(result.status, ConvexStatus::kOptimal) << result.message;
    ExpectFeasible(result.q_scaled, max_condition);
    const VectorXd c = Constraints(log.data, result.q_scaled, 0);
    EXPECT_NEAR(result.epsilon_scaled, c.maxCoeff(), 1e-9);
  }
}

struct RateCase {
  std::vector<double> k, d;
  double duration;
};

TEST(ConvexLambdaMax, MatchesTwiceTheSlowestPoleDistance) {
  // 1, 2 and 3 axes; fast (ms) and slow (tens of seconds) loops; complex and
  // real poles. Exact derivatives, so λ* = 2·min|Re p| up to how far the
  // slowest mode dominates at the end of the runs (the data's resolution:
  // runs last many time constants of the slowest mode). max_condition is
  // large so that the conditioning bound does not cut off the optimal Q̃.
  const std::vector<RateCase> cases = {
      {{4.0}, {2.0}, 8},                         // −1 ± i√3: λ* = 2
      {{4e6}, {2e3}, 8e-3},                      // −1000 ± i1732: λ* = 2000 (fast)
      {{0.0025}, {0.06}, 400},                   // −0.03 ± i0.04: λ* = 0.06 (slow)
      {{2.0}, {3.0}, 30},                        // real poles −1, −2: λ* = 2
      {{4.0, 9.0}, {2.0, 1.0}, 30},              // slowest −0.5 ± ...: λ* = 1
      {{100.0, 4.0, 1.0}, {10.0, 2.0, 1.6}, 30}  // slowest −0.8 ± i0.6: λ* = 1.6
  };
  for (std::size_t index = 0; index < cases.size(); ++index) {
    const RateCase& rate_case = cases[index];
    const MatrixXd a = LoopMatrix(rate_case.k, rate_case.d);
    const int n = static_cast<int>(a.rows());
    const Log log = Simulate(a, InitialStates(n, 2 * n, 50 + index), rate_case.duration, 600);
    ConvexOptions options;
    options.max_condition = 1e4;
    const ConvexRate rate = SolveConvexRate(log.data, options);
    ASSERT_EQ(rate.status, ConvexStatus::kOptimal) << "case " << index << ": " << rate.message;
    const double expected = 2 * SlowestDecay(a);
    EXPECT_NEAR(rate.lambda_scaled * log.data.rate_scale, expected, 2e-3 * expected)
        << "case " << index << " after " << rate.steps << " steps";
    EXPECT_DOUBLE_EQ(ConvexLambdaMax(log.data, options), rate.lambda_scaled);
    // At λ* the optimum is ε = 0 (up to the solver).
    const ConvexResult at = SolveConvex(log.data, rate.lambda_scaled, options);
    ASSERT_EQ(at.status, ConvexStatus::kOptimal) << at.message;
    const double scale = Constraints(log.data, at.q_scaled, 0).cwiseAbs().maxCoeff();
    EXPECT_LE(at.epsilon_scaled, 1e-6 * scale) << "case " << index;
  }
}

TEST(ConvexLambdaMax, UnstableLoopHasNegativeRate) {
  // Poles 0.1 ± i·2: V must grow somewhere for every Q̃.
  const MatrixXd a = LoopMatrix({4.01}, {-0.2});
  const Log log = Simulate(a, InitialStates(2, 2, 61), 20, 400);
  ConvexOptions options;
  options.max_condition = 1e6;
  const ConvexRate rate = SolveConvexRate(log.data, options);
  ASSERT_EQ(rate.status, ConvexStatus::kOptimal) << rate.message;
  EXPECT_NEAR(rate.lambda_scaled * log.data.rate_scale, -0.2, 2e-3);
}

TEST(ConvexWitness, UnstableLoopHasPositiveSemidefiniteWitness) {
  // Growing oscillation (poles 0.05 ± i·1.5) and a diverging axis: no
  // quadratic V decreases on every sample; the dual weights prove it.
  for (const auto& [k, d] : std::vector<std::pair<std::vector<double>, std::vector<double>>>{
           {{2.25}, {-0.1}}, {{4.0, 2.25}, {2.0, -0.1}}}) {
    const MatrixXd a = LoopMatrix(k, d);
    const int n = static_cast<int>(a.rows());
    const Log log = Simulate(a, InitialStates(n, 3, 70 + n), 30, 500);
    ConvexOptions options;
    const ConvexResult result = SolveConvex(log.data, log.time, 0.0, options);
    ASSERT_EQ(result.status, ConvexStatus::kOptimal) << result.message;
    ASSERT_GT(result.epsilon_scaled, 0);
    // Independent check: G = Σ μ_i M_i from the weights and the raw samples.
    ASSERT_EQ(result.dual_weights.size(), static_cast<std::size_t>(log.data.xi.rows()));
    MatrixXd g = MatrixXd::Zero(n, n);
    double sum = 0;
    for (Eigen::Index i = 0; i < log.data.xi.rows(); ++i) {
      const double mu = result.dual_weights[i];
      ASSERT_GE(mu, 0);
      sum += mu;
      const VectorXd x = log.data.xi.row(i).transpose();
      const VectorXd y = 2 * log.data.xi_dot.row(i).transpose();
      g += mu * 0.5 * (x * y.transpose() + y * x.transpose());
    }
    EXPECT_NEAR(sum, 1, 1e-12);
    const VectorXd eig = Eigen::SelfAdjointEigenSolver<MatrixXd>(g).eigenvalues();
    const double norm = eig.cwiseAbs().maxCoeff();
    EXPECT_GE(eig(0), -1e-6 * norm) << "G is not positive semidefinite: " << eig.transpose();
    // The bound the dual proves is the optimum, and positive.
    const double delta = n / options.max_condition;
    const double bound = delta * g.trace() + n * (1 - delta) * eig(0);
    EXPECT_NEAR(bound, result.witness_bound, 1e-9 * std::max(1.0, bound));
    EXPECT_GT(bound, 0);
    EXPECT_NEAR(bound, result.epsilon_scaled, 1e-6 * std::max(1.0, result.epsilon_scaled));
    // And it points at time spans of the log.
    ASSERT_FALSE(result.witness.empty());
    double span_weight = 0;
    for (const WitnessSpan& span : result.witness) {
      EXPECT_LE(span.begin, span.end);
      EXPECT_DOUBLE_EQ(span.begin, log.time(span.first));
      EXPECT_DOUBLE_EQ(span.end, log.time(span.last));
      span_weight += span.weight;
    }
    EXPECT_GT(span_weight, 0.99);
  }
}

TEST(ConvexWitness, SpansMergeConsecutiveSamples) {
  const VectorXd time = VectorXd::LinSpaced(8, 0.0, 0.7);
  const std::vector<double> weights = {0, 0.1, 0.2, 0, 0, 0.6, 0.1, 0};
  const std::vector<WitnessSpan> spans = WitnessSpans(time, weights);
  ASSERT_EQ(spans.size(), 2u);
  EXPECT_DOUBLE_EQ(spans[0].weight, 0.7);
  EXPECT_EQ(spans[0].first, 5);
  EXPECT_EQ(spans[0].last, 6);
  EXPECT_DOUBLE_EQ(spans[0].begin, time(5));
  EXPECT_DOUBLE_EQ(spans[0].end, time(6));
  EXPECT_NEAR(spans[1].weight, 0.3, 1e-15);
  EXPECT_EQ(spans[1].first, 1);
  EXPECT_EQ(spans[1].last, 2);
  // A gap larger than max_gap splits a run.
  const std::vector<WitnessSpan> split = WitnessSpans(time, weights, 1e-3, 0.05);
  EXPECT_EQ(split.size(), 4u);
  try {
    (void)WitnessSpans(time, {0.5, 0.5});
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_STREQ(error.what(), "convex: 2 weights for 8 time stamps");
  }
}

TEST(ConvexOutcomes, IdenticalSamplesAreDegenerate) {
  ScaledData data;
  data.xi = MatrixXd::Ones(50, 2);
  data.xi_dot = MatrixXd::Ones(50, 2);
  data.xi_dot.col(0).setConstant(-1);
  data.scale = VectorXd::Ones(2);
  const ConvexResult result = SolveConvex(data, 0.1);
  EXPECT_EQ(result.status, ConvexStatus::kDegenerate) << result.message;
  EXPECT_NE(result.message.find("span 1 of 2 directions"), std::string::npos) << result.message;
  EXPECT_EQ(to_string(result.status), "degenerate");
  // A solution is still returned, feasible and with the right ε.
  ASSERT_EQ(result.q_scaled.rows(), 2);
  ExpectFeasible(result.q_scaled, 100);
  EXPECT_NEAR(result.epsilon_scaled, Constraints(data, result.q_scaled, 0.1).maxCoeff(), 1e-9);
}

TEST(ConvexOutcomes, FewerSamplesThanUnknownsAreDegenerate) {
  const MatrixXd a = LoopMatrix({1.0, 2.0}, {1.0, 1.0});
  const Log log = Simulate(a, InitialStates(4, 1, 81), 1, 8);  // 8 samples, 11 unknowns
  const ConvexResult result = SolveConvex(log.data, 0.0);
  EXPECT_EQ(result.status, ConvexStatus::kDegenerate) << result.message;
  EXPECT_EQ(result.message,
            "degenerate data: 8 samples for 11 unknowns; Q is not determined by the data");
}

TEST(ConvexOutcomes, AllZeroSamplesGiveNoRate) {
  ScaledData data;
  data.xi = MatrixXd::Zero(20, 2);
  data.xi_dot = MatrixXd::Zero(20, 2);
  const ConvexRate rate = SolveConvexRate(data);
  EXPECT_EQ(rate.status, ConvexStatus::kDegenerate);
  EXPECT_EQ(rate.message, "degenerate data: every sample has xi = 0");
  const ConvexResult result = SolveConvex(data, 0.0);
  EXPECT_EQ(result.status, ConvexStatus::kDegenerate) << result.message;
  EXPECT_NEAR(result.epsilon_scaled, 0, 1e-12);
}

TEST(ConvexOutcomes, IterationLimitIsAnOutcome) {
  const MatrixXd a = LoopMatrix({4.0}, {1.0});
  const Log log = Simulate(a, InitialStates(2, 2, 91), 10, 200);
  ConvexOptions options;
  options.max_iterations = 3;
  const ConvexResult result = SolveConvex(log.data, 0.2, options);
  EXPECT_EQ(result.status, ConvexStatus::kIterationLimit) << result.message;
  EXPECT_NE(result.message.find("after 3 iterations"), std::string::npos) << result.message;
  options.max_iterations = 200;
  options.max_rounds = 1;
  const ConvexResult rounds = SolveConvex(log.data, 0.2, options);
  if (rounds.status != ConvexStatus::kOptimal) {  // one round may already suffice
    EXPECT_EQ(rounds.status, ConvexStatus::kIterationLimit);
    EXPECT_NE(rounds.message.find("after max_rounds = 1 rounds"), std::string::npos)
        << rounds.message;
  }
  // The interior point's own limit, for each objective.
  options.max_iterations = 3;
  for (ConvexObjective objective : {ConvexObjective::kCvar, ConvexObjective::kHinge}) {
    options.objective = objective;
    const ConvexResult slacked = SolveConvex(log.data, 0.2, options);
    EXPECT_EQ(slacked.status, ConvexStatus::kIterationLimit) << slacked.message;
    EXPECT_NE(slacked.message.find("interior point stopped after 3 iterations"), std::string::npos)
        << slacked.message;
  }
}

TEST(ConvexOutcomes, BadInputThrows) {
  const MatrixXd a = LoopMatrix({4.0}, {1.0});
  const Log log = Simulate(a, InitialStates(2, 1, 95), 10, 50);
  const auto expect_message = [&](const ScaledData& data, double lambda,
                                  const ConvexOptions& options, const std::string& message) {
    try {
      (void)SolveConvex(data, lambda, options);
      FAIL() << "expected InputError: " << message;
    } catch (const InputError& error) {
      EXPECT_EQ(error.what(), message);
    }
  };
  ConvexOptions options;
  options.max_condition = 2;
  expect_message(log.data, 0, options,
                 "column 'convex.max_condition': must be finite and > n = 2 (tr Q = n, "
                 "Q >= (n/max_condition) I), got 2");
  options = {};
  options.tolerance = 0;
  expect_message(log.data, 0, options, "column 'convex.tolerance': must be in (0, 1e-2], got 0");
  options = {};
  options.cvar_beta = 1.5;
  expect_message(log.data, 0, options, "column 'convex.cvar_beta': must be in (0, 1], got 1.5");
  options = {};
  options.hinge_gamma = INFINITY;
  expect_message(log.data, 0, options, "column 'convex.hinge_gamma': must be finite, got inf");
  options = {};
  options.max_iterations = 0;
  expect_message(log.data, 0, options, "column 'convex.max_iterations': must be >= 1, got 0");
  expect_message(log.data, NAN, {}, "column 'lambda': must be finite, got nan");
  ScaledData bad = log.data;
  bad.xi(3, 1) = INFINITY;
  expect_message(bad, 0, {}, "convex: the dataset holds NaN or Inf values");
  bad = log.data;
  bad.xi_dot = MatrixXd::Zero(49, 2);
  expect_message(bad, 0, {}, "convex: xi_dot is 49 x 2 but xi is 50 x 2");
  expect_message(ScaledData{}, 0, {}, "convex: the dataset holds no samples");
  EXPECT_THROW((void)SolveConvex(log.data, VectorXd::Zero(3), 0.0), InputError);
}

}  // namespace
}  // namespace lyapcert
