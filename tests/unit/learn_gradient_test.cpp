// Finite-difference checks of the learners' hand-written gradients: the
// neural loss and the paper loss w.r.t. every weight and bias, and HingeLoss
// w.r.t. Q, each near the origin, at tiny states and at random states.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "learn/neural/mlp.h"
#include "learn/neural/objectives.h"
#include "lyapcert/error.h"
#include "lyapcert/learn.h"
#include "lyapcert/scaling.h"

namespace lyapcert {
namespace {

using internal::StandardNormal;

// A central difference is O(h²) accurate; with h = 1e-5·max(1, |x|) the
// truncation error is ~1e-10 relative and the rounding error ~1e-11, so
// 1e-6 relative leaves a wide margin. A component that misses it must show
// its error falling like h² (≤ 0.3x when h halves: 0.25 ideal).
constexpr double kRelativeTolerance = 1e-6;

using Function = std::function<double(const Eigen::VectorXd&, Eigen::VectorXd*)>;

void ExpectGradientMatches(const Function& f, const Eigen::VectorXd& x) {
  Eigen::VectorXd gradient;
  f(x, &gradient);
  ASSERT_EQ(gradient.size(), x.size());
  ASSERT_TRUE(gradient.allFinite());
  const double scale = gradient.cwiseAbs().maxCoeff();
  ASSERT_GT(scale, 0.0) << "a zero gradient checks nothing";
  auto difference = [&](Eigen::Index i, double h) {
    Eigen::VectorXd plus = x, minus = x;
    plus(i) += h;
    minus(i) -= h;
    return (f(plus, nullptr) - f(minus, nullptr)) / (2 * h);
  };
  int checked = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = 1e-5 * std::max(1.0, std::abs(x(i)));
    const double error = std::abs(difference(i, h) - gradient(i));
    const double allowed = kRelativeTolerance * (std::abs(gradient(i)) + 1e-3 * scale);
    if (error <= allowed) {
      ++checked;
      continue;
    }
    const double error_half = std::abs(difference(i, h / 2) - gradient(i));
    EXPECT_LE(error_half, 0.3 * error) << "component " << i << ": analytic " << gradient(i)
                                       << ", error " << error << " does not shrink like h²";
    ++checked;
  }
  EXPECT_EQ(checked, x.size());
}

Eigen::MatrixXd Gaussian(Eigen::Index rows, Eigen::Index cols, double sigma, std::mt19937_64& rng) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = sigma * StandardNormal(rng);
  }
  return m;
}

// Random parameters, biases included, so that no ReLU sits at its kink even
// for inputs at the origin.
Eigen::VectorXd RandomParams(Eigen::Index size, std::mt19937_64& rng) {
  return Gaussian(size, 1, 0.5, rng);
}

// c_i = ξ_iᵀQ(2ξ̇_i + λξ_i), one sample at a time (the test's own reference).
Eigen::VectorXd LoopC(const Eigen::MatrixXd& xi, const Eigen::MatrixXd& xi_dot,
                      const Eigen::MatrixXd& q, double lambda) {
  Eigen::VectorXd c(xi.rows());
  for (Eigen::Index i = 0; i < xi.rows(); ++i) {
    const Eigen::VectorXd x = xi.row(i).transpose();
    const Eigen::VectorXd w = 2 * xi_dot.row(i).transpose() + lambda * x;
    c(i) = x.dot(q * w);
  }
  return c;
}

// Keeps the samples whose c_i + γ is far from the hinge's kink.
std::vector<Eigen::Index> AwayFromKink(const Eigen::VectorXd& c, double gamma, double margin) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < c.size(); ++i) {
    if (std::abs(c(i) + gamma) > margin) keep.push_back(i);
  }
  return keep;
}

Eigen::MatrixXd Rows(const Eigen::MatrixXd& x, const std::vector<Eigen::Index>& rows) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), x.cols());
  for (std::size_t r = 0; r < rows.size(); ++r) out.row(r) = x.row(rows[r]);
  return out;
}

