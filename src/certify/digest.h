// The certificate digest (docs/certificate.md): SHA-256 over the canonical
// form of the fields a verdict rests on. It detects a certificate edited
// after it was issued; it does not say who issued it (anyone can recompute
// it), which only a signature could.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace lyapcert::certify {

/// The fields the digest covers, as JSON pointers. A field that is absent is
/// left out of the canonical form, so a field added here (e.g. "/input_gain"
/// of schema 2) covers certificates that carry it without changing the
/// digest of those that do not — and adding it to a certificate afterwards
/// is an alteration.
[[nodiscard]] const std::vector<std::string>& DigestFields();

/// The canonical form of one field: its pointer, a newline, the value as
/// compact JSON (nlohmann's dump: object keys sorted, numbers shortest
/// round-trip), a newline. Empty if the field is absent.
[[nodiscard]] std::string CanonicalField(const nlohmann::json& doc, const std::string& pointer);

/// The concatenated canonical forms of `fields`, in their order.
[[nodiscard]] std::string CanonicalContent(const nlohmann::json& doc,
                                           const std::vector<std::string>& fields = DigestFields());

/// Sets doc["digest"] = {"algorithm": "sha256", "value": hex SHA-256 of
/// CanonicalContent, "fields": {pointer: hex SHA-256 of CanonicalField}}.
/// The per-field hashes let a reader name what was altered.
void StampDigest(nlohmann::json& doc);

/// Throws InputError naming `path` and the altered fields if doc's content
/// no longer matches its digest, or if the digest is missing or malformed.
void CheckDigest(const nlohmann::json& doc, const std::string& path);

}  // namespace lyapcert::certify
