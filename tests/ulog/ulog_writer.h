// A small ULog writer for the tests (PX4's ULog file format: header,
// definitions and data messages, little-endian), so the reader is tested
// on files whose every value is known.
#pragma once

#include <bit>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>

namespace lyapcert::test {

// Little-endian packing of message payloads.
class Pack {
 public:
  Pack& u8(std::uint64_t v) { return Bytes(v, 1); }
  Pack& u16(std::uint64_t v) { return Bytes(v, 2); }
  Pack& u32(std::uint64_t v) { return Bytes(v, 4); }
  Pack& u64(std::uint64_t v) { return Bytes(v, 8); }
  Pack& i8(std::int64_t v) { return Bytes(static_cast<std::uint64_t>(v), 1); }
  Pack& i16(std::int64_t v) { return Bytes(static_cast<std::uint64_t>(v), 2); }
  Pack& i32(std::int64_t v) { return Bytes(static_cast<std::uint64_t>(v), 4); }
  Pack& i64(std::int64_t v) { return Bytes(static_cast<std::uint64_t>(v), 8); }
  Pack& f32(float v) { return u32(std::bit_cast<std::uint32_t>(v)); }
  Pack& f64(double v) { return u64(std::bit_cast<std::uint64_t>(v)); }
  // `text` padded with NULs (or cut) to n bytes.
  Pack& chars(const std::string& text, std::size_t n) {
    std::string s = text.substr(0, n);
    s.resize(n, '\0');
    bytes_ += s;
    return *this;
  }
  Pack& zeros(std::size_t n) { return chars("", n); }
  const std::string& str() const { return bytes_; }

 private:
  Pack& Bytes(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) bytes_.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
    return *this;
  }
  std::string bytes_;
};

class UlogWriter {
 public:
  explicit UlogWriter(std::uint64_t start_us = 0, std::uint8_t version = 1) {
    bytes_ = std::string("ULog\x01\x12\x35", 7);
    bytes_.push_back(static_cast<char>(version));
    bytes_ += Pack().u64(start_us).str();
  }

  // Returns the file offset of appended_offsets[0] (patched by SetAppendedOffset).
  std::size_t FlagBits(std::uint8_t compat0, std::uint8_t incompat0) {
    Pack p;
    p.u8(compat0).zeros(7).u8(incompat0).zeros(7);
    const std::size_t at = bytes_.size() + 3 + 16;
    p.u64(0).u64(0).u64(0);
    Message('B', p.str());
    return at;
  }
  void SetAppendedOffset(std::size_t at, std::uint64_t offset) {
    const std::string v = Pack().u64(offset).str();
    bytes_.replace(at, 8, v);
  }
  void Format(const std::string& text) { Message('F', text); }
  void Info(const std::string& key, const std::string& value) {
    Message('I', Pack().u8(key.size()).str() + key + value);
  }
  void InfoMulti(bool continued, const std::string& key, const std::string& value) {
    Message('M', Pack().u8(continued ? 1 : 0).u8(key.size()).str() + key + value);
  }
  void Parameter(const std::string& key, const std::string& value) {
    Message('P', Pack().u8(key.size()).str() + key + value);
  }
  void ParameterDefault(std::uint8_t types, const std::string& key, const std::string& value) {
    Message('Q', Pack().u8(types).u8(key.size()).str() + key + value);
  }
  void AddLogged(std::uint8_t multi_id, std::uint16_t msg_id, const std::string& name) {
    Message('A', Pack().u8(multi_id).u16(msg_id).str() + name);
  }
  void RemoveLogged(std::uint16_t msg_id) { Message('R', Pack().u16(msg_id).str()); }
  void Data(std::uint16_t msg_id, const std::string& payload) {
    Message('D', Pack().u16(msg_id).str() + payload);
  }
  void Log(char level, std::uint64_t timestamp, const std::string& text) {
    Message('L', Pack().u8(static_cast<unsigned char>(level)).u64(timestamp).str() + text);
  }
  void TaggedLog(char level, std::uint16_t tag, std::uint64_t timestamp, const std::string& text) {
    Message('C', Pack().u8(static_cast<unsigned char>(level)).u16(tag).u64(timestamp).str() + text);
  }
  void Sync() {
    Message('S',
            Pack().u8(0x2f).u8(0x73).u8(0x13).u8(0x20).u8(0x25).u8(0x0c).u8(0xbb).u8(0x12).str());
  }
  void Dropout(std::uint16_t ms) { Message('O', Pack().u16(ms).str()); }
  void Message(char type, const std::string& payload) {
    if (payload.size() > 65535) throw std::length_error("ULog message payload too long");
    bytes_ += Pack().u16(payload.size()).str();
    bytes_.push_back(type);
    bytes_ += payload;
  }
  void Raw(const std::string& bytes) { bytes_ += bytes; }

  std::size_t size() const { return bytes_.size(); }
  const std::string& bytes() const { return bytes_; }
  void Save(const std::string& path) const {
    std::ofstream out(path, std::ios::binary);
    out.write(bytes_.data(), static_cast<std::streamsize>(bytes_.size()));
    if (!out) throw std::runtime_error("cannot write " + path);
  }

 private:
  std::string bytes_;
};

}  // namespace lyapcert::test
