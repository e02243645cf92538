// Certify end to end on simulated logs: determinism, options, JSON.
#include "lyapcert/certify.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "lyapcert/certificate.h"
#include "lyapcert/error.h"
#include "lyapcert/simulate.h"

namespace lyapcert {
namespace {

Dataset DemoData() { return MakeDataset(Simulate(DemoSpec())); }

nlohmann::json WithoutRunInfo(const std::string& text) {
  nlohmann::json doc = nlohmann::json::parse(text);
  doc.erase("run_info");
  return doc;
}

TEST(Certify, DemoLogIsCertifiedWithAConstantWellConditionedQ) {
  const Dataset data = DemoData();
  const CertifyResult r = Certify(data);
  EXPECT_EQ(r.verdict, Verdict::kCertified) << r.FullReport();
  ASSERT_EQ(r.q.rows(), 2);
  EXPECT_LT((r.q - r.q.transpose()).norm(), 1e-12 * r.q.norm());
  EXPECT_LT((r.l * r.l.transpose() - r.q).norm(), 1e-9 * r.q.norm());
  EXPECT_GT(r.verification.lambda_max, 0);
  EXPECT_NEAR(r.lambda, 0.5 * r.verification.lambda_max, 1e-3 * r.verification.lambda_max);
  EXPECT_LE(r.verification.condition_scaled, 100 * (1 + 1e-9));
}

TEST(Certify, SameSeedSameCertificateWhateverTheThreadCount) {
  const Dataset data = DemoData();
  CertifyOptions one;
  one.threads = 1;
  CertifyOptions four = one;
  four.threads = 4;
  const std::string a = CertificateJson(Certify(data, one), data, one);
  const std::string b = CertificateJson(Certify(data, four), data, four);
  nlohmann::json ja = WithoutRunInfo(a);
  nlohmann::json jb = WithoutRunInfo(b);
  ja["options"].erase("threads");
  jb["options"].erase("threads");
  EXPECT_EQ(ja, jb);
}

TEST(Certify, GivenLambdaIsTheStatedRate) {
  const Dataset data = DemoData();
  CertifyOptions o;
  o.lambda = 0.2;
  const CertifyResult r = Certify(data, o);
  EXPECT_EQ(r.lambda, 0.2);
  EXPECT_EQ(r.verification.lambda, 0.2);
}

TEST(Certify, BadOptionsNameTheField) {
  const Dataset data = DemoData();
  CertifyOptions o;
  o.neural.epochs = 0;
  try {
    (void)Certify(data, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("epochs"), std::string::npos) << e.what();
  }
  CertifyOptions neg;
  neg.lambda = -1;
  EXPECT_THROW((void)Certify(data, neg), InputError);
}

TEST(Certify, PaperMethodIsVerifiedByTheSameVerifier) {
  const Dataset data = DemoData();
  CertifyOptions o;
  o.method = Method::kPaper;
  o.paper.max_restarts = 5;
  const CertifyResult r = Certify(data, o);
  EXPECT_EQ(r.method, Method::kPaper);
  EXPECT_NE(r.verdict, Verdict::kNotRun);
  EXPECT_FALSE(r.notes.empty());
}

TEST(Certify, CrossCheckBoundsTheLearnersLossByItsExactOptimum) {
  const Dataset data = DemoData();
  CertifyOptions o;
  o.neural.epochs = 60;  // stopped early on purpose: the optimum must still bound it
  const CertifyResult r = Certify(data, o);
  ASSERT_EQ(r.convex.hinge_status, ConvexStatus::kOptimal) << r.FullReport();
  EXPECT_GT(r.convex.hinge_optimum, 0);
  // No Q̃ in the learner's set beats the optimum (solver tolerance 1e-7 relative).
  EXPECT_GE(r.convex.hinge_learned, r.convex.hinge_optimum * (1 - 1e-6));
  double lowest = 1e300;
  for (const TrainingRun& run : r.learning.runs) {
    for (double loss : run.loss) lowest = std::min(lowest, loss);
  }
  EXPECT_EQ(r.convex.hinge_learned, lowest);
  // The paper and convex methods optimise other programmes: no comparison.
  CertifyOptions c;
  c.method = Method::kConvex;
  EXPECT_EQ(Certify(data, c).convex.hinge_status, ConvexStatus::kNotRun);
}

}  // namespace
}  // namespace lyapcert
