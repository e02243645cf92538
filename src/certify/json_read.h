// Checked reads of a certificate's JSON: every failure is an InputError that
// names the file and, where the text is at fault, the line and column.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "lyapcert/certificate.h"

namespace lyapcert::certify {

/// Largest certificate file read (a 12-dimensional certificate with every
/// training loss is ~100 kB).
inline constexpr std::size_t kMaxCertificateBytes = std::size_t{64} << 20;
/// Deepest nesting of arrays and objects accepted (a certificate nests 4).
inline constexpr int kMaxJsonDepth = 64;

/// Reads a whole file of at most kMaxCertificateBytes (streamed: a device or
/// pipe that never ends is cut off at the bound with an error).
[[nodiscard]] std::string ReadBounded(const std::string& path);

/// Parses JSON text; a syntax error, a number out of double range (1e400) or
/// nesting deeper than kMaxJsonDepth throws InputError(path, line, "",
/// "column C: ...").
[[nodiscard]] nlohmann::json ParseLocated(const std::string& text, const std::string& path);

/// The one certificate reader: parses and validates certificate JSON
/// (ReadCertificate reads a file with it; the report reads the document it
/// draws with it). `path` names the document in messages.
[[nodiscard]] StoredCertificate ParseCertificate(std::string text, const std::string& path);

/// An integer field within [lo, hi]: a number with a fractional part, a float,
/// a value out of range or one beyond 64 bits is an InputError naming it.
[[nodiscard]] std::int64_t CheckedInteger(const nlohmann::json& value, const std::string& path,
                                          const std::string& field, std::int64_t lo,
                                          std::int64_t hi);

}  // namespace lyapcert::certify
