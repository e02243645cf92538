#include "data/ulog_reader.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>

#include "lyapcert/error.h"

namespace lyapcert::data::ulog {
namespace {

constexpr char kMagic[7] = {'U', 'L', 'o', 'g', '\x01', '\x12', '\x35'};
constexpr std::size_t kHeaderBytes = 16;
// A message is at most 3 + 65535 bytes; the buffer holds several.
constexpr std::size_t kBufferBytes = std::size_t{1} << 18;
constexpr std::size_t kMaxMessageBytes = 65535;
// Bounds on what the definitions may make the reader hold (docs/data.md).
constexpr std::size_t kMaxDefinitionBytes = std::size_t{64} << 20;
constexpr std::size_t kMaxLeaves = std::size_t{1} << 20;
constexpr int kMaxDepth = 32;
constexpr std::uint8_t kIncompatDataAppended = 0x01;

std::string_view Trim(std::string_view v) {
  while (!v.empty() && (v.front() == ' ' || v.front() == '\t' || v.front() == '\n')) {
    v.remove_prefix(1);
  }
  while (!v.empty() && (v.back() == ' ' || v.back() == '\t' || v.back() == '\n')) {
    v.remove_suffix(1);
  }
  return v;
}

template <class U>
U Le(const char* p) {
  U value = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i) {
    value |= static_cast<U>(static_cast<U>(static_cast<unsigned char>(p[i])) << (8 * i));
  }
  return value;
}

std::string Shown(std::string_view text) {
  std::string out;
  for (char c : text.substr(0, 60)) {
    out += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  if (text.size() > 60) out += "...";
  return out;
}

bool IsPadding(const std::string& name) { return name.rfind("_padding", 0) == 0; }

}  // namespace

std::size_t SizeOf(Basic type) {
  switch (type) {
    case Basic::kInt8:
    case Basic::kUint8:
    case Basic::kBool:
    case Basic::kChar:
      return 1;
    case Basic::kInt16:
    case Basic::kUint16:
      return 2;
    case Basic::kInt32:
    case Basic::kUint32:
    case Basic::kFloat:
      return 4;
    case Basic::kInt64:
    case Basic::kUint64:
    case Basic::kDouble:
      return 8;
  }
  return 1;
}

namespace {
constexpr std::pair<const char*, Basic> kBasicNames[] = {
    {"int8_t", Basic::kInt8},     {"uint8_t", Basic::kUint8},   {"int16_t", Basic::kInt16},
    {"uint16_t", Basic::kUint16}, {"int32_t", Basic::kInt32},   {"uint32_t", Basic::kUint32},
    {"int64_t", Basic::kInt64},   {"uint64_t", Basic::kUint64}, {"float", Basic::kFloat},
    {"double", Basic::kDouble},   {"bool", Basic::kBool},       {"char", Basic::kChar}};
}  // namespace

const char* NameOf(Basic type) {
  for (const auto& [name, t] : kBasicNames) {
    if (t == type) return name;
  }
  return "?";
}

bool ParseBasic(std::string_view name, Basic* type) {
  for (const auto& [n, t] : kBasicNames) {
    if (name == n) {
      *type = t;
      return true;
    }
  }
  return false;
}

std::uint64_t DecodeU64(const char* p) { return Le<std::uint64_t>(p); }
std::uint16_t DecodeU16(const char* p) { return Le<std::uint16_t>(p); }

double DecodeNumber(Basic type, const char* p) {
  switch (type) {
    case Basic::kInt8:
      return static_cast<std::int8_t>(Le<std::uint8_t>(p));
    case Basic::kUint8:
    case Basic::kChar:
      return Le<std::uint8_t>(p);
    case Basic::kBool:
      return Le<std::uint8_t>(p) != 0 ? 1.0 : 0.0;
    case Basic::kInt16:
      return static_cast<std::int16_t>(Le<std::uint16_t>(p));
    case Basic::kUint16:
      return Le<std::uint16_t>(p);
    case Basic::kInt32:
      return static_cast<std::int32_t>(Le<std::uint32_t>(p));
    case Basic::kUint32:
      return Le<std::uint32_t>(p);
    case Basic::kInt64:
      return static_cast<double>(static_cast<std::int64_t>(Le<std::uint64_t>(p)));
    case Basic::kUint64:
      return static_cast<double>(Le<std::uint64_t>(p));
    case Basic::kFloat:
      return std::bit_cast<float>(Le<std::uint32_t>(p));
    case Basic::kDouble:
      return std::bit_cast<double>(Le<std::uint64_t>(p));
  }
  return 0;
}

Reader::Reader(const std::string& path)
    : path_(path), file_(std::fopen(path.c_str(), "rb"), &std::fclose), buffer_(kBufferBytes) {
  if (!file_) {
    throw InputError(path, 0, "", std::string("cannot open file: ") + std::strerror(errno));
  }
  if (!Fill(kHeaderBytes)) {
    throw InputError(
        path, 0, "",
        "truncated ULog file: " + std::to_string(end_) + " bytes, the header alone needs 16");
  }
  if (std::memcmp(buffer_.data(), kMagic, sizeof kMagic) != 0) {
    std::string got;
    static const char* const kHex = "0123456789abcdef";
    for (std::size_t i = 0; i < sizeof kMagic; ++i) {
      const auto b = static_cast<unsigned char>(buffer_[i]);
      got += std::string(i > 0 ? " " : "") + kHex[b >> 4] + kHex[b & 15];
    }
    throw InputError(path, 0, "",
                     "byte 0: not a ULog file: wrong magic bytes " + got +
                         " (expected 55 4c 6f 67 01 12 35, 'ULog' 01 12 35)");
  }
  version_ = static_cast<unsigned char>(buffer_[7]);
  if (version_ > 1) {
    throw InputError(path, 0, "",
                     "byte 7: unsupported ULog version " + std::to_string(version_) +
                         " (this reader knows versions 0 and 1)");
  }
  start_timestamp_ = DecodeU64(buffer_.data() + 8);
  pos_ = kHeaderBytes;
}

Reader::~Reader() = default;

bool Reader::Fill(std::size_t bytes) {
  if (end_ - pos_ >= bytes) return true;
  if (eof_) return false;
  std::memmove(buffer_.data(), buffer_.data() + pos_, end_ - pos_);
  base_ += pos_;
  end_ -= pos_;
  pos_ = 0;
  while (end_ < bytes && !eof_) {
    const std::size_t got =
        std::fread(buffer_.data() + end_, 1, buffer_.size() - end_, file_.get());
    if (got == 0) {
      if (std::ferror(file_.get())) {
        throw InputError(path_, 0, "", std::string("read error: ") + std::strerror(errno));
      }
      eof_ = true;
    }
    hash_.Update(buffer_.data() + end_, got);
    end_ += got;
  }
  return end_ - pos_ >= bytes;
}

void Reader::Skip(std::uint64_t bytes) {
  while (bytes > 0) {
    if (pos_ == end_ && !Fill(1)) return;
    const std::size_t take = static_cast<std::size_t>(std::min<std::uint64_t>(bytes, end_ - pos_));
    pos_ += take;
    bytes -= take;
  }
}

void Reader::Fail(const Message& at, const std::string& text) const {
  std::string type =
      (at.type >= 0x20 && at.type < 0x7f)
          ? std::string("'") + at.type + "'"
          : std::string("type ") +
                std::to_string(static_cast<int>(static_cast<unsigned char>(at.type)));
  throw InputError(path_, 0, "",
                   "byte " + std::to_string(at.offset) + ", message " +
                       std::to_string(at.index + 1) + " (" + type + "): " + text);
}

const Subscription* Reader::Find(std::uint16_t msg_id) const {
  const auto it = subscriptions_.find(msg_id);
  return it == subscriptions_.end() ? nullptr : &it->second;
}

bool Reader::Next(Message* out) {
  for (;;) {
    const std::uint64_t offset = bytes_read();
    if (!appended_.empty() && offset >= appended_.front()) {
      appended_.erase(appended_.begin());
      ++section_;
      continue;
    }
    Message m;
    m.offset = offset;
    m.index = index_;
    m.section = section_;
    // A part cut off by appended data: the message would cross the offset.
    if (!appended_.empty() && appended_.front() - offset < 3) {
      Skip(appended_.front() - offset);
      ++cut_;
      ++index_;
      continue;
    }
    if (!Fill(3)) {
      if (end_ == pos_) {
        if (!appended_.empty()) {
          throw InputError(path_, 0, "",
                           "flag bits: appended-data offset " + std::to_string(appended_.front()) +
                               " lies beyond the end of the file (" + std::to_string(offset) +
                               " bytes)");
        }
        if (!in_data_) Validate(m);
        return false;
      }
      m.type = end_ - pos_ >= 3 ? buffer_[pos_ + 2] : '?';
      Fail(m, "truncated file: " + std::to_string(end_ - pos_) +
                  " byte(s) left, a message header needs 3");
    }
    const std::size_t size = DecodeU16(buffer_.data() + pos_);
    m.type = buffer_[pos_ + 2];
    if (!appended_.empty() && offset + 3 + size > appended_.front()) {
      Skip(appended_.front() - offset);
      ++cut_;
      ++index_;
      continue;
    }
    if (!((m.type >= 'A' && m.type <= 'Z') || (m.type >= 'a' && m.type <= 'z'))) {
      Fail(m, "corrupt data: not a ULog message type");
    }
    if (!Fill(3 + size)) {
      Fail(m, "truncated file: the message's " + std::to_string(size) +
                  " bytes run past the end of the file at byte " + std::to_string(base_ + end_));
    }
    m.payload = std::string_view(buffer_.data() + pos_ + 3, size);
    pos_ += 3 + size;
    ++index_;
    const bool data_type = std::strchr("ARDLCSO", m.type) != nullptr;
    if (data_type && !in_data_) {
      Validate(m);
      in_data_ = true;
    }
    m.definitions = !in_data_;
    if (std::strchr("BFIMPQARDLCSO", m.type) == nullptr) {
      ++unknown_;  // the specification: unknown types are skipped
      continue;
    }
    TakeDefinition(m);
    *out = m;
    return true;
  }
}

void Reader::TakeDefinition(const Message& m) {
  const std::size_t size = m.payload.size();
  auto need = [&](std::size_t bytes, const char* what) {
    if (size < bytes) {
      Fail(m, std::string(what) + " message of " + std::to_string(size) + " bytes, needs " +
                  std::to_string(bytes));
    }
  };
  switch (m.type) {
    case 'B':
      TakeFlagBits(m);
      break;
    case 'F':
      TakeFormat(m);
      break;
    case 'I':
    case 'P':
      need(1, "info");
      need(1 + static_cast<unsigned char>(m.payload[0]), "info");
      break;
    case 'M':
    case 'Q':
      need(2, "info");
      need(2 + static_cast<unsigned char>(m.payload[1]), "info");
      break;
    case 'A':
      TakeSubscription(m);
      break;
    case 'R':
      need(2, "remove-logged");
      subscriptions_.erase(DecodeU16(m.payload.data()));
      break;
    case 'D': {
      need(2, "data");
      const Subscription* s = Find(DecodeU16(m.payload.data()));
      if (s == nullptr) {
        Fail(m, "data for msg_id " + std::to_string(DecodeU16(m.payload.data())) +
                    ", which no add-logged message subscribed");
      }
      const std::size_t bytes = size - 2;
      if (bytes < s->layout->min_size || bytes > s->layout->size) {
        Fail(m, "data of " + std::to_string(bytes) + " bytes for topic '" + s->topic +
                    "', whose format '" + s->layout->format + "' has " +
                    std::to_string(s->layout->size) + " bytes");
      }
      break;
    }
    case 'L':
      need(9, "logging");
      break;
    case 'C':
      need(11, "tagged logging");
      break;
    case 'S':
      need(8, "sync");
      break;
    case 'O':
      need(2, "dropout");
      break;
    default:
      break;
  }
}

void Reader::TakeFlagBits(const Message& m) {
  if (m.index != 0) Fail(m, "the flag bits message must come first after the header");
  if (m.payload.size() < 40) {
    Fail(m, "flag bits message of " + std::to_string(m.payload.size()) + " bytes, needs 40");
  }
  has_flags_ = true;
  std::memcpy(flags_.compat, m.payload.data(), 8);
  std::memcpy(flags_.incompat, m.payload.data() + 8, 8);
  for (int k = 0; k < 3; ++k) flags_.appended[k] = DecodeU64(m.payload.data() + 16 + 8 * k);
  bool unknown = (flags_.incompat[0] & ~kIncompatDataAppended) != 0;
  for (int k = 1; k < 8; ++k) unknown = unknown || flags_.incompat[k] != 0;
  if (unknown) {
    Fail(m,
         "incompatible flag bits this reader does not know are set: the file needs a newer "
         "ULog reader");
  }
  if ((flags_.incompat[0] & kIncompatDataAppended) == 0) return;
  for (std::uint64_t offset : flags_.appended) {
    if (offset == 0) continue;
    if (offset < m.offset + 3 + m.payload.size() ||
        (!appended_.empty() && offset <= appended_.back())) {
      Fail(m, "appended-data offset " + std::to_string(offset) +
                  " is not after the flag bits and the offsets before it");
    }
    appended_.push_back(offset);
  }
}

void Reader::TakeFormat(const Message& m) {
  if (in_data_) Fail(m, "format message in the data section");
  definition_bytes_ += m.payload.size();
  if (definition_bytes_ > kMaxDefinitionBytes) {
    Fail(m, "the formats exceed " + std::to_string(kMaxDefinitionBytes) +
                " bytes (a limit of this reader)");
  }
  const std::string_view text = m.payload;
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos || colon == 0) {
    Fail(m, "format without 'name:': '" + Shown(text) + "'");
  }
  Format f;
  f.name = std::string(text.substr(0, colon));
  f.text = std::string(text);
  f.offset = m.offset;
  f.message = m.index;
  std::string_view rest = text.substr(colon + 1);
  while (!rest.empty()) {
    const std::size_t semi = rest.find(';');
    const std::string_view item = Trim(rest.substr(0, semi));
    rest = semi == std::string_view::npos ? std::string_view() : rest.substr(semi + 1);
    if (item.empty()) continue;
    const std::size_t space = item.find(' ');
    if (space == std::string_view::npos) {
      Fail(m, "format '" + Shown(f.name) + "': field '" + Shown(item) + "' is not 'type name'");
    }
    DeclaredField field;
    std::string_view type = item.substr(0, space);
    field.name = std::string(Trim(item.substr(space + 1)));
    const std::size_t bracket = type.find('[');
    if (bracket != std::string_view::npos) {
      const std::string_view digits = type.substr(bracket + 1, type.size() - bracket - 2);
      std::uint64_t n = 0;
      bool ok = type.back() == ']' && !digits.empty() && digits.size() <= 6;
      for (char c : digits) {
        ok = ok && c >= '0' && c <= '9';
        n = n * 10 + static_cast<std::uint64_t>(c - '0');
      }
      if (!ok || n == 0 || n > kMaxMessageBytes) {
        Fail(m, "format '" + Shown(f.name) + "': bad array type '" + Shown(type) + "'");
      }
      field.array = static_cast<std::uint32_t>(n);
      type = type.substr(0, bracket);
    }
    field.type = std::string(type);
    field.basic = ParseBasic(type, &field.basic_type);
    if (field.name.empty() || field.type.empty()) {
      Fail(m, "format '" + Shown(f.name) + "': field '" + Shown(item) + "' is not 'type name'");
    }
    f.fields.push_back(std::move(field));
  }
  if (!formats_.emplace(f.name, f).second) {
    Fail(m, "format '" + Shown(f.name) + "' defined twice");
  }
}

