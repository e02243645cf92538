// Certify end to end on simulated logs: determinism, options, JSON.
#include "lyapcert/certify.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace lyapcert
