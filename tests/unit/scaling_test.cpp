// Learning coordinates (DESIGN.md trap 3): known scales, the identity
// c̃(Q̃) = c(Q)/rate_scale, and independence from the units and time unit.
#include "lyapcert/scaling.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <string>

#include "learn/neural/scaled_rows.h"
#include "lyapcert/error.h"
#include "lyapcert/input_model.h"
#include "lyapcert/learn.h"

namespace lyapcert {
namespace {

constexpr double kRelative = 1e-12;  // a few hundred ε: sums over a few hundred samples

// A two-axis log with very different units per component, deterministic.
Dataset TwoAxisLog(int samples) {
  Dataset data;
  data.source = "two axes";
  data.axes = {"altitude", "pitch"};
  data.time.resize(samples);
  data.xi.resize(samples, 4);
  data.xi_dot.resize(samples, 4);
  for (int i = 0; i < samples; ++i) {
    const double t = 0.05 * i;
    data.time(i) = t;
    const double decay = std::exp(-0.3 * t);
    // altitude error in feet (hundreds), pitch error in radians (hundredths)
    const double e1 = 300 * decay * std::cos(1.1 * t), e2 = 0.02 * decay * std::sin(2.5 * t);
    const double r1 = 300 * decay * (-0.3 * std::cos(1.1 * t) - 1.1 * std::sin(1.1 * t));
    const double r2 = 0.02 * decay * (-0.3 * std::sin(2.5 * t) + 2.5 * std::cos(2.5 * t));
    data.xi.row(i) << e1, e2, r1, r2;
    // ë arbitrary but smooth: the identities below hold for any ξ̇.
    data.xi_dot.row(i) << r1, r2, -1.21 * e1 - 0.6 * r1, -6.25 * e2 - 0.6 * r2;
  }
  return data;
}

Eigen::VectorXd C(const Eigen::MatrixXd& xi, const Eigen::MatrixXd& xi_dot,
                  const Eigen::MatrixXd& q, double lambda) {
  const Eigen::MatrixXd w = 2 * xi_dot + lambda * xi;
  return ((xi * q).array() * w.array()).rowwise().sum();
}

TEST(Scale, UsesTheRmsOfEachComponentAndTheMeanRateRatio) {
  Dataset data;
  data.source = "tiny";
  data.axes = {"a"};
  data.time = Eigen::Vector2d(0, 1);
  data.xi = (Eigen::MatrixXd(2, 2) << 3, 1, -4, 7).finished();
  data.xi_dot = (Eigen::MatrixXd(2, 2) << 1, 2, 7, -2).finished();
  const ScaledData s = Scale(data);
  const double rms_e = std::sqrt((9.0 + 16.0) / 2), rms_rate = std::sqrt((1.0 + 49.0) / 2);
  EXPECT_NEAR(s.scale(0), rms_e, kRelative * rms_e);
  EXPECT_NEAR(s.scale(1), rms_rate, kRelative * rms_rate);
  EXPECT_NEAR(s.rate_scale, rms_rate / rms_e, kRelative);
  // Each scaled position component has unit RMS.
  EXPECT_NEAR(s.xi.col(0).squaredNorm() / 2, 1.0, kRelative);
  EXPECT_NEAR(s.xi.col(1).squaredNorm() / 2, 1.0, kRelative);
  EXPECT_NEAR(s.xi_dot(1, 1), -2 / rms_rate / s.rate_scale, kRelative);
}

TEST(Scale, RateScaleIsTheMeanOverAxes) {
  const Dataset data = TwoAxisLog(400);
  const ScaledData s = Scale(data);
  auto rms = [&](int j) { return std::sqrt(data.xi.col(j).squaredNorm() / data.xi.rows()); };
  EXPECT_NEAR(s.rate_scale, 0.5 * (rms(2) / rms(0) + rms(3) / rms(1)), kRelative * s.rate_scale);
}

TEST(Scale, AConstantZeroComponentKeepsUnitScale) {
  Dataset data;
  data.source = "still";
  data.axes = {"a"};
  data.time = Eigen::Vector3d(0, 1, 2);
  data.xi = Eigen::MatrixXd::Zero(3, 2);
  data.xi_dot = Eigen::MatrixXd::Zero(3, 2);
  const ScaledData s = Scale(data);
  EXPECT_EQ(s.scale, Eigen::Vector2d(1, 1));
  EXPECT_EQ(s.rate_scale, 1.0);
  EXPECT_TRUE(s.xi.isZero(0));
}

TEST(Scale, ScaledMarginIsThePhysicalMarginOverTheRateScale) {
  const Dataset data = TwoAxisLog(500);
  const ScaledData s = Scale(data);
  const Eigen::Matrix4d a = (Eigen::Matrix4d() << 2, 0.3, -0.1, 0.2, 0.3, 1, 0.4, 0, -0.1, 0.4, 1.5,
                             0.1, 0.2, 0, 0.1, 0.7)
                                .finished();
  const Eigen::MatrixXd q_scaled = a * a.transpose();
  const double lambda = 0.2;  // 1/s
  const Eigen::VectorXd c_scaled = C(s.xi, s.xi_dot, q_scaled, lambda / s.rate_scale);
  const Eigen::VectorXd c = C(data.xi, data.xi_dot, ToPhysical(s, q_scaled), lambda);
  for (Eigen::Index i = 0; i < c.size(); ++i) {
    EXPECT_NEAR(c_scaled(i), c(i) / s.rate_scale,
                kRelative * (std::abs(c_scaled(i)) + c_scaled.cwiseAbs().maxCoeff() * 1e-3))
        << "sample " << i;
  }
  // ToScaled inverts ToPhysical.
  const Eigen::MatrixXd back = ToScaled(s, ToPhysical(s, q_scaled));
  EXPECT_LE((back - q_scaled).norm(), kRelative * q_scaled.norm());
}

TEST(Scale, DoesNotDependOnUnitsOrTheTimeUnit) {
  const Dataset data = TwoAxisLog(500);
  // The same log with lengths ×1000 (m → mm) and time stamps ×60:
  // e' = 1000e, ė' = 1000ė/60, ë' = 1000ë/3600.
  Dataset other = data;
  constexpr double kUnit = 1000, kTime = 60;
  other.time *= kTime;
  other.xi.leftCols(2) *= kUnit;
  other.xi.rightCols(2) *= kUnit / kTime;
  other.xi_dot.leftCols(2) *= kUnit / kTime;
  other.xi_dot.rightCols(2) *= kUnit / (kTime * kTime);
  const ScaledData s = Scale(data), t = Scale(other);
  EXPECT_NEAR(t.rate_scale, s.rate_scale / kTime, kRelative * t.rate_scale);
  EXPECT_LE((t.xi - s.xi).norm(), kRelative * s.xi.norm());
  EXPECT_LE((t.xi_dot - s.xi_dot).norm(), kRelative * s.xi_dot.norm());

  // One Q̃ therefore has margins of the same sign in both unit systems
  // (λ in 1/s becomes λ/60 in 1/min).
  const Eigen::Matrix4d q_scaled =
      (Eigen::Matrix4d() << 1.2, 0.1, 0.3, 0, 0.1, 0.9, 0, 0.2, 0.3, 0, 1.1, 0.1, 0, 0.2, 0.1, 0.8)
          .finished();
  const double lambda = 0.1;
  const Eigen::VectorXd c = C(data.xi, data.xi_dot, ToPhysical(s, q_scaled), lambda);
  const Eigen::VectorXd c_other =
      C(other.xi, other.xi_dot, ToPhysical(t, q_scaled), lambda / kTime);
  const double tiny = 1e-9 * c.cwiseAbs().maxCoeff();
  int compared = 0;
  for (Eigen::Index i = 0; i < c.size(); ++i) {
    if (std::abs(c(i)) <= tiny) continue;
    EXPECT_EQ(c(i) > 0, c_other(i) > 0) << "sample " << i;
    ++compared;
  }
  EXPECT_GT(compared, 450);
  EXPECT_GT((c.array() > 0).count(), 0);  // both signs occur: the check means something
  EXPECT_GT((c.array() < 0).count(), 0);
}

void ExpectScaleRejects(const Dataset& data, const std::string& message) {
  try {
    (void)Scale(data);
    ADD_FAILURE() << "expected InputError: " << message;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), data.source);
  }
}

