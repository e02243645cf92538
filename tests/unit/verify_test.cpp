// The verifier against known answers: linear loops with their Lyapunov
// equation, unstable loops, invariance under units and time scale.
#include "lyapcert/verify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include "lyapcert/certify.h"
#include "lyapcert/error.h"
#include "lyapcert/scaling.h"
#include "lyapcert/simulate.h"
#include "support/labelled_suite.h"
#include "support/linear_loop.h"
#include "verify/statistics.h"

namespace lyapcert {
namespace {

using testing::ClosedLoop;
using testing::ExactLog;
using testing::SolveLyapunov;

Dataset DampedOscillator(double wn, double zeta, double dt, int steps) {
  const Eigen::MatrixXd a = ClosedLoop(Eigen::MatrixXd::Constant(1, 1, wn * wn),
                                       Eigen::MatrixXd::Constant(1, 1, 2 * zeta * wn));
  return ExactLog(
      a, {Eigen::Vector2d(1.0, 0.0), Eigen::Vector2d(0.0, wn), Eigen::Vector2d(-0.5, 0.3 * wn)}, dt,
      steps, {"x"});
}

TEST(Verify, LyapunovEquationSolutionIsCertifiedWithoutViolations) {
  const double wn = 2.0, zeta = 0.5;
  const Eigen::MatrixXd a = ClosedLoop(Eigen::MatrixXd::Constant(1, 1, wn * wn),
                                       Eigen::MatrixXd::Constant(1, 1, 2 * zeta * wn));
  const Eigen::MatrixXd q = SolveLyapunov(a, Eigen::MatrixXd::Identity(2, 2));
  // V̇ = −ξᵀξ ≤ −V/λ_max(Q): every rate below 1/λ_max(Q) holds on every sample.
  const double rate =
      1.0 / Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(q).eigenvalues().maxCoeff();
  const Dataset data = DampedOscillator(wn, zeta, 0.01, 800);
  const Verification v = Verify(data, q, 0.9 * rate);
  EXPECT_EQ(v.verdict, Verdict::kCertified) << v.reason;
  EXPECT_EQ(v.violations, 0);
  EXPECT_EQ(v.level, 0.0);
  EXPECT_LE(v.epsilon_max, 0.0);
  EXPECT_GE(v.lambda_max, 0.9 * rate);
  ASSERT_EQ(v.axes.size(), 1u);
  EXPECT_EQ(v.axes[0].ultimate_bound, 0.0);
}

TEST(Verify, BestRateOfTheLyapunovSolutionIsAtLeastItsWorstSampleRate) {
  const Eigen::MatrixXd a =
      ClosedLoop(Eigen::MatrixXd::Constant(1, 1, 4.0), Eigen::MatrixXd::Constant(1, 1, 2.0));
  const Eigen::MatrixXd q = SolveLyapunov(a, Eigen::MatrixXd::Identity(2, 2));
  const Dataset data = DampedOscillator(2.0, 0.5, 0.01, 800);
  // The library's bracket starts from the symmetric part of Q (a Q built by
  // ToPhysical may be asymmetric in its last bit).
  const Eigen::MatrixXd vd = EvaluateCertificate(data, 0.5 * (q + q.transpose()), 0.0);
  double strict = 1e300;
  for (Eigen::Index i = 0; i < vd.rows(); ++i) strict = std::min(strict, -vd(i, 1) / vd(i, 0));
  const Verification v = Verify(data, q, 0.0);
  const double best = v.lambda_level;
  EXPECT_GE(best, strict * (1 - 1e-3));
  // The reported rate is read on the large errors (V > 4·level): it never
  // exceeds the slowest decay of this noise-free orbit by more than 1 %
  // (trap 13; the orbit's smallest samples are left out).
  EXPECT_LE(v.lambda_max, strict * 1.01);
  EXPECT_GE(v.lambda_max, strict * (1 - 2e-3));
  EXPECT_EQ(CertifiableRate(data, q), v.lambda_max);
  // The level rule is monotone in λ: certified just below, not far above.
  VerifyOptions level_only;
  level_only.compute_rate = false;
  EXPECT_EQ(Verify(data, q, 0.99 * best, level_only).verdict, Verdict::kCertified);
  EXPECT_NE(Verify(data, q, 1.05 * best, level_only).verdict, Verdict::kCertified);
  // With the rate computed, a certificate is stated no faster than large
  // errors decay: between λ_max and the level's rate the level bought the
  // rate (trap 13), and the verdict says so.
  ASSERT_LT(v.lambda_max, 0.98 * best);
  const Verification above = Verify(data, q, 0.99 * best);
  EXPECT_EQ(above.verdict, Verdict::kInconclusive);
  EXPECT_NE(above.reason.find("is not shown"), std::string::npos) << above.reason;
  EXPECT_EQ(Verify(data, q, 0.99 * v.lambda_max).verdict, Verdict::kCertified);
}

// The level rate as docs/verdict.md states it, decided by the public
// verdict at every step: Verification::lambda_level must be that rate to the
// last bit, and the reported rate never above it.
double ReferenceRate(const Dataset& data, const Eigen::MatrixXd& q) {
  VerifyOptions options;
  options.compute_rate = false;
  const auto certified = [&](double lambda) {
    return Verify(data, q, lambda, options).verdict == Verdict::kCertified;
  };
  if (!certified(0.0)) return 0.0;
  // The library's bracket starts from the symmetric part of Q (a Q built by
  // ToPhysical may be asymmetric in its last bit).
  const Eigen::MatrixXd vd = EvaluateCertificate(data, 0.5 * (q + q.transpose()), 0.0);
  double hi = 0;
  for (Eigen::Index i = 0; i < vd.rows(); ++i) {
    if (vd(i, 0) > 0) hi = std::max(hi, -vd(i, 1) / vd(i, 0));
  }
  if (!(hi > 0)) return 0.0;
  // The bracket grows from the top (Verify's hint is the λ asked, 0 here)
  // by doublings while certified, else by halvings until certified.
  double lo = 0;
  if (certified(hi)) {
    lo = hi;
    hi *= 2;
    while (hi < 1e12 && certified(hi)) {
      lo = hi;
      hi *= 2;
    }
    if (hi >= 1e12) return lo;
  } else {
    const double top = hi;
    lo = 0.5 * hi;
    while (lo > 1e-12 * top && !certified(lo)) {
      hi = lo;
      lo *= 0.5;
    }
    if (!certified(lo)) return 0.0;
  }
  while (hi - lo > 1e-3 * hi) {
    const double mid = std::sqrt(lo * hi);
    (certified(mid) ? lo : hi) = mid;
  }
  return lo;
}

TEST(Verify, RateSearchEqualsTheVerdictBisectionOnTheLabelledSuite) {
  int certified_somewhere = 0;
  for (const LabelledCase& c : LabelledSuite()) {
    const Dataset data = MakeDataset(Simulate(c.spec));
    const ScaledData scaled = Scale(data);
    const int n = data.dimension();
    // Two Q per case: the identity and a coupled one, in scaled coordinates.
    Eigen::MatrixXd coupled = Eigen::MatrixXd::Identity(n, n);
    for (int k = 0; k < data.axis_count(); ++k)
      coupled(k, data.axis_count() + k) = coupled(data.axis_count() + k, k) = 0.4;
    for (const Eigen::MatrixXd& q_scaled :
         {Eigen::MatrixXd(Eigen::MatrixXd::Identity(n, n)), coupled}) {
      const Eigen::MatrixXd q = ToPhysical(scaled, q_scaled);
      const Verification v = Verify(data, q, 0.0);
      const double rate = v.lambda_level;
      EXPECT_EQ(rate, ReferenceRate(data, q)) << c.spec.name;
      EXPECT_LE(v.lambda_max, rate) << c.spec.name;
      // A hint (the bracket's start) changes the cost, not the answer
      // beyond the search's resolution.
      const Verifier verifier(data);
      for (double hint : {0.3 * rate, 3.0 * rate, 1e-6, 1e6}) {
        EXPECT_NEAR(verifier.CertifiableRate(q, {}, hint), v.lambda_max, 2e-3 * v.lambda_max)
            << c.spec.name << " hint " << hint;
      }
      certified_somewhere += rate > 0;
    }
  }
  EXPECT_GE(certified_somewhere, 6);  // the comparison covers real searches (9 today)
}

TEST(Verify, GrowingOscillationIsNotCertifiedByAnyReasonableQ) {
  const double wn = 1.0, zeta = -0.02;  // slow growth
  const Eigen::MatrixXd a = ClosedLoop(Eigen::MatrixXd::Constant(1, 1, wn * wn),
                                       Eigen::MatrixXd::Constant(1, 1, 2 * zeta * wn));
  const Dataset data = ExactLog(a, {Eigen::Vector2d(0.1, 0.0)}, 0.01, 20000, {"x"});
  // The "mirror" loop's Lyapunov solution: the best guess for a mirrored A.
  const Eigen::MatrixXd mirror = ClosedLoop(Eigen::MatrixXd::Constant(1, 1, wn * wn),
                                            Eigen::MatrixXd::Constant(1, 1, -2 * zeta * wn));
  for (const Eigen::MatrixXd& q : {Eigen::MatrixXd(Eigen::MatrixXd::Identity(2, 2)),
                                   SolveLyapunov(mirror, Eigen::MatrixXd::Identity(2, 2))}) {
    const Verification v = Verify(data, q, 0.0);
    EXPECT_EQ(v.verdict, Verdict::kNotCertified) << v.reason;
    EXPECT_EQ(CertifiableRate(data, q), 0.0);
  }
}

TEST(Verify, UndampedOscillationIsNotCertified) {
  const Eigen::MatrixXd a =
      ClosedLoop(Eigen::MatrixXd::Constant(1, 1, 9.0), Eigen::MatrixXd::Zero(1, 1));
  const Dataset data = ExactLog(a, {Eigen::Vector2d(1.0, 0.0)}, 0.01, 3000, {"x"});
  // The energy Q = diag(ω², 1) is constant along the orbit: V̇ = 0, no decay.
  const Eigen::Matrix2d energy = Eigen::Vector2d(9.0, 1.0).asDiagonal();
  EXPECT_NE(Verify(data, energy, 0.1).verdict, Verdict::kCertified);
  EXPECT_EQ(CertifiableRate(data, energy), 0.0);
}

TEST(Verify, VerdictAndRatiosDoNotDependOnUnitsOrTimeUnit) {
  const Eigen::MatrixXd a =
      ClosedLoop(Eigen::MatrixXd::Constant(1, 1, 4.0), Eigen::MatrixXd::Constant(1, 1, 0.8));
  const Eigen::MatrixXd q = SolveLyapunov(a, Eigen::MatrixXd::Identity(2, 2));
  const Dataset base = DampedOscillator(2.0, 0.2, 0.01, 1500);
  const double lambda = 0.5;
  const Verification vb = Verify(base, q, lambda);

  // Feet instead of metres: ξ → 1000ξ, Q → Q/10⁶.
  Dataset feet = base;
  feet.xi *= 1000;
  feet.xi_dot *= 1000;
  const Verification vf = Verify(feet, q / 1e6, lambda);
  EXPECT_EQ(vf.verdict, vb.verdict);
  EXPECT_NEAR(vf.level, vb.level, 1e-9 * std::max(1.0, vb.level));
  ASSERT_EQ(vf.axes.size(), 1u);
  EXPECT_NEAR(vf.axes[0].ultimate_bound, 1000 * vb.axes[0].ultimate_bound,
              1e-6 * (1 + vf.axes[0].ultimate_bound));
  EXPECT_NEAR(vf.axes[0].bound_ratio, vb.axes[0].bound_ratio, 1e-9);

  // Minutes instead of seconds: t → t/60, ė → 60ė, ë → 3600ë, λ → 60λ;
  // with S = diag(1, 1/60), Q → S Q S keeps V.
  Dataset minutes = base;
  minutes.time /= 60;
  minutes.xi.col(1) *= 60;
  minutes.xi_dot.col(0) *= 60;
  minutes.xi_dot.col(1) *= 3600;
  const Eigen::Matrix2d s = Eigen::Vector2d(1.0, 1.0 / 60).asDiagonal();
  const Verification vm = Verify(minutes, s * q * s, 60 * lambda);
  EXPECT_EQ(vm.verdict, vb.verdict);
  EXPECT_NEAR(vm.level, vb.level, 1e-9 * std::max(1.0, vb.level));
  EXPECT_NEAR(vm.lambda_max, 60 * vb.lambda_max, 1e-2 * 60 * vb.lambda_max);
}

TEST(Verify, HiddenUnstableAxisIsCaughtPerAxis) {
  // Axis x stable, axis y slowly growing; a Q that almost ignores y.
  Eigen::MatrixXd k = Eigen::Vector2d(4.0, 1.0).asDiagonal();
  Eigen::MatrixXd d = Eigen::Vector2d(2.0, -0.05).asDiagonal();
  const Eigen::MatrixXd a = ClosedLoop(k, d);
  Eigen::VectorXd x0(4);
  x0 << 1.0, 0.2, 0.0, 0.0;
  const Dataset data = ExactLog(a, {x0}, 0.01, 6000, {"x", "y"});
  Eigen::MatrixXd q = Eigen::MatrixXd::Identity(4, 4);
  q(1, 1) = q(3, 3) = 1e-6;
  const Verification v = Verify(data, q, 0.1);
  EXPECT_NE(v.verdict, Verdict::kCertified) << v.reason;
}

// An altitude log sampled once a second, at rest (ξ = 0) until its rows are
// filled in; one segment, the noise floor and smoothing window given.
Dataset AltitudeAtRest(int n, double noise_std) {
  Dataset d;
  d.axes = {"altitude"};
  d.time = Eigen::VectorXd::LinSpaced(n, 0, n - 1);
  d.xi = Eigen::MatrixXd::Zero(n, 2);
  d.xi_dot = Eigen::MatrixXd::Zero(n, 2);
  d.segments = {{0, n}};
  d.noise_std = Eigen::VectorXd::Constant(1, noise_std);
  d.smoothing_window = 60;
  return d;
}

// A loss of altitude at a constant setpoint: after 600 s of cruise the error
// grows at 20 ft/s for 300 s, to the log's end. V = a e² + 2b e ė + c ė² with b < 0 (a
// learned Q of this shape) falls along the descent while |e| grows: the
// growth in the data's own metric decides, whatever V says.
TEST(Verify, AnErrorGrowingWithoutBoundIsNotCertifiedWhateverQ) {
  Eigen::Matrix2d q;
  q << 4.8e-8, -1.344e-5, -1.344e-5, 3.8e-3;
  ASSERT_GT(q.determinant(), 0);
  for (const double noise_std : {0.0, 25 / std::sqrt(12.0)}) {
    Dataset d = AltitudeAtRest(900, noise_std);
    for (int i = 601; i < 900; ++i) {
      d.xi(i, 0) = 20.0 * (i - 600);
      d.xi(i, 1) = d.xi_dot(i, 0) = 20.0;
    }
    const Eigen::VectorXd v = (d.xi * q).cwiseProduct(d.xi).rowwise().sum();
    // This V peaks as the descent starts and falls to under a sixteenth of
    // that: a recovery, read on V alone.
    EXPECT_LT(v.tail(30).minCoeff(), v.maxCoeff() / 16);
    const Verification verification = Verify(d, q, 0.01);
    EXPECT_EQ(verification.verdict, Verdict::kNotCertified) << verification.reason;
    EXPECT_EQ(verification.growth.axis, "altitude");
    EXPECT_TRUE(verification.growth.decisive);
  }
}

// The same loss begun early: at 300 s of 900 the first half of the log already
// holds a third of it (the envelope grows 3 ×, not 10 ×), but before the
// descent the error sat in its noise. Read against what came before the
// excursion, it is decisive.
TEST(Verify, ALossBegunBeforeTheLogsMidpointIsNotCertified) {
  const Eigen::Matrix2d q = Eigen::Vector2d(1e-6, 1e-2).asDiagonal();
  Dataset d = AltitudeAtRest(900, 25 / std::sqrt(12.0));
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 7.0);
  for (int i = 0; i < 900; ++i) {
    const double sink = i > 300 ? 5.0 : 0.0;
    d.xi(i, 0) = sink * (i - 300) + noise(rng);
    d.xi(i, 1) = d.xi_dot(i, 0) = sink;
  }
  const Verification verification = Verify(d, q, 0.01);
  EXPECT_EQ(verification.verdict, Verdict::kNotCertified) << verification.reason;
  EXPECT_TRUE(verification.growth.decisive);
}

// A rise from rest onto a near-steady orbit (a forced sine seen from errors
// alone; its amplitude creeps up by 7 % to the log's end, so the orbit's
// largest V is its last): the error left its noise early, but after the rise
// it no longer grows. No growth that persists, read from rest or not.
TEST(Verify, ARiseOntoASteadyOrbitIsNotDecisiveGrowth) {
  Dataset d = AltitudeAtRest(900, 1.0);
  for (int i = 0; i < 900; ++i) {
    const double amplitude =
        100.0 * std::clamp((i - 100) / 100.0, 0.0, 1.0) + 0.01 * std::max(0, i - 200);
    const double w = 2 * std::acos(-1.0) / 60;  // a 60 s period
    d.xi(i, 0) = amplitude * std::sin(w * i);
    d.xi(i, 1) = d.xi_dot(i, 0) = amplitude * w * std::cos(w * i);
    d.xi_dot(i, 1) = -w * w * d.xi(i, 0);
  }
  const Verification v = Verify(d, Eigen::Vector2d(1.0, 1.0 / (0.1 * 0.1)).asDiagonal(), 0.01);
  EXPECT_FALSE(v.growth.decisive) << v.reason;
  EXPECT_NE(v.verdict, Verdict::kCertified) << v.reason;
}

// An undamped loop (ë = −4e) logged as errors at 50 Hz: a setpoint step at 5 s
// sets it oscillating at amplitude 1, a second at 5 + 7π s (e at its crest,
// ė = 0) takes 0.9 off, so the last half of the log oscillates at 0.1, near
// the origin against the peak. Nothing decayed: the free motion fitted to the
// step responses is undamped, and that alone is the evidence.
TEST(Verify, AnUndampedLoopWhoseLastStepShrinksItIsNotCertified) {
  constexpr double kW = 2;
  const double pi = std::acos(-1.0);
  const double t2 = 5 + 7 * pi;
  RawSeries s;
  const Eigen::Index n = 3000;
  s.time = Eigen::VectorXd::LinSpaced(n, 0, 0.02 * static_cast<double>(n - 1));
  s.error.resize(n, 1);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.003);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = s.time[i];
    double e = t >= 5 ? std::cos(kW * (t - 5)) : 0.0;
    if (t >= t2) e -= 0.9 * std::cos(kW * (t - t2));
    s.error(i, 0) = e + noise(rng);
  }
  const Dataset d = MakeDataset(s);
  ASSERT_EQ(d.jumps, 2u);
  const Verification v = Verify(d, Eigen::Vector2d(kW * kW, 1.0).asDiagonal(), 0.05);
  EXPECT_EQ(v.verdict, Verdict::kNotCertified) << v.reason;
  EXPECT_NE(v.reason.find("step responses is undamped"), std::string::npos) << v.reason;
}