std::size_t Reader::FormatSize(const std::string& name, int depth, const Message& at) {
  Format& f = formats_.at(name);
  if (f.size > 0) return f.size;
  if (depth > kMaxDepth) {
    Fail(at, "format '" + Shown(name) + "' nests deeper than " + std::to_string(kMaxDepth) +
                 " levels (a format that contains itself?)");
  }
  Message own{'F', f.offset, f.message, 0, true, {}};
  std::size_t size = 0;
  for (const DeclaredField& field : f.fields) {
    std::size_t element = 0;
    if (field.basic) {
      element = SizeOf(field.basic_type);
    } else if (formats_.count(field.type) == 0) {
      Fail(own, "format '" + Shown(name) + "': field '" + Shown(field.name) +
                    "' has unknown type '" + Shown(field.type) + "'");
    } else {
      element = FormatSize(field.type, depth + 1, own);
    }
    size += element * std::max<std::uint32_t>(field.array, 1);
    if (size > kMaxMessageBytes) {
      Fail(own, "format '" + Shown(name) + "' is larger than a message can be (65535 bytes)");
    }
  }
  if (size == 0) Fail(own, "format '" + Shown(name) + "' has no fields");
  f.size = size;
  return size;
}

void Reader::Validate(const Message& at) {
  for (auto& [name, format] : formats_) FormatSize(name, 0, at);
}