double Median(Eigen::VectorXd v) {
  std::sort(v.data(), v.data() + v.size());
  return v(v.size() / 2);
}

struct Regime {
  const char* name;
  double state_scale;  // typical |ξ̃|
};
const Regime kRegimes[] = {{"near origin", 1e-3}, {"tiny states", 1e-9}, {"random states", 1.0}};

class NeuralGradient : public ::testing::TestWithParam<int> {};

TEST_P(NeuralGradient, MatchesFiniteDifferencesInEveryRegime) {
  const int n = GetParam();
  constexpr double kLambda = 0.3;
  for (const Regime& regime : kRegimes) {
    SCOPED_TRACE(regime.name);
    std::mt19937_64 rng(internal::SubSeed(42, static_cast<std::uint64_t>(n)));
    const double s = regime.state_scale;
    const Eigen::MatrixXd inputs = Gaussian(24, n, s, rng);
    const Eigen::MatrixXd xi = Gaussian(200, n, s, rng);
    const Eigen::MatrixXd xi_dot = Gaussian(200, n, s, rng);
    const std::vector<int> hidden = {7, 5};
    constexpr double kMaxCondition = 20;

    // Q̃ at the test point, then γ so that some samples are active and some
    // not, and drop the samples near the kink.
    internal::NeuralObjective probe(inputs, xi, xi_dot, kLambda, 0.0, hidden, kMaxCondition);
    const Eigen::VectorXd params = RandomParams(probe.mlp().parameter_count(), rng);
    Eigen::MatrixXd q;
    probe.Evaluate(params, nullptr, &q);
    const Eigen::VectorXd c = LoopC(xi, xi_dot, q, kLambda);
    const double typical = Median(c.cwiseAbs());
    const double gamma = 0.3 * typical;
    const std::vector<Eigen::Index> keep = AwayFromKink(c, gamma, 0.05 * typical);
    ASSERT_GT(keep.size(), 100u);
    const Eigen::MatrixXd kept_xi = Rows(xi, keep), kept_xi_dot = Rows(xi_dot, keep);
    const Eigen::VectorXd kept_c = LoopC(kept_xi, kept_xi_dot, q, kLambda);
    ASSERT_GT((kept_c.array() + gamma > 0).count(), 10);
    ASSERT_GT((kept_c.array() + gamma < 0).count(), 10);

    internal::NeuralObjective objective(inputs, kept_xi, kept_xi_dot, kLambda, gamma, hidden,
                                        kMaxCondition);
    // The vectorised loss equals the per-sample definition.
    const double loss = objective.Evaluate(params, nullptr, nullptr);
    EXPECT_NEAR(loss, (kept_c.array() + gamma).max(0.0).mean(), 1e-12 * typical);
    ExpectGradientMatches([&](const Eigen::VectorXd& p,
                              Eigen::VectorXd* g) { return objective.Evaluate(p, g, nullptr); },
                          params);
  }
}

INSTANTIATE_TEST_SUITE_P(Dimensions, NeuralGradient, ::testing::Values(2, 4));

// The reference's per-sample L(ξ_i), recomputed by a plain loop.
Eigen::MatrixXd PaperL(internal::PaperObjective& objective, const Eigen::VectorXd& params,
                       const Eigen::VectorXd& x) {
  const internal::Mlp& mlp = objective.mlp();
  internal::Mlp::Workspace ws = mlp.MakeWorkspace(1);
  mlp.Forward(params, Eigen::MatrixXd(x), &ws);
  const Eigen::VectorXd raw = ws.activation.back().col(0);
  const int n = static_cast<int>(x.size());
  Eigen::MatrixXd l = Eigen::MatrixXd::Zero(n, n);
  const auto order = internal::TriangleOrder(n);
  for (std::size_t t = 0; t < order.size(); ++t) {
    const auto [j, k] = order[t];
    l(j, k) = j == k ? std::log1p(std::exp(raw(t))) : raw(t);
  }
  return l;
}

