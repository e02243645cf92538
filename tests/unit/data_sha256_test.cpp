// SHA-256 against the FIPS 180-2 test vectors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "data/sha256.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"

namespace lyapcert {
namespace {

std::string Hash(const std::string& text) {
  data::Sha256 hash;
  hash.Update(text.data(), text.size());
  return hash.HexDigest();
}

std::string WriteFile(const std::string& name, const std::string& bytes) {
  const auto path = std::filesystem::path(::testing::TempDir()) / name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path.string();
}

TEST(Sha256, Fips180EmptyString) {
  EXPECT_EQ(Hash(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256, Fips180Abc) {
  EXPECT_EQ(Hash("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256, Fips180TwoBlockMessage) {
  EXPECT_EQ(Hash("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, Fips180MillionA) {
  EXPECT_EQ(Hash(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, PiecewiseUpdatesEqualOneShot) {
  std::string text;
  for (int i = 0; i < 1000; ++i) text += std::to_string(i * 7919) + ",";
  for (std::size_t piece : {1u, 3u, 55u, 56u, 63u, 64u, 65u, 1000u}) {
    data::Sha256 hash;
    for (std::size_t at = 0; at < text.size(); at += piece) {
      hash.Update(text.data() + at, std::min(piece, text.size() - at));
    }
    EXPECT_EQ(hash.HexDigest(), Hash(text)) << "piece " << piece;
  }
}

TEST(Sha256, FileMatchesInMemory) {
  EXPECT_EQ(Sha256File(WriteFile("sha_abc.bin", "abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const std::string big(200000, 'z');
  EXPECT_EQ(Sha256File(WriteFile("sha_big.bin", big)), Hash(big));
}

TEST(Sha256, MissingFileIsInputError) {
  try {
    (void)Sha256File("/nonexistent/dir/log.csv");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/log.csv"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

}  // namespace
}  // namespace lyapcert
