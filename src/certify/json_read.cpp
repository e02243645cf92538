#include "certify/json_read.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "lyapcert/error.h"

namespace lyapcert::certify {
namespace {

using nlohmann::json;

// 1-based line and column of a byte offset.
std::pair<std::size_t, std::size_t> LineColumn(const std::string& text, std::size_t offset) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return {line, column};
}

[[noreturn]] void Fail(const std::string& text, const std::string& path, std::size_t offset,
                       const std::string& what) {
  const auto [line, column] = LineColumn(text, offset);
  throw InputError(path, line, "", "column " + std::to_string(column) + ": " + what);
}

// A SAX pass that only records where the parser stopped: nlohmann reports
// the byte offset to parse_error, also for a number overflow (out_of_range
// 406), which the DOM parser throws without a position.
class Locator final : public nlohmann::json_sax<json> {
 public:
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override { return true; }
  bool key(string_t&) override { return true; }
  bool end_object() override { return true; }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& e) override {
    // `position` is just past the offending token: point at its start.
    position_ = position >= last_token.size() ? position - last_token.size() : 0;
    message_ = e.what();
    return false;
  }
  std::size_t position() const { return position_; }
  const std::string& message() const { return message_; }

 private:
  std::size_t position_ = 0;
  std::string message_;
};

// The nlohmann message without its "[json.exception.parse_error.101] parse
// error at line 1, column 2: " prefix (the position is ours).
std::string Plain(const std::string& message) {
  std::string m = message;
  if (m.rfind("[json.exception.", 0) == 0) {
    const std::size_t close = m.find("] ");
    if (close != std::string::npos) m = m.substr(close + 2);
  }
  const std::size_t colon = m.find(": ");
  if (m.rfind("parse error at line", 0) == 0 && colon != std::string::npos) m = m.substr(colon + 2);
  return m;
}

// Nesting deeper than kMaxJsonDepth, found before parsing (the parser is
// iterative, but dumping a value recurses).
void CheckDepth(const std::string& text, const std::string& path) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) {
        Fail(text, path, i,
             "nested deeper than " + std::to_string(kMaxJsonDepth) + " arrays/objects");
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

}  // namespace

std::string ReadBounded(const std::string& path) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw InputError(path, 0, "", std::string("cannot open: ") + std::strerror(errno));
  std::string out;
  char buffer[1 << 16];
  for (;;) {
    const std::size_t got = std::fread(buffer, 1, sizeof(buffer), f.get());
    if (got == 0) break;
    if (out.size() + got > kMaxCertificateBytes) {
      throw InputError(
          path, 0, "",
          "larger than " + std::to_string(kMaxCertificateBytes >> 20) + " MiB: not a certificate");
    }
    out.append(buffer, got);
  }
  if (std::ferror(f.get())) throw InputError(path, 0, "", "read error");
  return out;
}

json ParseLocated(const std::string& text, const std::string& path) {
  CheckDepth(text, path);
  try {
    return json::parse(text);
  } catch (const json::exception& e) {
    Locator locator;
    json::sax_parse(text, &locator);
    std::string what = Plain(locator.message().empty() ? e.what() : locator.message());
    Fail(text, path, locator.position(), "not valid JSON: " + what);
  }
}

std::int64_t CheckedInteger(const json& value, const std::string& path, const std::string& field,
                            std::int64_t lo, std::int64_t hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!value.is_number_integer()) {
    throw InputError(path, 0, field, "expected an integer in " + range + ", got " + value.dump());
  }
  const bool in_range = value.is_number_unsigned()
                            ? value.get<std::uint64_t>() <= static_cast<std::uint64_t>(hi) &&
                                  hi >= 0 &&
                                  static_cast<std::int64_t>(value.get<std::uint64_t>()) >= lo
                            : value.get<std::int64_t>() >= lo && value.get<std::int64_t>() <= hi;
  if (!in_range) {
    throw InputError(path, 0, field, "integer " + value.dump() + " out of range " + range);
  }
  return value.is_number_unsigned() ? static_cast<std::int64_t>(value.get<std::uint64_t>())
                                    : value.get<std::int64_t>();
}

}  // namespace lyapcert::certify
