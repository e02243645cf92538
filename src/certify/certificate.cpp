// The certificate file: JSON via nlohmann (kept out of the public headers).
#include "lyapcert/certificate.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "certify/digest.h"
#include "certify/json_read.h"
#include "lyapcert/error.h"
#include "lyapcert/version.h"

namespace lyapcert {
namespace {

using nlohmann::json;

// JSON has no Inf/NaN: non-finite figures are written as null.
json Num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json Matrix(const Eigen::MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(Num(m(i, j)));
    rows.push_back(std::move(row));
  }
  return rows;
}

json Strings(const std::vector<std::string>& v) { return json(v); }

json VerifyOptionsJson(const VerifyOptions& o) {
  return {{"violation_budget", o.violation_budget},
          {"confidence", o.confidence},
          {"max_bound_ratio", o.max_bound_ratio},
          {"max_condition", o.max_condition},
          {"min_signal_to_noise", o.min_signal_to_noise},
          {"max_violation_bound", o.max_violation_bound},
          {"floor_sigmas", o.floor_sigmas},
          {"clean_sigmas", o.clean_sigmas},
          {"growth_factor", o.growth_factor}};
}

json InputModelJson(const CertifyResult& r) {
  const InputModel& in = r.input;
  json identified = json::array();
  for (bool b : in.identified) identified.push_back(b);
  const Eigen::MatrixXd g =
      r.q.rows() == in.gain.rows() ? Eigen::MatrixXd(r.q * in.gain) : Eigen::MatrixXd(in.gain);
  return {{"inputs", in.names},
          {"B", Matrix(in.gain)},
          {"G", Matrix(g)},
          {"identified", identified},
          {"error_per_unit_input", Matrix(ErrorPerUnitInput(r.q, in.gain, r.lambda))},
          {"acceleration_residual_rms", Num(in.residual_rms)},
          {"acceleration_residual_rms_without_input", Num(in.residual_rms_without_input)},
          {"explained_share", Num(r.verification.input_explained_share)}};
}

json EvidenceJson(const Verification& v) {
  const GrowthEvidence& g = v.growth;
  return {{"noise_level", Num(v.noise_level)},
          {"effective_samples", Num(v.effective_samples)},
          {"effective_violations", Num(v.effective_violations)},
          {"clean_samples", v.clean_samples},
          {"correlation_samples", Num(v.correlation_samples)},
          {"lambda_level", Num(v.lambda_level)},
          {"growth",
           {{"start_time", Num(g.start_time)},
            {"peak_time", Num(g.peak_time)},
            {"factor", Num(g.factor)},
            {"explained", Num(g.explained)},
            {"recovered", g.recovered},
            {"decisive", g.decisive},
            {"orbit", g.orbit}}}};
}

// What the certificate claims: the verdict and why, and V̇ + λV ≤ ε = λ·level
// outside {V ≤ level} (docs/certificate.md, the first rows of the table).
void PutClaim(const CertifyResult& r, json& doc) {
  const Verification& v = r.verification;
  doc["schema_version"] = kSchemaVersion;
  doc["version"] = kVersion;
  doc["certified"] = r.verdict == Verdict::kCertified;
  doc["verdict"] = std::string(to_string(r.verdict));
  doc["reason"] = v.reason;
  doc["method"] = std::string(to_string(r.method));
  doc["lambda"] = Num(r.lambda);
  doc["lambda_max"] = Num(v.lambda_max);
  doc["epsilon"] = Num(v.epsilon);
  doc["epsilon_max"] = Num(v.epsilon_max);
  doc["epsilon_quantiles"] = {
      {"q50", Num(v.epsilon_q50)}, {"q90", Num(v.epsilon_q90)}, {"q99", Num(v.epsilon_q99)}};
  doc["level"] = Num(v.level);
  doc["v_max"] = Num(v.v_max);
}

// The state ξ = [e_1..e_m, ė_1..ė_m] and V = ξᵀQξ on it: Q = L Lᵀ, cond(Q)
// in unit-RMS coordinates.
void PutState(const CertifyResult& r, const Dataset& data, json& doc) {
  doc["dimension"] = data.dimension();
  doc["axes"] = Strings(data.axes);
  std::vector<std::string> state;
  for (const auto& a : data.axes) state.push_back("e_" + a);
  for (const auto& a : data.axes) state.push_back("de_" + a);
  doc["state"] = state;
  doc["Q"] = Matrix(r.q);
  doc["L"] = Matrix(r.l);
  doc["condition_number"] = Num(r.verification.condition_scaled);
}

json ViolationsJson(const Verification& v) {
  json worst = json::array();
  for (const auto& w : v.worst) {
    worst.push_back({{"time", Num(w.time)}, {"V", Num(w.V)}, {"excess", Num(w.excess)}});
  }
  return {{"count", v.violations}, {"samples_outside", v.samples_outside}, {"worst", worst}};
}

json ConfidenceJson(const Verification& v, const VerifyOptions& o) {
  return {{"level", v.confidence},
          {"violation_rate_upper", Num(v.violation_rate_upper)},
          {"effective_samples", Num(v.effective_samples)},
          {"statement", ConfidenceStatement(v, o)}};
}

json UltimateBoundJson(const Verification& v) {
  json bounds = json::array();
  for (const auto& a : v.axes) {
    bounds.push_back({{"axis", a.name},
                      {"bound", Num(a.ultimate_bound)},
                      {"max_abs_error", Num(a.max_abs_error)},
                      {"ratio", Num(a.bound_ratio)},
                      {"noise_std", Num(a.noise_std)},
                      {"signal_to_noise", Num(a.signal_to_noise)},
                      {"verdict", std::string(to_string(a.verdict))}});
  }
  return bounds;
}

json LearningJson(const CertifyResult& r) {
  json runs = json::array();
  for (const auto& run : r.learning.runs) {
    json loss = json::array();
    for (double x : run.loss) loss.push_back(Num(x));
    runs.push_back({{"seed", run.seed},
                    {"accepted", run.accepted},
                    {"diverged", run.diverged},
                    {"loss", loss}});
  }
  return {{"best_run", r.best_run}, {"runs", runs}};
}

// The convex cross-check: its optimum at the training rate, the learner's
// loss against it, and the dual witness.
json ConvexJson(const CertifyResult& r) {
  const ConvexCrossCheck& c = r.convex;
  json witness = json::array();
  for (const auto& w : c.witness) {
    witness.push_back({{"begin", Num(w.begin)}, {"end", Num(w.end)}, {"weight", Num(w.weight)}});
  }
  return {{"status", std::string(to_string(c.status))},
          {"message", c.message},
          {"lambda", Num(r.lambda_train)},
          {"epsilon", Num(c.epsilon_scaled)},
          {"gap", Num(c.gap_scaled)},
          {"Q", Matrix(c.q)},
          {"lambda_max", Num(c.lambda_max)},
          {"hinge_loss", Num(c.hinge_loss)},
          {"hinge_status", std::string(to_string(c.hinge_status))},
          {"hinge_optimum", Num(c.hinge_optimum)},
          {"hinge_learned", Num(c.hinge_learned)},
          {"lambda_strict", Num(c.lambda_strict)},
          {"witness_bound", Num(c.witness_bound)},
          {"witness", witness}};
}

json LearnerOptionsJson(const NeuralOptions& o) {
  return {{"hidden", o.hidden},
          {"epochs", o.epochs},
          {"optimizer", o.optimizer == Optimizer::kAdam ? "adam" : "gd"},
          {"learning_rate", o.learning_rate},
          {"gamma", o.gamma},
          {"restarts", o.restarts},
          {"network_samples", o.network_samples},
          {"max_condition", o.max_condition}};
}

json LearnerOptionsJson(const PaperOptions& o) {
  return {{"hidden", o.hidden}, {"epochs", o.epochs}, {"learning_rate", o.learning_rate},
          {"gamma", o.gamma},   {"lambda", o.lambda}, {"max_restarts", o.max_restarts}};
}

json ColumnsJson(const ColumnSpec& c) {
  return {{"time", c.time},
          {"reference", c.reference},
          {"state", c.state},
          {"error", c.error},
          {"error_rate", c.error_rate},
          {"error_accel", c.error_accel},
          {"reference_rate", c.reference_rate},
          {"reference_accel", c.reference_accel},
          {"input", c.input}};
}

json Optional(const std::optional<double>& x) { return x ? json(*x) : json(nullptr); }

json LoadOptionsJson(const LoadOptions& l) {
  return {{"delimiter", l.delimiter ? std::string(1, l.delimiter) : std::string()},
          {"smooth_seconds", Optional(l.smooth_seconds)},
          {"from", Optional(l.from)},
          {"to", Optional(l.to)},
          {"skip_bad_rows", l.skip_bad_rows},
          {"allow_extra_fields", l.allow_extra_fields},
          {"gap_factor", l.gap_factor},
          {"resolution", l.resolution}};
}

// Every option that affects the result; the columns and the load options
// when the data came from a file read with them.
json OptionsJson(const CertifyOptions& o, const ColumnSpec* columns, const LoadOptions* load) {
  json options;
  options["method"] = std::string(to_string(o.method));
  options["lambda"] = Optional(o.lambda);
  options["neural"] = LearnerOptionsJson(o.neural);
  options["paper"] = LearnerOptionsJson(o.paper);
  options["cross_check"] = o.cross_check;
  options["convex"] = {{"max_condition", o.convex.max_condition},
                       {"tolerance", o.convex.tolerance},
                       {"max_iterations", o.convex.max_iterations}};
  options["verify"] = VerifyOptionsJson(o.verify);
  if (columns) options["columns"] = ColumnsJson(*columns);
  if (load) options["load"] = LoadOptionsJson(*load);
  return options;
}

json InputJson(const Dataset& data) {
  json input;
  input["file"] = data.source;
  input["sha256"] = data.input_sha256;
  input["rows_read"] = data.rows_read;
  input["rows_skipped"] = data.rows_skipped;
  input["rows_outside_window"] = data.rows_outside_window;
  input["segments"] = data.segments.size();
  input["smoothing_window"] = Num(data.smoothing_window);
  json windows = json::array();
  for (const double w : data.axis_windows) windows.push_back(Num(w));
  input["axis_windows"] = windows;
  input["time_span"] = data.samples() > 0
                           ? json::array({Num(data.time[0]), Num(data.time[data.samples() - 1])})
                           : json::array();
  return input;
}

// May differ between runs; outside the digest.
json RunInfoJson(const CertifyTimings& t) {
  return {{"timings",
           {{"learn", t.learn_seconds}, {"verify", t.verify_seconds}, {"total", t.total_seconds}}},
          {"threads", t.threads}};
}

[[noreturn]] void Bad(const std::string& path, const std::string& field, const std::string& what) {
  throw InputError(path, 0, field, what);
}

const json& Field(const json& doc, const std::string& path, const char* name) {
  auto it = doc.find(name);
  if (it == doc.end()) Bad(path, name, "missing field in certificate");
  return *it;
}

double GetNumber(const json& doc, const std::string& path, const char* name) {
  const json& f = Field(doc, path, name);
  if (!f.is_number()) Bad(path, name, "expected a number, got " + f.dump());
  return f.get<double>();
}

Eigen::MatrixXd GetMatrix(const json& doc, const std::string& path, const char* name, int n) {
  const json& f = Field(doc, path, name);
  if (!f.is_array() || static_cast<int>(f.size()) != n) {
    Bad(path, name, "expected a " + std::to_string(n) + "x" + std::to_string(n) + " array");
  }
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n; ++i) {
    const json& row = f[static_cast<std::size_t>(i)];
    if (!row.is_array() || static_cast<int>(row.size()) != n) {
      Bad(path, name, "row " + std::to_string(i) + " is not an array of " + std::to_string(n));
    }
    for (int j = 0; j < n; ++j) {
      const json& x = row[static_cast<std::size_t>(j)];
      if (!x.is_number())
        Bad(path, name,
            "entry (" + std::to_string(i) + "," + std::to_string(j) + ") is not a number");
      m(i, j) = x.get<double>();
    }
  }
  return m;
}

