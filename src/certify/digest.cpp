#include "certify/digest.h"

#include "data/sha256.h"
#include "lyapcert/error.h"

namespace lyapcert::certify {
namespace {

using nlohmann::json;

std::string Hash(const std::string& bytes) {
  data::Sha256 h;
  h.Update(bytes.data(), bytes.size());
  return h.HexDigest();
}

}  // namespace

const std::vector<std::string>& DigestFields() {
  // Everything `verify` and `report` read from the file, and what the
  // certificate claims, including the input model of schema 2.
  static const std::vector<std::string> fields = {"/schema_version",
                                                  "/version",
                                                  "/verdict",
                                                  "/method",
                                                  "/dimension",
                                                  "/axes",
                                                  "/Q",
                                                  "/lambda",
                                                  "/level",
                                                  "/epsilon",
                                                  "/input_sha256",
                                                  "/options/verify",
                                                  "/options/columns",
                                                  "/options/load",
                                                  "/input_model/inputs",
                                                  "/input_model/B"};
  return fields;
}

std::string CanonicalField(const json& doc, const std::string& pointer) {
  const json::json_pointer p(pointer);
  if (!doc.contains(p)) return {};
  return pointer + "\n" + doc.at(p).dump() + "\n";
}

std::string CanonicalContent(const json& doc, const std::vector<std::string>& fields) {
  std::string out;
  for (const std::string& f : fields) out += CanonicalField(doc, f);
  return out;
}

void StampDigest(json& doc) {
  doc.erase("digest");
  json per_field = json::object();
  for (const std::string& f : DigestFields()) {
    const std::string c = CanonicalField(doc, f);
    if (!c.empty()) per_field[f] = Hash(c);
  }
  doc["digest"] = {
      {"algorithm", "sha256"}, {"value", Hash(CanonicalContent(doc))}, {"fields", per_field}};
}

void CheckDigest(const json& doc, const std::string& path) {
  const auto bad = [&](const std::string& what) { throw InputError(path, 0, "digest", what); };
  const auto it = doc.find("digest");
  if (it == doc.end()) {
    bad("missing: the certificate cannot be checked for alteration (re-issue it with certify)");
  }
  const json& d = *it;
  if (!d.is_object() || !d.contains("algorithm") || d["algorithm"] != "sha256" ||
      !d.contains("value") || !d["value"].is_string() || !d.contains("fields") ||
      !d["fields"].is_object()) {
    bad("malformed: expected {\"algorithm\": \"sha256\", \"value\": ..., \"fields\": {...}}");
  }
  std::string altered;
  for (const std::string& f : DigestFields()) {
    const std::string c = CanonicalField(doc, f);
    const auto recorded = d["fields"].find(f);
    const bool match = c.empty() ? recorded == d["fields"].end()
                                 : recorded != d["fields"].end() && *recorded == Hash(c);
    if (!match) altered += (altered.empty() ? "" : ", ") + f.substr(1);
  }
  if (!altered.empty()) {
    const bool one = altered.find(',') == std::string::npos;
    throw InputError(path, 0, "",
                     "certificate altered since it was issued: " + altered +
                         (one ? " no longer matches its digest" : " no longer match their digest"));
  }
  if (d["value"] != Hash(CanonicalContent(doc))) {
    throw InputError(path, 0, "",
                     "certificate altered since it was issued: the digest's value no longer "
                     "matches its content");
  }
}

}  // namespace lyapcert::certify
