// Ed25519 signatures of a certificate's digest (docs/certificate.md,
// "Signatures"), through OpenSSL's EVP interface: who issued a certificate,
// which the digest alone cannot say (anyone can recompute a SHA-256).
#include <openssl/bio.h>
#include <openssl/evp.h>
#include <openssl/pem.h>

#include <array>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lyapcert/certificate.h"
#include "lyapcert/error.h"

namespace lyapcert {
namespace {

using nlohmann::json;

// What is signed: the digest's value under a fixed context string, so a
// signature made for anything else never verifies as a certificate's.
std::string Message(const std::string& digest_value) {
  return "lyapcert certificate digest sha256:" + digest_value;
}

struct KeyFree {
  void operator()(EVP_PKEY* key) const { EVP_PKEY_free(key); }
};
using Key = std::unique_ptr<EVP_PKEY, KeyFree>;
struct ContextFree {
  void operator()(EVP_MD_CTX* context) const { EVP_MD_CTX_free(context); }
};

std::string Hex(const unsigned char* bytes, std::size_t size) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < size; ++i) {
    out.push_back(kDigits[bytes[i] >> 4]);
    out.push_back(kDigits[bytes[i] & 15]);
  }
  return out;
}

bool Unhex(const std::string& hex, std::vector<unsigned char>* bytes) {
  if (hex.size() % 2 != 0) return false;
  bytes->clear();
  for (std::size_t i = 0; i < hex.size(); i += 2) {
    unsigned value = 0;
    if (std::sscanf(hex.c_str() + i, "%2x", &value) != 1) return false;
    bytes->push_back(static_cast<unsigned char>(value));
  }
  return true;
}

// A PEM key of `path`: private (`secret`) or public, Ed25519 only.
Key ReadKey(const std::string& path, bool secret) {
  std::unique_ptr<BIO, decltype(&BIO_free)> bio(BIO_new_file(path.c_str(), "r"), &BIO_free);
  if (!bio) throw InputError(path, 0, "", "cannot open the key file");
  Key key(secret ? PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr)
                 : PEM_read_bio_PUBKEY(bio.get(), nullptr, nullptr, nullptr));
  if (!key) {
    throw InputError(path, 0, "",
                     std::string("not a PEM ") + (secret ? "private" : "public") +
                         " key (make one with: openssl genpkey -algorithm ed25519" +
                         (secret ? "" : ", then openssl pkey -pubout") + ")");
  }
  if (EVP_PKEY_id(key.get()) != EVP_PKEY_ED25519) {
    throw InputError(path, 0, "", "not an Ed25519 key (the only kind lyapcert signs with)");
  }
  return key;
}

std::string PublicKeyHex(EVP_PKEY* key) {
  std::array<unsigned char, 32> raw{};
  std::size_t size = raw.size();
  if (EVP_PKEY_get_raw_public_key(key, raw.data(), &size) != 1) return "";
  return Hex(raw.data(), size);
}

json Parse(const std::string& document, const std::string& source) {
  try {
    return json::parse(document);
  } catch (const json::exception&) {
    throw InputError(source, 0, "", "not a JSON certificate");
  }
}

std::string DigestValue(const json& doc, const std::string& source) {
  const auto digest = doc.find("digest");
  if (digest == doc.end() || !digest->is_object() || !digest->contains("value") ||
      !(*digest)["value"].is_string()) {
    throw InputError(source, 0, "digest", "missing: there is nothing to sign or check");
  }
  return (*digest)["value"].get<std::string>();
}

}  // namespace

void CheckSigningKey(const std::string& key_pem) { (void)ReadKey(key_pem, true); }

std::string SignCertificate(const std::string& certificate_json, const std::string& key_pem) {
  json doc = Parse(certificate_json, "<certificate>");
  const std::string message = Message(DigestValue(doc, "<certificate>"));
  const Key key = ReadKey(key_pem, true);
  std::unique_ptr<EVP_MD_CTX, ContextFree> context(EVP_MD_CTX_new());
  std::array<unsigned char, 64> signature{};
  std::size_t size = signature.size();
  if (!context || EVP_DigestSignInit(context.get(), nullptr, nullptr, nullptr, key.get()) != 1 ||
      EVP_DigestSign(context.get(), signature.data(), &size,
                     reinterpret_cast<const unsigned char*>(message.data()), message.size()) != 1) {
    throw InputError(key_pem, 0, "", "OpenSSL could not sign with this key");
  }
  doc["signature"] = {{"algorithm", "ed25519"},
                      {"public_key", PublicKeyHex(key.get())},
                      {"signs", "lyapcert certificate digest sha256:<digest.value>"},
                      {"value", Hex(signature.data(), size)}};
  return doc.dump(2) + "\n";
}

std::string CheckCertificateSignature(const std::string& certificate_json,
                                      const std::string& source,
                                      const std::string& public_key_pem) {
  const json doc = Parse(certificate_json, source);
  const auto bad = [&](const std::string& why) { throw InputError(source, 0, "signature", why); };
  const auto it = doc.find("signature");
  if (it == doc.end()) bad("missing: this certificate is not signed");
  const json& s = *it;
  if (!s.is_object() || s.value("algorithm", "") != "ed25519" || !s.contains("value") ||
      !s["value"].is_string() || !s.contains("public_key") || !s["public_key"].is_string()) {
    bad("malformed: expected {\"algorithm\": \"ed25519\", \"public_key\": ..., \"value\": ...}");
  }
  const Key key = ReadKey(public_key_pem, false);
  const std::string expected_key = PublicKeyHex(key.get());
  if (s["public_key"].get<std::string>() != expected_key) {
    bad("made with another key than " + public_key_pem + " (its public key " +
        s["public_key"].get<std::string>().substr(0, 16) + "..., this one " +
        expected_key.substr(0, 16) + "...)");
  }
  std::vector<unsigned char> signature;
  if (!Unhex(s["value"].get<std::string>(), &signature) || signature.size() != 64) {
    bad("malformed: the value is not 64 bytes of hex");
  }
  const std::string message = Message(DigestValue(doc, source));
  std::unique_ptr<EVP_MD_CTX, ContextFree> context(EVP_MD_CTX_new());
  const bool valid =
      context && EVP_DigestVerifyInit(context.get(), nullptr, nullptr, nullptr, key.get()) == 1 &&
      EVP_DigestVerify(context.get(), signature.data(), signature.size(),
                       reinterpret_cast<const unsigned char*>(message.data()), message.size()) == 1;
  if (!valid) bad("does not match the certificate's digest: altered after it was signed");
  return "ed25519, key " + expected_key.substr(0, 16) + "...";
}

}  // namespace lyapcert
