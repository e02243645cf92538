// `lyapcert topics`: what a ULog file holds, and the dump of every message
// used to cross-check this reader against an independent one.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "data/ulog_reader.h"
#include "lyapcert/error.h"
#include "lyapcert/ulog.h"

namespace lyapcert {
namespace {

using data::ulog::Basic;
using data::ulog::Leaf;
using data::ulog::Message;
using data::ulog::Reader;
using Json = nlohmann::ordered_json;

constexpr double kMicro = 1e6;
constexpr std::size_t kShownValue = 60;
constexpr std::size_t kShownDropouts = 20;

std::string Printable(std::string_view text, std::size_t limit) {
  std::string out;
  for (char c : text.substr(0, limit)) {
    if (c == '\0') break;
    out += (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  if (text.size() > limit) out += "...";
  return out;
}

struct KeyType {
  std::string type;
  std::string name;
  std::uint32_t array = 0;
  bool basic = false;
  Basic basic_type = Basic::kUint8;
};

// "char[10] sys_name" -> type char, array 10, name sys_name.
KeyType ParseKey(std::string_view key) {
  KeyType k;
  const std::size_t space = key.find(' ');
  std::string_view type = key.substr(0, space);
  k.name = space == std::string_view::npos ? std::string(key) : std::string(key.substr(space + 1));
  const std::size_t open = type.find('[');
  if (open != std::string_view::npos && type.back() == ']') {
    std::uint32_t n = 0;
    for (char c : type.substr(open + 1, type.size() - open - 2)) {
      if (c < '0' || c > '9' || n > 65535) return k;
      n = n * 10 + static_cast<std::uint32_t>(c - '0');
    }
    k.array = n;
    type = type.substr(0, open);
  }
  k.type = std::string(type);
  k.basic = data::ulog::ParseBasic(type, &k.basic_type);
  return k;
}

Json Number(Basic type, const char* p) {
  const double v = data::ulog::DecodeNumber(type, p);
  switch (type) {
    case Basic::kUint64:
      return std::to_string(data::ulog::DecodeU64(p));
    case Basic::kInt64:
      return std::to_string(static_cast<std::int64_t>(data::ulog::DecodeU64(p)));
    case Basic::kBool:
      return v != 0;
    case Basic::kChar:
      return std::string(1, *p);
    case Basic::kFloat:
    case Basic::kDouble:
      if (std::isnan(v)) return "NaN";
      if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
      return v;
    default:
      return static_cast<std::int64_t>(v);
  }
}

// An info or parameter value decoded by the type in its key; bytes that do
// not fit the type are given as hex.
Json InfoValue(const KeyType& k, std::string_view value) {
  if (k.basic && k.basic_type == Basic::kChar && k.array > 0) {
    return std::string(value.substr(0, k.array));
  }
  const std::size_t size = data::ulog::SizeOf(k.basic_type);
  const std::size_t count = std::max<std::uint32_t>(k.array, 1);
  if (!k.basic || value.size() < size * count) {
    static const char* const kHex = "0123456789abcdef";
    std::string hex;
    for (unsigned char c : value) hex += std::string{kHex[c >> 4], kHex[c & 15]};
    return Json{{"hex", hex}};
  }
  if (k.array == 0) return Number(k.basic_type, value.data());
  Json out = Json::array();
  for (std::size_t i = 0; i < count; ++i)
    out.push_back(Number(k.basic_type, value.data() + i * size));
  return out;
}

// Key and value of an 'I', 'M', 'P' or 'Q' message.
std::pair<std::string_view, std::string_view> KeyValue(const Message& m) {
  const std::size_t skip = (m.type == 'M' || m.type == 'Q') ? 1 : 0;
  const std::size_t len = static_cast<unsigned char>(m.payload[skip]);
  return {m.payload.substr(skip + 1, len), m.payload.substr(skip + 1 + len)};
}

Json DataJson(const Reader& reader, const Message& m) {
  const std::uint16_t id = data::ulog::DecodeU16(m.payload.data());
  const data::ulog::Subscription& s = *reader.Find(id);
  Json value = Json::object();
  const char* p = m.payload.data() + 2;
  for (const Leaf& leaf : s.layout->leaves) {
    value[leaf.name] = leaf.type == Basic::kChar && leaf.count > 1
                           ? Json(std::string(p + leaf.offset, leaf.count))
                           : Number(leaf.type, p + leaf.offset);
  }
  return {{"type", "D"},       {"msg_id", id},  {"topic", s.topic}, {"multi_id", s.multi_id},
          {"part", m.section}, {"value", value}};
}

Json MessageJson(const Reader& reader, const Message& m) {
  const char* p = m.payload.data();
  switch (m.type) {
    case 'A':
      return {{"type", "A"},
              {"multi_id", static_cast<unsigned char>(p[0])},
              {"msg_id", data::ulog::DecodeU16(p + 1)},
              {"name", std::string(m.payload.substr(3))},
              {"part", m.section}};
    case 'R':
      return {{"type", "R"}, {"msg_id", data::ulog::DecodeU16(p)}, {"part", m.section}};
    case 'D':
      return DataJson(reader, m);
    case 'L':
      return {{"type", "L"},
              {"level", static_cast<unsigned char>(p[0])},
              {"timestamp", std::to_string(data::ulog::DecodeU64(p + 1))},
              {"message", std::string(m.payload.substr(9))},
              {"part", m.section}};
    case 'C':
      return {{"type", "C"},
              {"level", static_cast<unsigned char>(p[0])},
              {"tag", data::ulog::DecodeU16(p + 1)},
              {"timestamp", std::to_string(data::ulog::DecodeU64(p + 3))},
              {"message", std::string(m.payload.substr(11))},
              {"part", m.section}};
    case 'S':
      return {{"type", "S"}, {"part", m.section}};
    case 'O':
      return {{"type", "O"}, {"duration", data::ulog::DecodeU16(p)}, {"part", m.section}};
    default:
      return {{"type", std::string(1, m.type)}};
  }
}

Json InfoJson(const Message& m) {
  const auto [key, value] = KeyValue(m);
  const KeyType k = ParseKey(key);
  Json j = {{"type", std::string(1, m.type)},
            {"key", std::string(key)},
            {"name", k.name},
            {"section", m.definitions ? "definitions" : "data"},
            {"value", InfoValue(k, value)}};
  if (m.type == 'M') j["continued"] = m.payload[0] != 0;
  if (m.type == 'Q') j["default_types"] = static_cast<unsigned char>(m.payload[0]);
  return j;
}

// Flattened leaves of a subscription for the listing.
std::vector<UlogField> Fields(const data::ulog::Layout& layout) {
  std::vector<UlogField> out;
  for (const Leaf& leaf : layout.leaves) {
    out.push_back({leaf.name, leaf.type == Basic::kChar && leaf.count > 1
                                  ? "char[" + std::to_string(leaf.count) + "]"
                                  : std::string(data::ulog::NameOf(leaf.type))});
  }
  return out;
}

std::string Fixed(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, v);
  return buffer;
}

// Runs of "a[0]", "a[1]", ... of one type, shown as "a[0..n]".
std::vector<std::string> CollapsedFields(const std::vector<UlogField>& fields) {
  static const std::regex kIndexed(R"(^(.*)\[(\d+)\]$)");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < fields.size();) {
    std::smatch match;
    std::size_t j = i + 1;
    if (std::regex_match(fields[i].name, match, kIndexed) && match[2] == "0") {
      const std::string stem = match[1];
      while (j < fields.size() && fields[j].type == fields[i].type &&
             fields[j].name == stem + "[" + std::to_string(j - i) + "]") {
        ++j;
      }
      if (j - i > 1) {
        out.push_back(stem + "[0.." + std::to_string(j - i - 1) + "] " + fields[i].type);
        i = j;
        continue;
      }
    }
    out.push_back(fields[i].name + " " + fields[i].type);
    i = i + 1;
  }
  return out;
}

}  // namespace

UlogSummary ReadUlogSummary(const std::string& path) {
  Reader reader(path);
  UlogSummary out;
  out.source = path;
  out.version = reader.version();
  out.start_timestamp_us = reader.start_timestamp();
  std::map<std::pair<std::string, int>, std::size_t> index;  // (topic, instance) -> topics
  std::map<std::uint16_t, std::size_t> topic_of;             // msg_id -> topics
  std::uint64_t latest = 0;
  Message m;
  while (reader.Next(&m)) {
    ++out.messages;
    if (m.type == 'A') {
      const std::uint16_t id = data::ulog::DecodeU16(m.payload.data() + 1);
      const data::ulog::Subscription& s = *reader.Find(id);
      const auto key = std::make_pair(s.topic, static_cast<int>(s.multi_id));
      if (index.count(key) == 0) {
        index[key] = out.topics.size();
        UlogTopic t;
        t.name = s.topic;
        t.instance = s.multi_id;
        t.prefix = s.multi_id == 0 ? s.topic : s.topic + "[" + std::to_string(s.multi_id) + "]";
        t.format = s.layout->format;
        t.fields = Fields(*s.layout);
        t.has_timestamp = s.layout->timestamp >= 0;
        out.topics.push_back(std::move(t));
      }
      topic_of[id] = index[key];
    } else if (m.type == 'D') {
      const std::uint16_t id = data::ulog::DecodeU16(m.payload.data());
      UlogTopic& t = out.topics[topic_of.at(id)];
      const data::ulog::Layout& layout = *reader.Find(id)->layout;
      if (layout.timestamp >= 0) {
        const std::uint64_t ts =
            data::ulog::DecodeU64(m.payload.data() + 2 +
                                  layout.leaves[static_cast<std::size_t>(layout.timestamp)].offset);
        const double seconds = static_cast<double>(ts) / kMicro;
        if (t.messages == 0) t.first_time = seconds;
        t.last_time = seconds;
        latest = std::max(latest, ts);
      }
      ++t.messages;
    } else if (m.type == 'O') {
      out.dropouts.push_back({static_cast<double>(latest) / kMicro,
                              data::ulog::DecodeU16(m.payload.data()) / 1000.0, m.offset});
    } else if (m.type == 'L' || m.type == 'C') {
      ++out.log_messages;
    } else if (m.type == 'P') {
      ++out.parameters;
    } else if (m.type == 'I') {
      const auto [key, value] = KeyValue(m);
      const KeyType k = ParseKey(key);
      const Json v = InfoValue(k, value);
      out.info.emplace_back(k.name, v.is_string() ? Printable(v.get<std::string>(), kShownValue)
                                                  : Printable(v.dump(), kShownValue));
    }
  }
  for (UlogTopic& t : out.topics) {
    if (t.messages > 1 && t.last_time > t.first_time) {
      t.rate_hz = static_cast<double>(t.messages - 1) / (t.last_time - t.first_time);
    }
  }
  const data::ulog::FlagBits& flags = reader.flag_bits();
  if ((flags.incompat[0] & 1) != 0) {
    for (std::uint64_t offset : flags.appended) out.appended_parts += offset != 0;
  }
  out.cut_messages = reader.cut_messages();
  out.unknown_messages = reader.unknown_messages();
  out.bytes = reader.bytes_read();
  return out;
}

std::string UlogSummary::Text() const {
  std::ostringstream s;
  s << source << ": ULog version " << version << ", " << bytes << " bytes, " << messages
    << " messages, " << topics.size() << " topic instance" << (topics.size() == 1 ? "" : "s")
    << "\n";
  s << "series are named topic.field (topic[i].field for instance i > 0); times from each "
       "topic's timestamp (us)\n";
  for (const UlogTopic& t : topics) {
    s << "\n" << t.prefix;
    if (t.name != t.format) s << " (format " << t.format << ")";
    s << ": " << t.messages << " messages";
    if (t.rate_hz > 0) s << ", " << Fixed(t.rate_hz, 1) << " Hz";
    if (t.messages > 0 && t.has_timestamp) {
      s << ", t " << Fixed(t.first_time, 3) << " .. " << Fixed(t.last_time, 3) << " s";
    }
    if (!t.has_timestamp) s << " (no timestamp field: not usable as a series)";
    s << "\n";
    for (const std::string& f : CollapsedFields(t.fields)) s << "  " << f << "\n";
  }
  double lost = 0;
  for (const UlogDropout& d : dropouts) lost += d.duration;
  s << "\ndropouts: " << dropouts.size();
  if (!dropouts.empty()) s << " (" << Fixed(lost, 3) << " s lost in all)";
  for (std::size_t k = 0; k < dropouts.size() && k < kShownDropouts; ++k) {
    s << (k == 0 ? ": " : ", ") << Fixed(dropouts[k].duration, 3) << " s after "
      << Fixed(dropouts[k].time, 3) << " s";
  }
  if (dropouts.size() > kShownDropouts) s << ", ...";
  s << "\nlogged strings: " << log_messages << ", parameters: " << parameters;
  if (appended_parts > 0) {
    s << ", appended data: " << appended_parts << " part" << (appended_parts == 1 ? "" : "s")
      << " (" << cut_messages << " cut-off message" << (cut_messages == 1 ? "" : "s")
      << " skipped)";
  }
  if (unknown_messages > 0) s << ", unknown message types skipped: " << unknown_messages;
  s << "\n";
  for (const auto& [key, value] : info) s << "info " << key << " = " << value << "\n";
  return s.str();
}

std::string UlogSummary::Json() const {
  lyapcert::Json j;
  j["source"] = source;
  j["version"] = version;
  j["start_timestamp_us"] = start_timestamp_us;
  j["bytes"] = bytes;
  j["messages"] = messages;
  lyapcert::Json list = lyapcert::Json::array();
  for (const UlogTopic& t : topics) {
    lyapcert::Json fields = lyapcert::Json::array();
    for (const UlogField& f : t.fields) fields.push_back({{"name", f.name}, {"type", f.type}});
    list.push_back({{"name", t.name},
                    {"instance", t.instance},
                    {"prefix", t.prefix},
                    {"format", t.format},
                    {"messages", t.messages},
                    {"rate_hz", t.rate_hz},
                    {"first_time", t.first_time},
                    {"last_time", t.last_time},
                    {"has_timestamp", t.has_timestamp},
                    {"fields", fields}});
  }
  j["topics"] = list;
  lyapcert::Json drops = lyapcert::Json::array();
  for (const UlogDropout& d : dropouts) {
    drops.push_back({{"time", d.time}, {"duration", d.duration}, {"offset", d.offset}});
  }
  j["dropouts"] = drops;
  j["log_messages"] = log_messages;
  j["parameters"] = parameters;
  j["appended_parts"] = appended_parts;
  j["cut_messages"] = cut_messages;
  j["unknown_messages"] = unknown_messages;
  lyapcert::Json info_json = lyapcert::Json::object();
  for (const auto& [key, value] : info) info_json[key] = value;
  j["info"] = info_json;
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

std::string UlogDumpJson(const std::string& path) {
  Reader reader(path);
  Json info = Json::array();
  Json messages = Json::array();
  Message m;
  while (reader.Next(&m)) {
    if (std::strchr("IMPQ", m.type) != nullptr) {
      info.push_back(InfoJson(m));
    } else if (m.type != 'B' && m.type != 'F') {
      messages.push_back(MessageJson(reader, m));
    }
  }
  Json j;
  j["version"] = reader.version();
  j["timestamp"] = std::to_string(reader.start_timestamp());
  if (reader.has_flag_bits()) {
    const data::ulog::FlagBits& f = reader.flag_bits();
    Json offsets = Json::array();
    for (std::uint64_t o : f.appended) offsets.push_back(std::to_string(o));
    j["flag_bits"] = {{"compat", std::vector<int>(f.compat, f.compat + 8)},
                      {"incompat", std::vector<int>(f.incompat, f.incompat + 8)},
                      {"appended_offsets", offsets}};
  } else {
    j["flag_bits"] = nullptr;
  }
  Json formats = Json::object();
  for (const auto& [name, format] : reader.formats()) formats[name] = format.text;
  j["formats"] = formats;
  j["info"] = info;
  j["messages"] = messages;
  j["cut_messages"] = reader.cut_messages();
  return j.dump(-1, ' ', false, Json::error_handler_t::replace) + "\n";
}

}  // namespace lyapcert