TEST(Scale, RejectsEmptyMisshapenOrNonFiniteData) {
  Dataset data;
  data.source = "log.csv";
  data.xi.resize(0, 2);
  data.xi_dot.resize(0, 2);
  ExpectScaleRejects(data, "cannot scale an empty dataset (0 samples, n = 2)");
  data.xi = Eigen::MatrixXd::Ones(3, 3);
  data.xi_dot = Eigen::MatrixXd::Ones(3, 3);
  ExpectScaleRejects(data, "xi is 3 x 3 and xi_dot 3 x 3: they must be N x n with n = 2 x axes");
  data.xi = Eigen::MatrixXd::Ones(3, 2);
  data.xi_dot = Eigen::MatrixXd::Ones(2, 2);
  ExpectScaleRejects(data, "xi is 3 x 2 and xi_dot 2 x 2");
  data.xi_dot = Eigen::MatrixXd::Ones(3, 2);
  data.xi_dot(1, 1) = std::numeric_limits<double>::quiet_NaN();
  ExpectScaleRejects(data, "xi or xi_dot holds NaN or Inf: cannot scale");
}

TEST(ToPhysical, RejectsAQOfTheWrongSize) {
  ScaledData s;
  s.scale = Eigen::VectorXd::Ones(2);
  try {
    (void)ToPhysical(s, Eigen::MatrixXd::Identity(4, 4));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "ToPhysical: Q is 4 x 4, the scaling is for n = 2");
  }
}

// Certify's learning coordinates of ξ̇ − Bw (no copy of the dataset) are
// Scale of the compensated copy, bit for bit: on every sample (more than one
// block of rows) and on the stride the neural loss reads.
TEST(ScaleRows, EqualsScaleOfTheDataWithoutTheInput) {
  constexpr int kSamples = 10000;
  Dataset data = TwoAxisLog(kSamples);
  data.input.resize(kSamples, 3);
  for (int i = 0; i < kSamples; ++i)
    data.input.row(i) << std::sin(0.01 * i), 40 * std::cos(0.03 * i), 0.5;
  Eigen::MatrixXd gain = Eigen::MatrixXd::Zero(4, 3);
  gain.bottomRows(2) << 0.7, -1.3, 0.2, 2.1, 0.4, -0.6;
  const ScaledData full = Scale(WithoutInput(data, gain));
  const auto same = [](const ScaledData& a, const ScaledData& b) {
    return a.rate_scale == b.rate_scale && (a.scale.array() == b.scale.array()).all() &&
           a.xi.rows() == b.xi.rows() && (a.xi.array() == b.xi.array()).all() &&
           (a.xi_dot.array() == b.xi_dot.array()).all();
  };
  EXPECT_TRUE(same(internal::ScaleRows(data, gain, kSamples), full));
  EXPECT_TRUE(same(internal::ScaleRows(data, gain, 777), LossSamples(full, 777)));
  EXPECT_TRUE(same(internal::ScaleRows(data, {}, kSamples), Scale(data)));
}

}  // namespace
}  // namespace lyapcert
