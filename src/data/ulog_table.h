// Series of a ULog file aligned on one topic's time stamps (zero-order
// hold), shared by LoadLog and the monitor's ULog source.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace lyapcert::data {

struct UlogRequest {
  std::string name;              // topic.field, topic[i].field
  bool may_be_constant = false;  // a number that names no series is a constant
};

struct UlogTable {
  std::vector<double> time;  // seconds: the first request's topic's timestamps
  // One per request: its values at `time` (the latest sample at or before
  // each time stamp), or a constant.
  std::vector<std::vector<double>> columns;
  std::vector<std::optional<double>> constants;
  std::size_t base_messages = 0;   // messages of the first request's topic
  std::size_t dropped_before = 0;  // of them, before the first sample of another series
  std::string sha256;              // of the file's bytes
};

// Reads the series named by `requests` (requests[0] defines the time
// axis). Throws InputError for malformed files and unknown names (listing
// the topics or fields that exist).
UlogTable ReadUlogTable(const std::string& path, const std::vector<UlogRequest>& requests);

}  // namespace lyapcert::data
