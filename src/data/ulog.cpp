// PX4 ULog input: the series a log holds (named topic.field), their
// alignment on the state topic's time stamps, the topics listing and the
// message dump (docs/data.md, "PX4 ULog input").
#include "lyapcert/ulog.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "data/build.h"
#include "data/ulog_reader.h"
#include "data/ulog_table.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"

namespace lyapcert {
namespace data {
namespace {

using ulog::Basic;
using ulog::Leaf;
using ulog::Message;
using ulog::Reader;

// Names listed in a message about a missing topic or field.
constexpr std::size_t kShownNames = 20;
constexpr double kMicro = 1e6;

struct SeriesName {
  std::string topic;
  int instance = 0;
  std::string field;
  bool ok = false;
};

// "topic.field", "topic[i].field" (instance i; "topic[0]" is "topic").
SeriesName ParseName(const std::string& text) {
  SeriesName n;
  const std::size_t dot = text.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == text.size()) return n;
  n.topic = text.substr(0, dot);
  n.field = text.substr(dot + 1);
  if (n.topic.back() == ']') {
    const std::size_t open = n.topic.rfind('[');
    if (open == std::string::npos || open == 0) return n;
    const std::string digits = n.topic.substr(open + 1, n.topic.size() - open - 2);
    int id = -1;
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), id);
    if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() || id < 0 ||
        id > 255) {
      return n;
    }
    n.instance = id;
    n.topic = n.topic.substr(0, open);
  }
  n.ok = true;
  return n;
}

bool ParseConstant(const std::string& text, double* value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *value);
  return ec == std::errc() && ptr == end && std::isfinite(*value);
}

std::string ListNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t k = 0; k < names.size() && k < kShownNames; ++k) {
    out += (k > 0 ? ", '" : "'") + names[k] + "'";
  }
  if (names.size() > kShownNames) {
    out += " and " + std::to_string(names.size() - kShownNames) + " more";
  }
  return out.empty() ? "none" : out;
}

std::string Prefix(const std::string& topic, int instance) {
  return instance == 0 ? topic : topic + "[" + std::to_string(instance) + "]";
}

bool IsString(const Leaf& leaf) { return leaf.type == Basic::kChar && leaf.count > 1; }

// One series being read: its samples (time stamp in µs, value).
struct Series {
  SeriesName name;
  std::string text;
  bool found = false;
  std::vector<std::uint64_t> t;
  std::vector<double> v;
};

struct Binding {
  std::size_t series = 0;
  std::uint32_t offset = 0;
  Basic type = Basic::kFloat;
};

struct Bound {
  std::uint32_t timestamp = 0;
  std::vector<Binding> bindings;
};

// Binds the series of a new subscription ('A' message) to its fields.
void Bind(const Reader& reader, const Message& m, std::vector<Series>* series,
          std::map<std::uint16_t, Bound>* bound, std::vector<std::pair<std::string, int>>* topics) {
  const std::uint16_t id = ulog::DecodeU16(m.payload.data() + 1);
  const ulog::Subscription& sub = *reader.Find(id);
  const std::pair<std::string, int> key(sub.topic, sub.multi_id);
  if (std::find(topics->begin(), topics->end(), key) == topics->end()) topics->push_back(key);
  Bound b;
  for (std::size_t s = 0; s < series->size(); ++s) {
    Series& x = (*series)[s];
    if (x.name.topic != sub.topic || x.name.instance != sub.multi_id) continue;
    const auto& leaves = sub.layout->leaves;
    const auto it = std::find_if(leaves.begin(), leaves.end(),
                                 [&](const Leaf& l) { return l.name == x.name.field; });
    if (it == leaves.end() || IsString(*it)) {
      std::vector<std::string> names;
      for (const Leaf& l : leaves) {
        if (!IsString(l)) names.push_back(l.name);
      }
      reader.Fail(m, "topic '" + Prefix(sub.topic, sub.multi_id) + "' has no " +
                         (it == leaves.end() ? "" : "numeric ") + "field '" + x.name.field +
                         "' (for '" + x.text + "'); its fields: " + ListNames(names));
    }
    if (sub.layout->timestamp < 0) {
      reader.Fail(m, "topic '" + sub.topic + "' has no uint64_t timestamp field to time '" +
                         x.text + "' with");
    }
    x.found = true;
    b.timestamp = sub.layout->leaves[static_cast<std::size_t>(sub.layout->timestamp)].offset;
    b.bindings.push_back({s, it->offset, it->type});
  }
  if (b.bindings.empty()) {
    bound->erase(id);
  } else {
    (*bound)[id] = std::move(b);
  }
}

