// lyapcert — PX4 ULog flight logs (.ulg) as input: the topics a log holds
// (`lyapcert topics`) and a dump of every message (the reader's cross-check).
// Reading a log for certification is LoadLog (dataset.h). Naming, alignment
// and limits: docs/data.md, "PX4 ULog input".
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace lyapcert {

/// One value of a topic's messages, flattened: "x", "acceleration[2]",
/// "esc[1].rpm"; `type` is the ULog type of the value ("float", "uint64_t",
/// "char[10]" for a string).
struct UlogField {
  std::string name;
  std::string type;
};

/// One logged topic instance (a subscription of the log).
struct UlogTopic {
  std::string name;  ///< PX4's topic name, e.g. vehicle_local_position
  int instance = 0;  ///< the multi-instance id (multi_id)
  /// Prefix of its series names: `name` for instance 0 (`name[0]` is
  /// accepted too), `name[i]` for instance i > 0.
  std::string prefix;
  std::string format;             ///< the format (message type) it is logged with
  std::vector<UlogField> fields;  ///< padding left out
  std::size_t messages = 0;
  double first_time = 0;  ///< seconds (the topic's timestamp field, µs / 10⁶)
  double last_time = 0;
  double rate_hz = 0;          ///< (messages − 1) / (last − first); 0 below two messages
  bool has_timestamp = false;  ///< a top-level uint64_t timestamp field
};

/// A dropout message: the logger lost `duration` seconds of data.
struct UlogDropout {
  double time = 0;  ///< the latest timestamp logged before it, seconds
  double duration = 0;
  std::uint64_t offset = 0;  ///< byte offset of the message
};

/// What a ULog file holds (ReadUlogSummary).
struct UlogSummary {
  std::string source;
  int version = 0;
  std::uint64_t start_timestamp_us = 0;
  std::uint64_t bytes = 0;
  std::size_t messages = 0;
  std::vector<UlogTopic> topics;  ///< in order of first subscription
  std::vector<UlogDropout> dropouts;
  std::size_t log_messages = 0;  ///< logged strings ('L' and 'C')
  std::size_t parameters = 0;
  std::size_t appended_parts = 0;  ///< parts of appended data (flag bits)
  std::size_t cut_messages = 0;    ///< messages cut off where appended data begins
  std::size_t unknown_messages = 0;
  /// Info messages ('I'), key → value as text (shortened).
  std::vector<std::pair<std::string, std::string>> info;

  /// The listing of `lyapcert topics`: topics, fields with types, message
  /// counts, rates, dropouts.
  [[nodiscard]] std::string Text() const;
  /// The same as JSON.
  [[nodiscard]] std::string Json() const;
};

/// Reads a ULog file once (streaming). Throws InputError naming the file
/// and the byte offset and message number for malformed input.
[[nodiscard]] UlogSummary ReadUlogSummary(const std::string& path);

/// Every message of a ULog file as JSON (header, flag bits, formats, info,
/// parameters, and each data-section message with every field), for the
/// cross-check against an independent reader (tests/ulog). Diagnostic:
/// memory follows the file size.
[[nodiscard]] std::string UlogDumpJson(const std::string& path);

/// True if `path` is read as a ULog file by LoadLog: a regular file that
/// starts with the ULog magic bytes, or (any file) named *.ulg.
[[nodiscard]] bool IsUlogFile(const std::string& path);

}  // namespace lyapcert