class PaperGradient : public ::testing::TestWithParam<int> {};

TEST_P(PaperGradient, MatchesFiniteDifferencesInEveryRegime) {
  const int n = GetParam();
  constexpr double kLambda = 0.1;
  for (const Regime& regime : kRegimes) {
    SCOPED_TRACE(regime.name);
    std::mt19937_64 rng(internal::SubSeed(7, static_cast<std::uint64_t>(n)));
    const double s = regime.state_scale;
    const Eigen::MatrixXd xi = Gaussian(150, n, s, rng);
    const Eigen::MatrixXd xi_dot = Gaussian(150, n, s, rng);
    const std::vector<int> hidden = {6, 5};
    internal::PaperObjective probe(xi, xi_dot, kLambda, 0.0, hidden);
    const Eigen::VectorXd params = RandomParams(probe.mlp().parameter_count(), rng);

    Eigen::VectorXd c(xi.rows());
    for (Eigen::Index i = 0; i < xi.rows(); ++i) {
      const Eigen::MatrixXd l = PaperL(probe, params, xi.row(i).transpose());
      c(i) = LoopC(xi.row(i), xi_dot.row(i), l * l.transpose(), kLambda)(0);
    }
    const double typical = Median(c.cwiseAbs());
    const double gamma = 0.3 * typical;
    const std::vector<Eigen::Index> keep = AwayFromKink(c, gamma, 0.05 * typical);
    ASSERT_GT(keep.size(), 80u);
    const Eigen::MatrixXd kept_xi = Rows(xi, keep), kept_xi_dot = Rows(xi_dot, keep);
    Eigen::VectorXd kept_c(static_cast<Eigen::Index>(keep.size()));
    for (std::size_t r = 0; r < keep.size(); ++r) kept_c(r) = c(keep[r]);
    ASSERT_GT((kept_c.array() + gamma > 0).count(), 10);
    ASSERT_GT((kept_c.array() + gamma < 0).count(), 10);

    internal::PaperObjective objective(kept_xi, kept_xi_dot, kLambda, gamma, hidden);
    Eigen::MatrixXd last_q;
    const double loss = objective.Evaluate(params, nullptr, &last_q);
    EXPECT_NEAR(loss, (kept_c.array() + gamma).max(0.0).mean(), 1e-12 * typical);
    const Eigen::MatrixXd l_last = PaperL(objective, params, kept_xi.bottomRows(1).transpose());
    EXPECT_LE((last_q - l_last * l_last.transpose()).norm(), 1e-12 * last_q.norm());
    ExpectGradientMatches([&](const Eigen::VectorXd& p,
                              Eigen::VectorXd* g) { return objective.Evaluate(p, g, nullptr); },
                          params);
  }
}

INSTANTIATE_TEST_SUITE_P(Dimensions, PaperGradient, ::testing::Values(2, 4));

