// lyapcert — the certificate file (JSON, schema_version 2).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "lyapcert/certify.h"

namespace lyapcert {

/// 2: the input model (B, G) and the evidence block; version 1 files are read
/// (no input).
inline constexpr int kSchemaVersion = 2;

/// What a certificate file holds that `verify` needs to re-check it.
struct StoredCertificate {
  int schema_version = 0;
  std::string version;
  std::string method;
  Verdict verdict = Verdict::kNotRun;
  double lambda = 0;
  double epsilon = 0;
  double level = 0;
  Eigen::MatrixXd q;
  std::vector<std::string> axes;
  /// The input gain B (n x p) and the names of its inputs; p = 0 without
  /// input (and for version 1 files).
  Eigen::MatrixXd input_gain;
  std::vector<std::string> input_names;
  VerifyOptions verify;
  std::string input_sha256;
  ColumnSpec columns;  ///< as recorded (may be empty)
  LoadOptions load;    ///< as recorded
  std::string json;    ///< the whole document, as read
};

/// The certificate as a JSON document (see docs/certificate.md). Everything
/// but the "run_info" block is a function of the inputs, options and seed.
/// `columns` and `load`, when given, are recorded so that `verify` can read
/// new data the same way.
[[nodiscard]] std::string CertificateJson(const CertifyResult& result, const Dataset& data,
                                          const CertifyOptions& options,
                                          const ColumnSpec* columns = nullptr,
                                          const LoadOptions* load = nullptr);

/// Reads and validates a certificate; throws InputError naming the file and
/// the field (also for another schema_version).
[[nodiscard]] StoredCertificate ReadCertificate(const std::string& path);

/// ReadCertificate on a document in memory (the Python package's
/// Certificate.from_json); `source` stands for the file name in messages.
[[nodiscard]] StoredCertificate ParseCertificate(std::string document, const std::string& source);

/// Signatures (docs/certificate.md, "Signatures"): who issued a
/// certificate, which its digest cannot say. Ed25519 through OpenSSL; keys
/// are PEM files (openssl genpkey -algorithm ed25519; openssl pkey -pubout).
///
/// Throws InputError naming `key_pem` unless it is an Ed25519 private key.
void CheckSigningKey(const std::string& key_pem);
/// The certificate with a "signature" block: the key's public half and its
/// signature of the digest's value. Throws InputError for a bad key or a
/// certificate without a digest.
[[nodiscard]] std::string SignCertificate(const std::string& certificate_json,
                                          const std::string& key_pem);
/// Checks that the certificate (its text; `source` names it in messages) is
/// signed by the key in `public_key_pem` and that the signature matches its
/// digest; returns a short description of the signer ("ed25519, key 1a2b...").
/// Throws InputError (field "signature") when unsigned, signed by another
/// key, or altered after signing. The digest itself is ReadCertificate's.
[[nodiscard]] std::string CheckCertificateSignature(const std::string& certificate_json,
                                                    const std::string& source,
                                                    const std::string& public_key_pem);

/// Writes `content` to `path` atomically (temporary file + rename); throws
/// InputError if the directory is not writable.
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace lyapcert
