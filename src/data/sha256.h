// lyapcert — SHA-256 (FIPS 180-4), streamed; used to hash input files. A thin
// wrapper over OpenSSL's libcrypto (EVP interface: SHA-NI / AVX2 code paths).
#pragma once

#include <cstddef>
#include <memory>
#include <string>

struct evp_md_ctx_st;  // OpenSSL's EVP_MD_CTX, kept out of this header

namespace lyapcert::data {

/// Incremental SHA-256: Update() any number of times, then HexDigest() once.
class Sha256 {
 public:
  Sha256();
  void Update(const void* data, std::size_t size);
  /// Finishes the hash and returns 64 lower-case hex digits.
  std::string HexDigest();

 private:
  struct Free {
    void operator()(evp_md_ctx_st* context) const;
  };
  std::unique_ptr<evp_md_ctx_st, Free> context_;
  bool finished_ = false;
};

}  // namespace lyapcert::data
