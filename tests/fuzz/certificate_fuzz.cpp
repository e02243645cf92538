// Fuzz target: the certificate reader (ReadCertificate). The first byte's
// low bit: 1 re-stamps the digest of a document that parses (so the fuzzer
// reaches the field checks behind the digest), 0 reads the bytes as they
// are. Bad input must be an InputError, nothing else.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "certify/digest.h"
#include "fuzz_support.h"
#include "lyapcert/certificate.h"
#include "lyapcert/error.h"

namespace {

// Nesting depth counting brackets outside strings: documents deeper than the
// reader's bound are not re-stamped (the harness's own parse stays shallow).
bool Shallow(const std::string& text, int limit) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return false;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  if ((data[0] & 1) != 0 && text.size() < (1u << 20) && Shallow(text, 32)) {
    nlohmann::json doc = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (doc.is_object()) {
      try {
        lyapcert::certify::StampDigest(doc);
        text = doc.dump();
      } catch (const nlohmann::json::exception&) {
        // Invalid UTF-8 in a string cannot be dumped: read the bytes as given.
      }
    }
  }
  const lyapcert::fuzz::MemoryFile file(reinterpret_cast<const std::uint8_t*>(text.data()),
                                        text.size());
  try {
    const lyapcert::StoredCertificate c = lyapcert::ReadCertificate(file.path());
    (void)c;
  } catch (const lyapcert::InputError&) {
  }
  return 0;
}
