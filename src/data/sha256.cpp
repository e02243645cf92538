#include "data/sha256.h"

#include <openssl/evp.h>

#include <cstdio>
#include <cstdlib>
#include <memory>

#include "lyapcert/dataset.h"
#include "lyapcert/error.h"

namespace lyapcert {
namespace data {

void Sha256::Free::operator()(evp_md_ctx_st* context) const { EVP_MD_CTX_free(context); }

Sha256::Sha256() : context_(EVP_MD_CTX_new()) {
  // Failure here means no memory or a broken libcrypto: an internal error.
  if (!context_ || EVP_DigestInit_ex(context_.get(), EVP_sha256(), nullptr) != 1) std::abort();
}

void Sha256::Update(const void* data, std::size_t size) {
  if (finished_) std::abort();  // internal misuse
  if (size > 0 && EVP_DigestUpdate(context_.get(), data, size) != 1) std::abort();
}

std::string Sha256::HexDigest() {
  if (finished_) std::abort();
  finished_ = true;
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_DigestFinal_ex(context_.get(), digest, &length) != 1 || length != 32) std::abort();
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    hex.push_back(kHex[digest[i] >> 4]);
    hex.push_back(kHex[digest[i] & 0xf]);
  }
  return hex;
}

}  // namespace data

std::string Sha256File(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"),
                                                       &std::fclose);
  if (!file) throw InputError(path, 0, "", "cannot open file");
  data::Sha256 hash;
  constexpr std::size_t kBlock = 1 << 16;
  std::unique_ptr<char[]> block(new char[kBlock]);
  std::size_t got = 0;
  while ((got = std::fread(block.get(), 1, kBlock, file.get())) > 0) hash.Update(block.get(), got);
  if (std::ferror(file.get())) throw InputError(path, 0, "", "read error");
  return hash.HexDigest();
}

}  // namespace lyapcert