void Reader::Flatten(const Format& f, const std::string& prefix, std::uint32_t base, int depth,
                     Layout* out, const Message& at) {
  std::uint32_t offset = base;
  for (const DeclaredField& field : f.fields) {
    const std::uint32_t count = std::max<std::uint32_t>(field.array, 1);
    const std::size_t element =
        field.basic ? SizeOf(field.basic_type) : formats_.at(field.type).size;
    if (IsPadding(field.name)) {
      offset += static_cast<std::uint32_t>(element * count);
      continue;
    }
    const std::size_t leaves = field.basic && field.basic_type == Basic::kChar ? 1 : count;
    if ((leaves_ += leaves) > kMaxLeaves) {
      Fail(at, "the formats expand to more than " + std::to_string(kMaxLeaves) +
                   " fields (a limit of this reader)");
    }
    const std::string name = prefix + field.name;
    if (field.basic && field.basic_type == Basic::kChar && field.array > 0) {
      out->leaves.push_back({name, Basic::kChar, offset, count});
    } else if (field.basic) {
      for (std::uint32_t k = 0; k < count; ++k) {
        out->leaves.push_back({field.array > 0 ? name + "[" + std::to_string(k) + "]" : name,
                               field.basic_type, offset + static_cast<std::uint32_t>(k * element),
                               1});
      }
    } else {
      const Format& nested = formats_.at(field.type);
      for (std::uint32_t k = 0; k < count; ++k) {
        Flatten(nested, field.array > 0 ? name + "[" + std::to_string(k) + "]." : name + ".",
                offset + static_cast<std::uint32_t>(k * element), depth + 1, out, at);
      }
    }
    offset += static_cast<std::uint32_t>(element * count);
  }
}

