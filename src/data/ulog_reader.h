// Streaming reader of PX4 ULog files (docs/data.md, "PX4 ULog input"),
// written against PX4's published ULog file format specification: header,
// definitions (formats, info, parameters, flag bits) and data section
// (subscriptions, data, logged strings, sync, dropouts), appended data.
// Memory: one message at a time (at most 65535 + 3 bytes) plus the formats;
// every size read from the file is checked before it is used.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "data/sha256.h"

namespace lyapcert::data::ulog {

// The built-in types of the format specification.
enum class Basic : std::uint8_t {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat,
  kDouble,
  kBool,
  kChar,
};

std::size_t SizeOf(Basic type);
const char* NameOf(Basic type);
// The built-in type named `name` ("float", "uint64_t", ...); false if none.
bool ParseBasic(std::string_view name, Basic* type);

// One field of a format as declared: "float[3] acceleration".
struct DeclaredField {
  std::string type;         // "float", or a nested format's name
  std::string name;         // "acceleration"
  std::uint32_t array = 0;  // 0: a scalar
  bool basic = false;
  Basic basic_type = Basic::kUint8;
};

struct Format {
  std::string name;
  std::string text;  // the format string as logged
  std::vector<DeclaredField> fields;
  std::uint64_t offset = 0;  // of its 'F' message
  std::size_t message = 0;   // index of its 'F' message
  std::size_t size = 0;      // bytes, nested formats included (after Validate)
};

// One flattened value of a message: "acceleration[2]", "esc[1].rpm"; a char
// array is one leaf (a string) of `count` chars.
struct Leaf {
  std::string name;
  Basic type = Basic::kUint8;
  std::uint32_t offset = 0;
  std::uint32_t count = 1;
};

struct Layout {
  std::string format;
  std::vector<Leaf> leaves;  // padding fields left out
  std::size_t size = 0;      // full size of a message
  std::size_t min_size = 0;  // without trailing padding (which need not be logged)
  int timestamp = -1;        // leaf index of the top-level uint64_t timestamp, -1: none
};

struct Subscription {
  std::string topic;
  std::uint8_t multi_id = 0;
  const Layout* layout = nullptr;
};

// One message, as read. `payload` points into the reader's buffer and is
// valid until the next call to Next().
struct Message {
  char type = 0;
  std::uint64_t offset = 0;  // byte offset of its header in the file
  std::size_t index = 0;     // 0-based message index
  int section = 0;           // 0: the file as first written, k: the k-th appended part
  bool definitions = false;  // read in the definitions section
  std::string_view payload;
};

struct FlagBits {
  std::uint8_t compat[8] = {};
  std::uint8_t incompat[8] = {};
  std::uint64_t appended[3] = {};
};

// Little-endian decoding of a value of `type` at `p` (which holds at least
// SizeOf(type) bytes).
double DecodeNumber(Basic type, const char* p);
std::uint64_t DecodeU64(const char* p);
std::uint16_t DecodeU16(const char* p);

class Reader {
 public:
  // Opens `path`, reads and checks the header. Throws InputError.
  explicit Reader(const std::string& path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // The next message of the file (definitions and data alike); false at the
  // end. Formats, flag bits and subscriptions ('A', 'R') are also taken in
  // by the reader; 'D' messages are checked against their subscription.
  bool Next(Message* message);

  int version() const { return version_; }
  std::uint64_t start_timestamp() const { return start_timestamp_; }
  const FlagBits& flag_bits() const { return flags_; }
  bool has_flag_bits() const { return has_flags_; }
  const std::map<std::string, Format>& formats() const { return formats_; }
  // The subscription of a 'D', 'A' or 'R' message's msg_id (nullptr: none).
  const Subscription* Find(std::uint16_t msg_id) const;
  // Messages of a part cut off by appended data (the log stopped in the
  // middle of a message), and unknown message types skipped.
  std::size_t cut_messages() const { return cut_; }
  std::size_t unknown_messages() const { return unknown_; }
  std::uint64_t bytes_read() const { return base_ + pos_; }
  const std::string& path() const { return path_; }
  // Hex SHA-256 of every byte of the file; call after Next() returned false.
  std::string HexDigest() { return hash_.HexDigest(); }

  // "file: byte N (message k, 'D'): text" as an InputError.
  [[noreturn]] void Fail(const Message& at, const std::string& text) const;

 private:
  bool Fill(std::size_t bytes);  // at least `bytes` buffered from pos_; false at EOF
  void Skip(std::uint64_t bytes);
  void TakeDefinition(const Message& m);
  void TakeFlagBits(const Message& m);
  void TakeFormat(const Message& m);
  void TakeSubscription(const Message& m);
  void Validate(const Message& first_data);
  std::size_t FormatSize(const std::string& name, int depth, const Message& at);
  const Layout& LayoutOf(const std::string& format, const Message& at);
  void Flatten(const Format& f, const std::string& prefix, std::uint32_t base, int depth,
               Layout* out, const Message& at);

  std::string path_;
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_;
  Sha256 hash_;
  std::vector<char> buffer_;
  std::size_t pos_ = 0, end_ = 0;
  std::uint64_t base_ = 0;  // file offset of buffer_[0]
  bool eof_ = false;

  int version_ = 0;
  std::uint64_t start_timestamp_ = 0;
  FlagBits flags_;
  bool has_flags_ = false;
  std::vector<std::uint64_t> appended_;  // sorted offsets still ahead
  int section_ = 0;
  bool in_data_ = false;
  std::size_t index_ = 0;
  std::size_t cut_ = 0, unknown_ = 0;
  std::size_t definition_bytes_ = 0;
  std::size_t leaves_ = 0;
  std::map<std::string, Format> formats_;
  std::map<std::string, std::unique_ptr<Layout>> layouts_;
  std::map<std::uint16_t, Subscription> subscriptions_;
};

}  // namespace lyapcert::data::ulog