// The latest sample of `s` at or before each time stamp of `base`, from
// index `first` on.
std::vector<double> Held(const Series& s, const std::vector<std::uint64_t>& base,
                         std::size_t first) {
  std::vector<double> out;
  out.reserve(base.size() - first);
  std::size_t j = 0;
  for (std::size_t i = first; i < base.size(); ++i) {
    while (j + 1 < s.t.size() && s.t[j + 1] <= base[i]) ++j;
    out.push_back(s.v[j]);
  }
  return out;
}

[[noreturn]] void Unknown(const std::string& path, const Series& x,
                          const std::vector<std::pair<std::string, int>>& topics) {
  std::vector<std::string> names;
  std::vector<std::string> instances;
  for (const auto& [topic, instance] : topics) {
    names.push_back(Prefix(topic, instance));
    if (topic == x.name.topic) instances.push_back(Prefix(topic, instance));
  }
  if (!x.name.ok) {
    throw InputError(path, 0, x.text,
                     "not a ULog series name: expected topic.field or topic[i].field; topics: " +
                         ListNames(names));
  }
  if (!instances.empty()) {
    throw InputError(path, 0, x.text,
                     "no instance " + std::to_string(x.name.instance) + " of topic '" +
                         x.name.topic + "'; logged: " + ListNames(instances));
  }
  throw InputError(path, 0, x.text,
                   "no topic '" + x.name.topic + "' in the log; topics: " + ListNames(names));
}

}  // namespace

UlogTable ReadUlogTable(const std::string& path, const std::vector<UlogRequest>& requests) {
  Reader reader(path);
  std::vector<Series> series;
  std::vector<std::size_t> series_of;
  for (const UlogRequest& r : requests) {
    SeriesName n = ParseName(r.name);
    std::size_t s = 0;
    while (s < series.size() &&
           !(series[s].name.ok && n.ok && series[s].name.topic == n.topic &&
             series[s].name.instance == n.instance && series[s].name.field == n.field)) {
      ++s;
    }
    if (s == series.size()) series.push_back({n, r.name, false, {}, {}});
    series_of.push_back(s);
  }
  std::map<std::uint16_t, Bound> bound;
  std::vector<std::pair<std::string, int>> topics;
  const std::size_t base = series_of.at(0);
  Message m;
  while (reader.Next(&m)) {
    if (m.type == 'A') {
      Bind(reader, m, &series, &bound, &topics);
    } else if (m.type == 'R') {
      bound.erase(ulog::DecodeU16(m.payload.data()));
    } else if (m.type == 'D') {
      const auto it = bound.find(ulog::DecodeU16(m.payload.data()));
      if (it == bound.end()) continue;
      const char* data = m.payload.data() + 2;
      const std::uint64_t t = ulog::DecodeU64(data + it->second.timestamp);
      for (const Binding& b : it->second.bindings) {
        Series& x = series[b.series];
        if (!x.t.empty() && (t < x.t.back() || (b.series == base && t == x.t.back()))) {
          reader.Fail(m, "timestamp " + std::to_string(t) + " of '" + x.text +
                             (t == x.t.back() ? "' repeats" : "' goes back from ") +
                             (t == x.t.back() ? "" : std::to_string(x.t.back())) +
                             " (time must increase)");
        }
        x.t.push_back(t);
        x.v.push_back(ulog::DecodeNumber(b.type, data + b.offset));
      }
    }
  }
  UlogTable out;
  out.sha256 = reader.HexDigest();
  for (std::size_t k = 0; k < requests.size(); ++k) {
    const Series& x = series[series_of[k]];
    double value = 0;
    if (!x.found && k > 0 && requests[k].may_be_constant && ParseConstant(x.text, &value)) continue;
    if (!x.found) Unknown(path, x, topics);
    if (x.t.empty()) {
      throw InputError(path, 0, x.text,
                       "topic '" + Prefix(x.name.topic, x.name.instance) +
                           "' is subscribed but has no data messages");
    }
  }
  const std::vector<std::uint64_t>& t = series[base].t;
  std::size_t first = 0;
  for (const Series& x : series) {
    if (!x.found) continue;
    while (first < t.size() && t[first] < x.t.front()) ++first;
  }
  out.base_messages = t.size();
  out.dropped_before = first;
  out.time.reserve(t.size() - first);
  for (std::size_t i = first; i < t.size(); ++i) {
    out.time.push_back(static_cast<double>(t[i]) / kMicro);
  }
  for (std::size_t k = 0; k < requests.size(); ++k) {
    const Series& x = series[series_of[k]];
    double value = 0;
    if (!x.found && ParseConstant(x.text, &value)) {
      out.constants.emplace_back(value);
      out.columns.emplace_back();
      continue;
    }
    out.constants.emplace_back();
    if (series_of[k] == base) {
      out.columns.emplace_back(x.v.begin() + static_cast<std::ptrdiff_t>(first), x.v.end());
    } else {
      out.columns.push_back(Held(x, t, first));
    }
  }
  return out;
}

}  // namespace data
}  // namespace lyapcert