// HingeLoss's ∂ψ/∂Q: dψ = ⟨G, dQ⟩ for symmetric dQ, so a symmetric
// perturbation of (j, k) and (k, j) by h changes ψ by h·(G_jk + G_kj).
TEST(HingeLossGradient, MatchesFiniteDifferencesInEveryRegime) {
  constexpr int n = 4;
  constexpr double kLambda = 0.2;
  for (const Regime& regime : kRegimes) {
    SCOPED_TRACE(regime.name);
    std::mt19937_64 rng(11);
    const double s = regime.state_scale;
    const Eigen::MatrixXd a = Gaussian(n, n, 1.0, rng);
    const Eigen::MatrixXd q = a * a.transpose() + Eigen::MatrixXd::Identity(n, n);
    ScaledData data;
    data.xi = Gaussian(300, n, s, rng);
    data.xi_dot = Gaussian(300, n, s, rng);
    const Eigen::VectorXd c = LoopC(data.xi, data.xi_dot, q, kLambda);
    const double typical = Median(c.cwiseAbs());
    const double gamma = 0.3 * typical;
    const std::vector<Eigen::Index> keep = AwayFromKink(c, gamma, 0.05 * typical);
    data.xi = Rows(data.xi, keep);
    data.xi_dot = Rows(data.xi_dot, keep);
    data.scale = Eigen::VectorXd::Ones(n);
    const Eigen::VectorXd kept_c = LoopC(data.xi, data.xi_dot, q, kLambda);
    ASSERT_GT((kept_c.array() + gamma > 0).count(), 10);
    ASSERT_GT((kept_c.array() + gamma < 0).count(), 10);

    Eigen::MatrixXd gradient;
    const double loss = internal::HingeLoss(data, q, kLambda, gamma, &gradient);
    EXPECT_NEAR(loss, (kept_c.array() + gamma).max(0.0).mean(), 1e-12 * typical);
    EXPECT_EQ(gradient, gradient.transpose());

    // Flatten the lower triangle: x_t ↔ (j, k), perturbing both halves.
    const auto order = internal::TriangleOrder(n);
    Eigen::VectorXd x(static_cast<Eigen::Index>(order.size()));
    for (std::size_t t = 0; t < order.size(); ++t) x(t) = q(order[t].first, order[t].second);
    auto unflatten = [&](const Eigen::VectorXd& v) {
      Eigen::MatrixXd m(n, n);
      for (std::size_t t = 0; t < order.size(); ++t) {
        m(order[t].first, order[t].second) = m(order[t].second, order[t].first) = v(t);
      }
      return m;
    };
    ExpectGradientMatches(
        [&](const Eigen::VectorXd& v, Eigen::VectorXd* g) {
          Eigen::MatrixXd gq;
          const double value =
              internal::HingeLoss(data, unflatten(v), kLambda, gamma, g ? &gq : nullptr);
          if (g != nullptr) {
            g->resize(v.size());
            for (std::size_t t = 0; t < order.size(); ++t) {
              const auto [j, k] = order[t];
              (*g)(t) = j == k ? gq(j, j) : gq(j, k) + gq(k, j);
            }
          }
          return value;
        },
        x);
  }
}

TEST(HingeLoss, RejectsAQOfTheWrongSize) {
  ScaledData data;
  data.xi = Eigen::MatrixXd::Ones(5, 2);
  data.xi_dot = Eigen::MatrixXd::Ones(5, 2);
  data.scale = Eigen::VectorXd::Ones(2);
  try {
    (void)internal::HingeLoss(data, Eigen::MatrixXd::Identity(3, 3), 0.1, 0.01);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "HingeLoss: Q is 3 x 3, the data has n = 2");
  }
}

TEST(HingeLoss, OfAStrictlyDecreasingSampleIsZeroWithZeroGradient) {
  // ẋ = −x on one axis pair: c = 2ξᵀQξ̇ + λξᵀQξ = (λ − 2)ξᵀξ with Q = I.
  ScaledData data;
  data.xi = (Eigen::MatrixXd(2, 2) << 1, 2, -3, 0.5).finished();
  data.xi_dot = -data.xi;
  data.scale = Eigen::VectorXd::Ones(2);
  Eigen::MatrixXd gradient;
  EXPECT_EQ(internal::HingeLoss(data, Eigen::MatrixXd::Identity(2, 2), 0.5, 0.1, &gradient), 0.0);
  EXPECT_EQ(gradient, Eigen::MatrixXd::Zero(2, 2));
  // With λ = 3 every c is positive: ψ = mean(ξᵀξ) + γ.
  EXPECT_NEAR(internal::HingeLoss(data, Eigen::MatrixXd::Identity(2, 2), 3.0, 0.1),
              0.5 * (5 + 9.25) + 0.1, 1e-14);
}

}  // namespace
}  // namespace lyapcert
