// lyapcert — SHA-256 (FIPS 180-4), streamed; used to hash input files.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace lyapcert::data {

/// Incremental SHA-256: Update() any number of times, then HexDigest() once.
class Sha256 {
 public:
  Sha256();
  void Update(const void* data, std::size_t size);
  /// Finishes the hash and returns 64 lower-case hex digits.
  std::string HexDigest();

 private:
  void Compress(const unsigned char* block);

  std::array<std::uint32_t, 8> state_;
  std::array<unsigned char, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t total_bytes_ = 0;
  bool finished_ = false;
};

}  // namespace lyapcert::data