std::vector<std::string> GetStrings(const json& doc, const char* name) {
  std::vector<std::string> out;
  auto it = doc.find(name);
  if (it == doc.end() || !it->is_array()) return out;
  for (const auto& x : *it) {
    if (x.is_string()) out.push_back(x.get<std::string>());
  }
  return out;
}

}  // namespace

std::string CertificateJson(const CertifyResult& r, const Dataset& data, const CertifyOptions& o,
                            const ColumnSpec* columns, const LoadOptions* load) {
  const Verification& v = r.verification;
  json doc;
  PutClaim(r, doc);
  PutState(r, data, doc);
  doc["samples"] = v.samples;
  doc["violation_rate"] = Num(v.violation_rate);
  doc["violations"] = ViolationsJson(v);
  doc["confidence"] = ConfidenceJson(v, o.verify);
  doc["input_model"] = InputModelJson(r);
  doc["evidence"] = EvidenceJson(v);
  doc["ultimate_bound"] = UltimateBoundJson(v);
  if (!r.learning.runs.empty()) doc["learning"] = LearningJson(r);
  if (r.convex.status != ConvexStatus::kNotRun) doc["convex"] = ConvexJson(r);
  doc["lambda_train"] = Num(r.lambda_train);
  doc["notes"] = r.notes;
  doc["seed"] = o.seed;
  doc["options"] = OptionsJson(o, columns, load);
  doc["input"] = InputJson(data);
  doc["input_sha256"] = data.input_sha256;
  doc["run_info"] = RunInfoJson(r.timings);
  // Stamped on the document as a reader will parse it back.
  doc = json::parse(doc.dump());
  certify::StampDigest(doc);
  return doc.dump(2) + "\n";
}

