// The certificate file's defences: the digest, and verification with the
// verifier's thresholds (docs/certificate.md).
#include "lyapcert/certificate.h"

#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/pem.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "certify/digest.h"
#include "lyapcert/certify.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"
#include "lyapcert/reverify.h"
#include "support/temp_dir.h"

namespace lyapcert {
namespace {

using nlohmann::json;

const std::string kSuite = std::string(LYAPCERT_TEST_DATA_DIR) + "/suite/";

// The certificate `lyapcert certify LOG --reference x_ref[,y_ref] --state
// x[,y]` issues for a suite log, as the CLI writes it.
json Issued(const std::string& log) {
  ColumnSpec columns;
  columns.reference = {"x_ref"};
  columns.state = {"x"};
  if (log == "stable_2axis") {
    columns.reference.push_back("y_ref");
    columns.state.push_back("y");
  }
  const LoadOptions load;
  const Dataset data = LoadCsv(kSuite + log + ".csv", columns, load);
  const CertifyOptions options;
  return json::parse(CertificateJson(Certify(data, options), data, options, &columns, &load));
}

void WriteJson(const std::string& path, const json& doc) { std::ofstream(path) << doc.dump(2); }

std::string ErrorOf(const std::string& path) {
  try {
    (void)ReadCertificate(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Anyone can re-stamp the digest after an edit (it is not a signature): the
// verifier's thresholds must still decide.
TEST(Certificate, RelaxedThresholdsWithAValidDigestStillFail) {
  testing::TempDir dir("certificate_test");
  json doc = Issued("unstable_1axis");
  doc["options"]["verify"]["max_bound_ratio"] = 1e9;
  doc["options"]["verify"]["violation_budget"] = 0.99;
  doc["options"]["verify"]["min_signal_to_noise"] = 0.0;
  doc["options"]["verify"]["growth_factor"] = 1e9;
  doc["options"]["verify"]["max_violation_bound"] = 1.0;
  doc["verdict"] = "certified";
  certify::StampDigest(doc);
  WriteJson(dir.File("relaxed.json"), doc);
  const StoredCertificate cert = ReadCertificate(dir.File("relaxed.json"));
  EXPECT_EQ(cert.verify.max_bound_ratio, 1e9);
  const Dataset data = LoadCsv(kSuite + "unstable_1axis.csv", cert.columns, cert.load);
  const Reverification r = Reverify(cert, data);
  EXPECT_FALSE(r.holds());
  EXPECT_EQ(r.issued_verdict, Verdict::kCertified);
  EXPECT_EQ(r.thresholds.max_bound_ratio, VerifyOptions{}.max_bound_ratio);
  ASSERT_EQ(r.threshold_differences.size(), 5u);
  EXPECT_EQ(r.threshold_differences[0],
            "violation budget: issued with 0.99, judged with 0.05 (stricter here)");
  // Judged with the relaxed thresholds the level rule passes (the test above
  // is not vacuous); what still refuses it is the rate its large errors show,
  // which no threshold relaxes (HoldToReportedRate).
  const Reverification relaxed = Reverify(cert, data, cert.verify);
  EXPECT_GE(relaxed.verification.lambda_level, cert.lambda);
  EXPECT_FALSE(relaxed.holds());
  EXPECT_NE(relaxed.verification.reason.find("is not shown"), std::string::npos)
      << relaxed.verification.reason;
}

// ParseCertificate (the Python package's from_json) reads what ReadCertificate
// reads, and names its source in messages.
TEST(Certificate, ParsedFromTextAsFromTheFile) {
  testing::TempDir dir("certificate_test");
  const std::string path = dir.File("stable_1axis.json");
  WriteJson(path, Issued("stable_1axis"));
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const StoredCertificate file = ReadCertificate(path);
  const StoredCertificate parsed = ParseCertificate(text.str(), "<text>");
  EXPECT_EQ(parsed.json, file.json);
  EXPECT_EQ(parsed.q, file.q);
  EXPECT_EQ(parsed.lambda, file.lambda);
  EXPECT_EQ(parsed.columns.state, file.columns.state);
  json doc = json::parse(text.str());
  doc["lambda"] = 2 * doc["lambda"].get<double>();
  try {
    (void)ParseCertificate(doc.dump(), "<text>");
    FAIL() << "an altered certificate was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("<text>", 0), 0u) << e.what();
  }
}

TEST(Certificate, DigestNamesEveryAlteredField) {
  testing::TempDir dir("certificate_test");
  json doc = Issued("stable_2axis");
  WriteJson(dir.File("issued.json"), doc);
  ASSERT_EQ(ErrorOf(dir.File("issued.json")), "");
  doc["Q"][0][1] = doc["Q"][0][1].get<double>() * (1 + 1e-12);
  doc["lambda"] = 0.0;
  WriteJson(dir.File("altered.json"), doc);
  EXPECT_EQ(ErrorOf(dir.File("altered.json")),
            dir.File("altered.json") +
                ": certificate altered since it was issued: Q, lambda no longer match their "
                "digest");
}

TEST(Certificate, FieldsNotCoveredMayChange) {
  testing::TempDir dir("certificate_test");
  json doc = Issued("stable_1axis");
  doc["reason"] = "edited";
  doc["run_info"] = json::object();
  WriteJson(dir.File("notes.json"), doc);
  EXPECT_EQ(ErrorOf(dir.File("notes.json")), "");
}

TEST(Certificate, CanonicalContentCoversFutureFieldsWhenPresent) {
  json doc = {{"lambda", 0.5}, {"Q", {{1.0}}}};
  const std::string without = certify::CanonicalContent(doc);
  EXPECT_EQ(without, "/Q\n[[1.0]]\n/lambda\n0.5\n");
  doc["input_model"] = {{"B", {{2.0}}}};
  EXPECT_NE(certify::CanonicalContent(doc).find("/input_model/B\n[[2.0]]\n"), std::string::npos);
  // Re-parsing the dumped document gives the same canonical form.
  EXPECT_EQ(certify::CanonicalContent(json::parse(doc.dump(2))), certify::CanonicalContent(doc));
}

// Integers out of range are refused, not wrapped (4294967298 was read as 2).
TEST(Certificate, IntegersAreRangeChecked) {
  testing::TempDir dir("certificate_test");
  const json issued = Issued("stable_1axis");
  for (const json& dimension : {json(4294967298ULL), json(-2), json(2.0), json(1e30), json(514)}) {
    json doc = issued;
    doc["dimension"] = dimension;
    certify::StampDigest(doc);  // past the digest: the range check must stand on its own
    WriteJson(dir.File("dimension.json"), doc);
    const std::string error = ErrorOf(dir.File("dimension.json"));
    EXPECT_NE(error.find("column 'dimension': "), std::string::npos) << error;
    EXPECT_NE(error.find("[2, 512]"), std::string::npos) << error;
  }
}

// A fresh Ed25519 key pair as PEM files in `dir` (what openssl genpkey and
// openssl pkey -pubout write).
void WriteKeyPair(const testing::TempDir& dir, const std::string& name) {
  EVP_PKEY* key = EVP_PKEY_Q_keygen(nullptr, nullptr, "ED25519");
  ASSERT_NE(key, nullptr);
  FILE* secret = std::fopen(dir.File(name + ".pem").c_str(), "w");
  FILE* pub = std::fopen(dir.File(name + ".pub").c_str(), "w");
  ASSERT_TRUE(secret && pub);
  EXPECT_EQ(PEM_write_PrivateKey(secret, key, nullptr, nullptr, 0, nullptr, nullptr), 1);
  EXPECT_EQ(PEM_write_PUBKEY(pub, key), 1);
  std::fclose(secret);
  std::fclose(pub);
  EVP_PKEY_free(key);
}

std::string SignatureError(const std::string& document, const std::string& key) {
  try {
    (void)CheckCertificateSignature(document, "cert.json", key);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Who issued it: a signature verifies with the issuer's public key only,
// and not once anything it covers (the digest, hence every covered field)
// or the signature itself has changed.
TEST(Certificate, ASignatureNamesItsIssuerAndBreaksWithAnyAlteration) {
  testing::TempDir dir("certificate_test");
  WriteKeyPair(dir, "issuer");
  WriteKeyPair(dir, "other");
  const std::string unsigned_doc = Issued("stable_1axis").dump(2);
  const std::string signed_doc = SignCertificate(unsigned_doc, dir.File("issuer.pem"));
  const std::string signer =
      CheckCertificateSignature(signed_doc, "cert.json", dir.File("issuer.pub"));
  EXPECT_EQ(signer.rfind("ed25519, key ", 0), 0u) << signer;
  // Signing leaves the digest valid: the signature is not a covered field.
  const std::string path = dir.File("signed.json");
  std::ofstream(path) << signed_doc;
  EXPECT_EQ(ErrorOf(path), "");

  EXPECT_NE(SignatureError(unsigned_doc, dir.File("issuer.pub")).find("not signed"),
            std::string::npos);
  EXPECT_NE(SignatureError(signed_doc, dir.File("other.pub")).find("made with another key"),
            std::string::npos);
  json edited = json::parse(signed_doc);
  edited["lambda"] = 10.0;
  certify::StampDigest(edited);  // re-stamped, as anyone could: the signature still breaks
  EXPECT_NE(
      SignatureError(edited.dump(), dir.File("issuer.pub")).find("altered after it was signed"),
      std::string::npos);
  json forged = json::parse(signed_doc);
  std::string value = forged["signature"]["value"];
  value[0] = value[0] == '0' ? '1' : '0';
  forged["signature"]["value"] = value;
  EXPECT_NE(SignatureError(forged.dump(), dir.File("issuer.pub")).find("altered"),
            std::string::npos);
  // Keys of the wrong kind are named.
  EXPECT_THROW(CheckSigningKey(dir.File("issuer.pub")), InputError);
  EXPECT_NE(SignatureError(signed_doc, dir.File("issuer.pem")).find("not a PEM public key"),
            std::string::npos);
}

}  // namespace
}  // namespace lyapcert