const Layout& Reader::LayoutOf(const std::string& name, const Message& at) {
  const auto cached = layouts_.find(name);
  if (cached != layouts_.end()) return *cached->second;
  const auto it = formats_.find(name);
  if (it == formats_.end()) {
    Fail(at, "subscription to '" + Shown(name) + "', for which no format was defined");
  }
  auto layout = std::make_unique<Layout>();
  layout->format = name;
  layout->size = FormatSize(name, 0, at);
  Flatten(it->second, "", 0, 0, layout.get(), at);
  std::size_t offset = 0;
  for (const DeclaredField& field : it->second.fields) {
    const std::size_t element =
        field.basic ? SizeOf(field.basic_type) : formats_.at(field.type).size;
    offset += element * std::max<std::uint32_t>(field.array, 1);
    if (!IsPadding(field.name)) layout->min_size = offset;
  }
  for (std::size_t k = 0; k < layout->leaves.size(); ++k) {
    const Leaf& leaf = layout->leaves[k];
    if (leaf.name == "timestamp" && leaf.type == Basic::kUint64) {
      layout->timestamp = static_cast<int>(k);
      break;
    }
  }
  return *layouts_.emplace(name, std::move(layout)).first->second;
}

void Reader::TakeSubscription(const Message& m) {
  if (m.payload.size() < 4) {
    Fail(m, "add-logged message of " + std::to_string(m.payload.size()) + " bytes, needs 4");
  }
  Subscription s;
  s.multi_id = static_cast<std::uint8_t>(m.payload[0]);
  const std::uint16_t id = DecodeU16(m.payload.data() + 1);
  s.topic = std::string(m.payload.substr(3));
  s.layout = &LayoutOf(s.topic, m);
  subscriptions_[id] = std::move(s);
}

}  // namespace lyapcert::data::ulog