// A cruise on one 25 ft level that steps to the next and stays: from an exact
// zero that is "infinite" growth, but the error never leaves its quanta.
TEST(Verify, OneQuantumStepIsNoGrowth) {
  Dataset d = AltitudeAtRest(400, 0.0);  // 0: the grid was not detected
  d.xi.col(0).tail(50).setConstant(25.0);
  const Verification v = Verify(d, Eigen::Matrix2d::Identity(), 0.01);
  EXPECT_NE(v.verdict, Verdict::kNotCertified) << v.reason;
}

TEST(Verify, NoiseFloorOnlyIsInconclusive) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  Dataset d;
  d.axes = {"x"};
  const int n = 2000;
  d.time.resize(n);
  d.xi.resize(n, 2);
  d.xi_dot.resize(n, 2);
  for (int i = 0; i < n; ++i) {
    d.time[i] = 0.01 * i;
    for (int j = 0; j < 2; ++j) {
      d.xi(i, j) = 0.01 * noise(rng);
      d.xi_dot(i, j) = 0.1 * noise(rng);
    }
  }
  d.segments = {{0, n}};
  d.noise_std = Eigen::VectorXd::Constant(1, 0.01);
  const Verification v = Verify(d, Eigen::MatrixXd::Identity(2, 2), 0.1);
  EXPECT_EQ(v.verdict, Verdict::kInconclusive) << v.reason;
  EXPECT_NE(v.reason.find("noise floor"), std::string::npos);
}