namespace certify {

// The verifier's thresholds, columns and load options as recorded (any may
// be missing: defaults then).
void ReadRecordedOptions(const json& doc, StoredCertificate* stored) {
  StoredCertificate& c = *stored;
  if (doc.contains("options") && doc["options"].is_object()) {
    const json& o = doc["options"];
    if (o.contains("verify") && o["verify"].is_object()) {
      const json& v = o["verify"];
      const auto get = [&](const char* k, double& x) {
        if (v.contains(k) && v[k].is_number()) x = v[k].get<double>();
      };
      get("violation_budget", c.verify.violation_budget);
      get("confidence", c.verify.confidence);
      get("max_bound_ratio", c.verify.max_bound_ratio);
      get("max_condition", c.verify.max_condition);
      get("min_signal_to_noise", c.verify.min_signal_to_noise);
      get("max_violation_bound", c.verify.max_violation_bound);
      get("floor_sigmas", c.verify.floor_sigmas);
      get("clean_sigmas", c.verify.clean_sigmas);
      get("growth_factor", c.verify.growth_factor);
    }
    if (o.contains("columns") && o["columns"].is_object()) {
      const json& col = o["columns"];
      if (col.contains("time") && col["time"].is_string())
        c.columns.time = col["time"].get<std::string>();
      c.columns.reference = GetStrings(col, "reference");
      c.columns.state = GetStrings(col, "state");
      c.columns.error = GetStrings(col, "error");
      c.columns.error_rate = GetStrings(col, "error_rate");
      c.columns.error_accel = GetStrings(col, "error_accel");
      c.columns.reference_rate = GetStrings(col, "reference_rate");
      c.columns.reference_accel = GetStrings(col, "reference_accel");
      c.columns.input = GetStrings(col, "input");
    }
    if (o.contains("load") && o["load"].is_object()) {
      const json& l = o["load"];
      if (l.contains("delimiter") && l["delimiter"].is_string() &&
          !l["delimiter"].get<std::string>().empty()) {
        c.load.delimiter = l["delimiter"].get<std::string>()[0];
      }
      if (l.contains("smooth_seconds") && l["smooth_seconds"].is_number()) {
        c.load.smooth_seconds = l["smooth_seconds"].get<double>();
      }
      if (l.contains("skip_bad_rows") && l["skip_bad_rows"].is_boolean()) {
        c.load.skip_bad_rows = l["skip_bad_rows"].get<bool>();
      }
      if (l.contains("allow_extra_fields") && l["allow_extra_fields"].is_boolean()) {
        c.load.allow_extra_fields = l["allow_extra_fields"].get<bool>();
      }
      if (l.contains("gap_factor") && l["gap_factor"].is_number())
        c.load.gap_factor = l["gap_factor"].get<double>();
      if (l.contains("resolution") && l["resolution"].is_array()) {
        for (const json& q : l["resolution"]) {
          if (q.is_number()) c.load.resolution.push_back(q.get<double>());
        }
      }
    }
  }
}

// `path` names the document in messages (a file, or "<certificate>").
StoredCertificate ParseCertificate(std::string text, const std::string& path) {
  StoredCertificate c;
  c.json = std::move(text);
  const json doc = ParseLocated(c.json, path);
  if (!doc.is_object()) Bad(path, "", "not a JSON object");
  c.schema_version = static_cast<int>(
      CheckedInteger(Field(doc, path, "schema_version"), path, "schema_version", 0, 1 << 30));
  if (c.schema_version != kSchemaVersion && c.schema_version != 1) {
    Bad(path, "schema_version",
        "certificate has schema_version " + std::to_string(c.schema_version) + "; this lyapcert (" +
            kVersion + ") reads versions 1 and " + std::to_string(kSchemaVersion));
  }
  // Schema 1 predates the digest: such a file is read (without an input),
  // and cannot be checked for alteration.
  if (c.schema_version >= 2) CheckDigest(doc, path);
  if (doc.contains("version") && doc["version"].is_string())
    c.version = doc["version"].get<std::string>();
  if (doc.contains("method") && doc["method"].is_string())
    c.method = doc["method"].get<std::string>();
  const json& verdict = Field(doc, path, "verdict");
  if (!verdict.is_string()) Bad(path, "verdict", "expected a string");
  try {
    c.verdict = VerdictFromString(verdict.get<std::string>());
  } catch (const InputError&) {
    Bad(path, "verdict", "unknown verdict " + verdict.dump());
  }
  // Up to 256 axes: far above any log, and Q (n² doubles, allocated before
  // its rows are checked) stays at 2 MB.
  const int n =
      static_cast<int>(CheckedInteger(Field(doc, path, "dimension"), path, "dimension", 2, 512));
  if (n % 2 != 0) Bad(path, "dimension", "expected an even integer >= 2, got " + std::to_string(n));
  c.lambda = GetNumber(doc, path, "lambda");
  if (!(c.lambda >= 0)) Bad(path, "lambda", "must be >= 0");
  if (doc.contains("epsilon") && doc["epsilon"].is_number())
    c.epsilon = doc["epsilon"].get<double>();
  if (doc.contains("level") && doc["level"].is_number()) c.level = doc["level"].get<double>();
  c.q = GetMatrix(doc, path, "Q", n);
  c.axes = GetStrings(doc, "axes");
  if (static_cast<int>(c.axes.size()) * 2 != n) {
    Bad(path, "axes", "expected " + std::to_string(n / 2) + " axis names");
  }
  if (c.schema_version >= 2 && doc.contains("input_model") && doc["input_model"].is_object()) {
    const json& im = doc["input_model"];
    c.input_names = GetStrings(im, "inputs");
    const auto p = static_cast<int>(c.input_names.size());
    if (p > 0) {
      const json& b = Field(im, path, "B");
      if (!b.is_array() || static_cast<int>(b.size()) != n) {
        Bad(path, "input_model.B",
            "expected an " + std::to_string(n) + "x" + std::to_string(p) + " array");
      }
      c.input_gain.resize(n, p);
      for (int i = 0; i < n; ++i) {
        const json& row = b[static_cast<std::size_t>(i)];
        if (!row.is_array() || static_cast<int>(row.size()) != p) {
          Bad(path, "input_model.B",
              "row " + std::to_string(i) + " is not an array of " + std::to_string(p));
        }
        for (int j = 0; j < p; ++j) {
          const json& x = row[static_cast<std::size_t>(j)];
          if (!x.is_number()) Bad(path, "input_model.B", "entry is not a number");
          c.input_gain(i, j) = x.get<double>();
        }
      }
    } else {
      c.input_gain.resize(n, 0);
    }
  }
  if (doc.contains("input_sha256") && doc["input_sha256"].is_string()) {
    c.input_sha256 = doc["input_sha256"].get<std::string>();
  }
  ReadRecordedOptions(doc, &c);
  return c;
}

}  // namespace certify

StoredCertificate ReadCertificate(const std::string& path) {
  return certify::ParseCertificate(certify::ReadBounded(path), path);
}

StoredCertificate ParseCertificate(std::string document, const std::string& source) {
  return certify::ParseCertificate(std::move(document), source);
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir)) throw InputError(path, 0, "", "directory does not exist");
  fs::path tmp_name = target.filename();
  tmp_name += ".tmp." + std::to_string(::getpid());
  const std::string tmp = (dir / tmp_name).string();
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, 0, "", "cannot write (permission denied?)");
    out << content;
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw InputError(path, 0, "", "write failed (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path, 0, "", "cannot replace file: " + ec.message());
  }
}

}  // namespace lyapcert