// The claimed level may sit above the scan's (raised until the evidence
// outside supports the certifying bound, docs/verdict.md): whatever level is
// claimed, the counts reported outside it must be those of a plain recount,
// and a raised level must keep every excited axis's bound within
// max_bound_ratio. Checked on every labelled case at its learned certificate.
TEST(Verify, CountsOutsideTheClaimedLevelMatchARecount) {
  const VerifyOptions options;
  for (const LabelledCase& c : testing::WholeSuite()) {
    CertifyOptions certify_options;
    certify_options.cross_check = false;
    const Dataset data = MakeDataset(Simulate(c.spec));
    const CertifyResult r = Certify(data, certify_options);
    const Verification& v = r.verification;
    // The verifier evaluates the symmetric part of Q (its last bit may differ).
    const Eigen::MatrixXd q = 0.5 * (r.q + r.q.transpose());
    const Eigen::MatrixXd vc = EvaluateCertificate(data, q, r.lambda, r.input.gain);
    const double clean_level =
        std::pow(options.clean_sigmas / options.floor_sigmas, 2) * v.noise_level;
    Eigen::Index outside = 0, violations = 0, clean = 0;
    double effective = 0, effective_violations = 0;
    for (Eigen::Index i = 0; i < vc.rows(); ++i) {
      if (!(vc(i, 0) > v.level)) continue;
      const double w = vc(i, 0) >= clean_level ? 1.0 : 1.0 / v.correlation_samples;
      ++outside;
      effective += w;
      clean += vc(i, 0) >= clean_level;
      if (DecreaseThreshold(vc(i, 0), vc(i, 2), r.lambda) > v.level) {
        ++violations;
        effective_violations += w;
      }
    }
    EXPECT_EQ(v.samples_outside, outside) << c.spec.name;
    EXPECT_EQ(v.violations, violations) << c.spec.name;
    EXPECT_EQ(v.clean_samples, clean) << c.spec.name;
    EXPECT_NEAR(v.effective_samples, effective, 1e-6 * std::max(1.0, effective)) << c.spec.name;
    EXPECT_NEAR(v.effective_violations, effective_violations, 1e-6 * std::max(1.0, effective))
        << c.spec.name;
    if (r.verdict == Verdict::kCertified) {
      EXPECT_LE(v.violation_rate_upper, options.max_violation_bound) << c.spec.name;
      for (const AxisEvidence& axis : v.axes) EXPECT_LE(axis.bound_ratio, options.max_bound_ratio);
    }
  }
}

TEST(Verify, RejectsBadQ) {
  const Dataset data = DampedOscillator(1.0, 0.5, 0.01, 100);
  EXPECT_THROW((void)Verify(data, Eigen::MatrixXd::Identity(3, 3), 0.1), InputError);
  Eigen::Matrix2d indefinite;
  indefinite << 1, 0, 0, -1;
  try {
    (void)Verify(data, indefinite, 0.1);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("positive definite"), std::string::npos);
  }
  EXPECT_THROW((void)Verify(data, Eigen::MatrixXd::Identity(2, 2), -1.0), InputError);
}

TEST(Statistics, ClopperPearsonKnownValues) {
  // No failures in n trials: 1 − α^{1/n}.
  EXPECT_NEAR(ClopperPearsonUpper(0, 10, 0.95), 1 - std::pow(0.05, 0.1), 1e-9);
  // 1 of 10 at 95 % one-sided: Beta(0.95; 2, 9) quantile = 0.39416.
  EXPECT_NEAR(ClopperPearsonUpper(1, 10, 0.95), 0.39416, 1e-4);
  EXPECT_EQ(ClopperPearsonUpper(0, 0, 0.95), 1.0);
  EXPECT_EQ(ClopperPearsonUpper(5, 5, 0.95), 1.0);
  // The long logs' regime: exact at k = 0 for n = 10⁶ ...
  EXPECT_NEAR(ClopperPearsonUpper(0, 1000000, 0.95), 1 - std::pow(0.05, 1e-6), 1e-12);
  // ... and P(X ≤ k; n, p_u) = α checked by an independent log-space sum.
  for (const auto& [k, n] : {std::pair<long, long>{50, 1000}, {700, 20000}}) {
    const double p = ClopperPearsonUpper(k, n, 0.95);
    double cdf = 0;
    for (long i = 0; i <= k; ++i) {
      cdf += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) +
                      static_cast<double>(i) * std::log(p) +
                      static_cast<double>(n - i) * std::log1p(-p));
    }
    EXPECT_NEAR(cdf, 0.05, 1e-9) << k << " of " << n;
  }
}

// The verdict's test of the bound (one CDF) agrees with the bound itself
// (the quantile) everywhere except within rounding of the limit.
TEST(Statistics, ClopperPearsonAtMostAgreesWithTheBound) {
  int agreements = 0;
  for (long trials : {0L, 1L, 5L, 11L, 12L, 40L, 200L, 5000L}) {
    for (long failures = 0; failures <= std::min(trials, 60L); failures += 1 + failures / 4) {
      for (double limit : {0.01, 0.1, 0.25, 0.5, 0.99}) {
        const double bound = ClopperPearsonUpper(failures, trials, 0.95);
        if (std::abs(bound - limit) < 1e-9) continue;
        EXPECT_EQ(ClopperPearsonUpperAtMost(failures, trials, 0.95, limit), bound <= limit)
            << failures << " of " << trials << ", limit " << limit << ", bound " << bound;
        ++agreements;
      }
    }
  }
  EXPECT_GT(agreements, 200);
  // 0 of 11 passes a 25 % limit (23.8 %), 0 of 10 does not (25.9 %).
  EXPECT_TRUE(ClopperPearsonUpperAtMost(0, 11, 0.95, 0.25));
  EXPECT_FALSE(ClopperPearsonUpperAtMost(0, 10, 0.95, 0.25));
}

TEST(Statistics, SortedDescendingMatchesAComparisonSort) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  for (std::size_t n : {0, 1, 5, 4095, 4096, 100000}) {
    std::vector<double> x(n);
    for (double& v : x) v = std::ldexp(normal(rng), static_cast<int>(rng() % 80) - 40);
    if (n > 10) {  // ties, signed zeros, subnormals, extremes
      x[0] = x[1] = x[2];
      x[3] = 0.0;
      x[4] = -0.0;
      x[5] = 4.9e-324;
      x[6] = -1e308;
      x[7] = 1e308;
    }
    std::vector<double> want = x;
    std::sort(want.begin(), want.end(), [](double a, double b) {
      return a > b || (a == b && !std::signbit(a) && std::signbit(b));  // +0 before −0
    });
    const std::vector<double> got = SortedDescending(x.data(), x.size());
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(std::signbit(got[i]), std::signbit(want[i])) << "n = " << n << ", i = " << i;
      ASSERT_EQ(got[i], want[i]) << "n = " << n << ", i = " << i;
    }
  }
}

TEST(Statistics, QuantileInterpolates) {
  std::vector<double> v = {4, 1, 3, 2, 5};
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 3.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.125), 1.5);
}

}  // namespace
}  // namespace lyapcert
