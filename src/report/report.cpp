// The HTML report and the static figures (docs/report.md).
//
// The page is web/src/template.html with the chart library, the page's own
// JS/CSS (all embedded in the binary, report/assets.h), the certificate JSON
// (unchanged) and the plotted series (decimated here) pasted in. The figures
// are drawn by web/src/charts.js in the browser, and by the same file under
// Node.js for `WritePlots`.
#include "lyapcert/report.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>
#include <string_view>

#include "certify/json_read.h"
#include "lyapcert/certificate.h"
#include "lyapcert/error.h"
#include "lyapcert/input_model.h"
#include "lyapcert/reverify.h"
#include "lyapcert/verify.h"
#include "lyapcert/version.h"
#include "report/assets.h"
#include "report/decimate.h"

extern char** environ;  // POSIX, for posix_spawn

namespace lyapcert {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kCertificateLabel = "<certificate>";

// The numbers of the certificate the plotted series depend on.
struct CertificateView {
  Eigen::MatrixXd q;
  Eigen::MatrixXd gain;  // the stored input gain laid out for the data's inputs
  double lambda = 0;
  double level = 0;
  double epsilon = 0;
};

// The certificate as the one reader reads it (certify::ParseCertificate),
// checked against the data it is drawn on.
CertificateView ParseCertificate(const std::string& text, const Dataset& data) {
  const StoredCertificate stored = certify::ParseCertificate(text, kCertificateLabel);
  const int n = data.dimension();
  if (stored.q.rows() != n) {
    throw InputError(
        kCertificateLabel, 0, "Q",
        std::to_string(stored.q.rows()) + " rows, but the data has dimension " + std::to_string(n));
  }
  if (stored.axes != data.axes) {
    std::string got, want;
    for (const auto& a : stored.axes) got += (got.empty() ? "" : ",") + a;
    for (const auto& a : data.axes) want += (want.empty() ? "" : ",") + a;
    throw InputError(kCertificateLabel, 0, "axes",
                     "certificate axes [" + got + "] differ from the data's [" + want + "]");
  }
  CertificateView c;
  c.q = stored.q;
  c.lambda = stored.lambda;
  c.level = stored.level;
  c.epsilon = stored.epsilon;
  // Schema 2: the input gain B (n x p), by input name.
  c.gain = stored.input_names.empty() ? Eigen::MatrixXd::Zero(n, data.input.cols())
                                      : GainForInputs(data, stored.input_names, stored.input_gain);
  return c;
}

// --- a compact JSON writer for the plotted series ------------------------

class Writer {
 public:
  void Raw(std::string_view s) { out_ += s; }
  void Number(double x, int precision) {
    if (!std::isfinite(x)) {
      out_ += "null";
      return;
    }
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof(buf), x, std::chars_format::general, precision);
    out_.append(buf, r.ptr);
  }
  // The shortest text that reads back as x.
  void Exact(double x) {
    if (!std::isfinite(x)) {
      out_ += "null";
      return;
    }
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof(buf), x);
    out_.append(buf, r.ptr);
  }
  void Integer(long long x) { out_ += std::to_string(x); }
  void String(const std::string& s) { out_ += json(s).dump(); }
  void Key(const char* k) {
    out_ += '"';
    out_ += k;
    out_ += "\":";
  }
  // Values at the given sample indexes: [v_i0, v_i1, ...].
  template <typename F>
  void Array(const std::vector<Eigen::Index>& idx, F value, int precision) {
    out_ += '[';
    for (std::size_t j = 0; j < idx.size(); ++j) {
      if (j) out_ += ',';
      Number(value(idx[j]), precision);
    }
    out_ += ']';
  }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

// The verifier's verdict on this log (ReportOptions::verification): what the
// page shows instead of the file's verdict.
void WriteVerification(Writer& w, const Reverification& r) {
  const Verification& v = r.verification;
  w.Raw("{");
  w.Key("verdict");
  w.String(std::string(to_string(v.verdict)));
  w.Raw(",");
  w.Key("holds");
  w.Raw(r.holds() ? "true" : "false");
  w.Raw(",");
  w.Key("reason");
  w.String(v.reason);
  w.Raw(",");
  w.Key("issued_verdict");
  w.String(std::string(to_string(r.issued_verdict)));
  w.Raw(",");
  w.Key("level");
  w.Exact(v.level);
  w.Raw(",");
  w.Key("violations");
  w.Integer(static_cast<long long>(v.violations));
  w.Raw(",");
  w.Key("samples_outside");
  w.Integer(static_cast<long long>(v.samples_outside));
  w.Raw(",");
  w.Key("violation_rate_upper");
  w.Exact(v.violation_rate_upper);
  w.Raw(",");
  w.Key("axes");
  w.Raw("[");
  for (std::size_t k = 0; k < v.axes.size(); ++k) {
    const AxisEvidence& a = v.axes[k];
    if (k) w.Raw(",");
    w.Raw("{");
    w.Key("axis");
    w.String(a.name);
    w.Raw(",");
    w.Key("bound");
    w.Exact(a.ultimate_bound);
    w.Raw(",");
    w.Key("max_abs_error");
    w.Exact(a.max_abs_error);
    w.Raw(",");
    w.Key("verdict");
    w.String(std::string(to_string(a.verdict)));
    w.Raw("}");
  }
  w.Raw("],");
  const VerifyOptions& t = r.thresholds;
  w.Key("thresholds");
  w.Raw("{");
  const std::pair<const char*, double> numbers[] = {{"violation_budget", t.violation_budget},
                                                    {"confidence", t.confidence},
                                                    {"max_violation_bound", t.max_violation_bound},
                                                    {"max_bound_ratio", t.max_bound_ratio},
                                                    {"max_condition", t.max_condition},
                                                    {"min_signal_to_noise", t.min_signal_to_noise}};
  for (std::size_t i = 0; i < std::size(numbers); ++i) {
    if (i) w.Raw(",");
    w.Key(numbers[i].first);
    w.Exact(numbers[i].second);
  }
  w.Raw("},");
  w.Key("threshold_differences");
  w.Raw("[");
  for (std::size_t i = 0; i < r.threshold_differences.size(); ++i) {
    if (i) w.Raw(",");
    w.String(r.threshold_differences[i]);
  }
  w.Raw("]}");
}

// Time stamps need more digits than values: a 1e6-sample log at 1 kHz has
// t ≈ 1000.000 with 1e-3 steps.
constexpr int kTimeDigits = 10;
constexpr int kValueDigits = 6;

// The plotted series as one JSON object (docs/report.md): per axis the
// signals, the error and the phase portrait, then the decrease condition,
// the violations, the segments. Every series is decimated for the browser.
class PlotPayloadWriter {
 public:
  PlotPayloadWriter(const Dataset& data, const CertificateView& cert, const ReportOptions& options)
      : data_(data),
        options_(options),
        n_(data.samples()),
        m_(data.axis_count()),
        t_(data.time),
        // N x 3: V, c, V̇c (with the input term, as the verifier evaluates them)
        vc_(EvaluateCertificate(data, cert.q, cert.lambda, cert.gain)),
        v_(vc_.col(0)),
        c_(vc_.col(1)),
        positions_(data.reference.rows() == n_ && data.state.rows() == n_ && n_ > 0) {
    FindViolations(cert);
  }

  std::string Write(const std::string& title) {
    w_.Raw("{");
    w_.Key("title");
    w_.String(title);
    w_.Raw(",");
    w_.Key("source");
    w_.String(data_.source);
    w_.Raw(",");
    w_.Key("time_unit");
    w_.String(options_.time_unit);
    w_.Raw(",");
    w_.Key("samples");
    w_.Integer(n_);
    w_.Raw(",");
    w_.Key("axes");
    w_.Raw("[");
    for (int k = 0; k < m_; ++k) {
      if (k) w_.Raw(",");
      Axis(k);
    }
    w_.Raw("],");
    Decrease();
    Violations();
    Segments();
    w_.Key("decimated");
    w_.Raw(decimated_ ? "true" : "false");
    if (options_.verification) {
      w_.Raw(",");
      w_.Key("verification");
      WriteVerification(w_, *options_.verification);
    }
    w_.Raw("}");
    return w_.Take();
  }

 private:
  // Violations as the verifier counts them (one rule, DecreaseThreshold);
  // the largest max_violation_points of them are shown.
  void FindViolations(const CertificateView& cert) {
    for (Eigen::Index i = 0; i < n_; ++i) {
      if (DecreaseThreshold(v_(i), vc_(i, 2), cert.lambda) > cert.level) violations_.push_back(i);
    }
    violation_count_ = violations_.size();
    const auto cap = static_cast<std::size_t>(std::max(0, options_.max_violation_points));
    if (violations_.size() > cap) {
      std::nth_element(violations_.begin(), violations_.begin() + static_cast<std::ptrdiff_t>(cap),
                       violations_.end(),
                       [&](Eigen::Index a, Eigen::Index b) { return c_(a) > c_(b); });
      violations_.resize(cap);
      std::sort(violations_.begin(), violations_.end());
    }
  }

  std::vector<Eigen::Index> Decimate(const Eigen::MatrixXd& series) {
    auto idx = report::DecimateMinMax(t_, series, options_.time_buckets);
    if (static_cast<Eigen::Index>(idx.size()) < n_) decimated_ = true;
    return idx;
  }

  // "key": [value(i) for i in idx]
  template <typename Value>
  void Series(const char* key, const std::vector<Eigen::Index>& idx, Value value, int digits) {
    w_.Key(key);
    w_.Array(idx, value, digits);
  }
  void Times(const std::vector<Eigen::Index>& idx) {
    Series(
        "t", idx, [&](Eigen::Index i) { return t_(i); }, kTimeDigits);
  }

  void Axis(int k) {
    w_.Raw("{");
    w_.Key("name");
    w_.String(data_.axes[static_cast<std::size_t>(k)]);
    w_.Raw(",");
    w_.Key("unit");
    w_.String(static_cast<std::size_t>(k) < options_.units.size()
                  ? options_.units[static_cast<std::size_t>(k)]
                  : "");
    w_.Raw(",");
    w_.Key("signals");
    Signals(k);
    w_.Raw(",");
    Error(k);
    w_.Raw(",");
    Phase(k);
    w_.Raw("}");
  }

  // The reference and the state (positions mode), else null.
  void Signals(int k) {
    if (!positions_) {
      w_.Raw("null");
      return;
    }
    Eigen::MatrixXd s(n_, 2);
    s << data_.reference.col(k), data_.state.col(k);
    const auto idx = Decimate(s);
    w_.Raw("{");
    Times(idx);
    w_.Raw(",");
    Series(
        "r", idx, [&](Eigen::Index i) { return data_.reference(i, k); }, kValueDigits);
    w_.Raw(",");
    Series(
        "x", idx, [&](Eigen::Index i) { return data_.state(i, k); }, kValueDigits);
    w_.Raw("}");
  }

  // e, ė, ë over time.
  void Error(int k) {
    Eigen::MatrixXd s(n_, 3);
    s << data_.xi.col(k), data_.xi.col(m_ + k), data_.xi_dot.col(m_ + k);
    const auto idx = Decimate(s);
    w_.Key("error");
    w_.Raw("{");
    Times(idx);
    w_.Raw(",");
    Series(
        "e", idx, [&](Eigen::Index i) { return data_.xi(i, k); }, kValueDigits);
    w_.Raw(",");
    Series(
        "de", idx, [&](Eigen::Index i) { return data_.xi(i, m_ + k); }, kValueDigits);
    w_.Raw(",");
    Series(
        "dde", idx, [&](Eigen::Index i) { return data_.xi_dot(i, m_ + k); }, kValueDigits);
    w_.Raw("}");
  }

  // (e, ė) coloured by c: every sample up to phase_max_points, else a grid.
  void Phase(int k) {
    const Eigen::VectorXd e = data_.xi.col(k);
    const Eigen::VectorXd de = data_.xi.col(m_ + k);
    std::vector<Eigen::Index> idx;
    if (n_ <= options_.phase_max_points) {
      idx.resize(static_cast<std::size_t>(n_));
      std::iota(idx.begin(), idx.end(), Eigen::Index{0});
    } else {
      idx = report::DecimateGrid(e, de, c_, options_.phase_cells);
    }
    if (static_cast<Eigen::Index>(idx.size()) < n_) decimated_ = true;
    w_.Key("phase");
    w_.Raw("{");
    Times(idx);
    w_.Raw(",");
    Series(
        "e", idx, [&](Eigen::Index i) { return e(i); }, kValueDigits);
    w_.Raw(",");
    Series(
        "de", idx, [&](Eigen::Index i) { return de(i); }, kValueDigits);
    w_.Raw(",");
    Series(
        "c", idx, [&](Eigen::Index i) { return c_(i); }, kValueDigits);
    w_.Raw("}");
  }

  void Decrease() {
    // V spans decades: decimate log V so the small end keeps its shape.
    Eigen::MatrixXd s(n_, 2);
    s.col(0) = c_;
    s.col(1) = v_.array().max(std::numeric_limits<double>::min()).log();
    const auto idx = Decimate(s);
    w_.Key("decrease");
    w_.Raw("{");
    Times(idx);
    w_.Raw(",");
    Series(
        "c", idx, [&](Eigen::Index i) { return c_(i); }, kValueDigits);
    w_.Raw(",");
    Series(
        "V", idx, [&](Eigen::Index i) { return v_(i); }, kValueDigits);
    w_.Raw("},");
  }

  void Violations() {
    w_.Key("violations");
    w_.Raw("{");
    w_.Key("count");
    w_.Integer(static_cast<long long>(violation_count_));
    w_.Raw(",");
    w_.Key("shown");
    w_.Integer(static_cast<long long>(violations_.size()));
    w_.Raw(",");
    Times(violations_);
    w_.Raw(",");
    Series(
        "c", violations_, [&](Eigen::Index i) { return c_(i); }, kValueDigits);
    w_.Raw(",");
    Series(
        "V", violations_, [&](Eigen::Index i) { return v_(i); }, kValueDigits);
    for (const char* part : {"e", "de"}) {
      const int offset = part[0] == 'd' ? m_ : 0;
      w_.Raw(",");
      w_.Key(part);
      w_.Raw("[");
      for (int k = 0; k < m_; ++k) {
        if (k) w_.Raw(",");
        w_.Array(
            violations_, [&](Eigen::Index i) { return data_.xi(i, offset + k); }, kValueDigits);
      }
      w_.Raw("]");
    }
    w_.Raw("},");
  }

  void Segments() {
    w_.Key("segments");
    w_.Raw("[");
    for (std::size_t s = 0; s < data_.segments.size(); ++s) {
      const Segment& seg = data_.segments[s];
      if (s) w_.Raw(",");
      w_.Raw("[");
      w_.Number(seg.begin < n_ ? t_(seg.begin) : NAN, kTimeDigits);
      w_.Raw(",");
      w_.Number(seg.end > 0 && seg.end <= n_ ? t_(seg.end - 1) : NAN, kTimeDigits);
      w_.Raw("]");
    }
    w_.Raw("],");
  }

  const Dataset& data_;
  const ReportOptions& options_;
  const Eigen::Index n_;
  const int m_;
  const Eigen::VectorXd& t_;
  const Eigen::MatrixXd vc_;
  const Eigen::VectorXd v_;
  const Eigen::VectorXd c_;
  const bool positions_;
  std::vector<Eigen::Index> violations_;
  std::size_t violation_count_ = 0;
  bool decimated_ = false;
  Writer w_;
};

std::string PlotPayload(const Dataset& data, const CertificateView& cert,
                        const ReportOptions& options, const std::string& title) {
  return PlotPayloadWriter(data, cert, options).Write(title);
}

// JSON inside <script type="application/json">: "</script" or "<!--" in a
// string would end or confuse the element. '<' can only occur inside JSON
// strings, where "\u003c" is the same character.
std::string ScriptSafe(const std::string& json_text) {
  if (json_text.find('<') == std::string::npos) return json_text;
  std::string out;
  out.reserve(json_text.size() + 64);
  for (char ch : json_text) {
    if (ch == '<') {
      out += "\\u003c";
    } else {
      out += ch;
    }
  }
  return out;
}

std::string HtmlEscape(std::string_view s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += ch;
    }
  }
  return out;
}

std::string_view RequireAsset(std::string_view name) {
  const std::string_view a = report::Asset(name);
  if (a.empty()) {
    std::fprintf(stderr, "lyapcert: report asset %.*s missing from the build\n",
                 static_cast<int>(name.size()), name.data());
    std::abort();  // a build defect, not bad input
  }
  return a;
}

std::string Title(const Dataset& data, const ReportOptions& options) {
  if (!options.title.empty()) return options.title;
  const std::string name = fs::path(data.source).filename().string();
  return "lyapcert report — " + (name.empty() ? std::string("log") : name);
}

void ValidateOptions(const ReportOptions& options, const Dataset& data) {
  if (!options.units.empty() && static_cast<int>(options.units.size()) != data.axis_count()) {
    throw InputError("", 0, "units",
                     std::to_string(options.units.size()) + " units given for " +
                         std::to_string(data.axis_count()) + " axes");
  }
  if (options.time_buckets < 1)
    throw InputError("", 0, "time_buckets", std::to_string(options.time_buckets) + " < 1");
  if (options.phase_max_points < 0)
    throw InputError("", 0, "phase_max_points", std::to_string(options.phase_max_points) + " < 0");
  if (options.phase_cells < 1)
    throw InputError("", 0, "phase_cells", std::to_string(options.phase_cells) + " < 1");
  if (options.plot_width < 100 || options.plot_height < 100) {
    throw InputError("", 0, "plot_width/plot_height",
                     std::to_string(options.plot_width) + "x" +
                         std::to_string(options.plot_height) + " is smaller than 100x100");
  }
  if (data.samples() < 1) throw InputError(data.source, 0, "", "no samples to plot");
}

// Substitutes @@NAME@@ markers of the template, scanning the template only
// (the pasted content is never searched again).
std::string FillTemplate(std::string_view tpl,
                         const std::vector<std::pair<std::string, std::string_view>>& values) {
  std::string out;
  std::size_t total = tpl.size();
  for (const auto& [k, v] : values) total += v.size();
  out.reserve(total);
  std::size_t pos = 0;
  while (pos < tpl.size()) {
    const std::size_t open = tpl.find("@@", pos);
    if (open == std::string_view::npos) break;
    const std::size_t close = tpl.find("@@", open + 2);
    if (close == std::string_view::npos) break;
    const std::string_view key = tpl.substr(open + 2, close - open - 2);
    const auto it =
        std::find_if(values.begin(), values.end(), [&](const auto& kv) { return kv.first == key; });
    if (it == values.end()) {
      out.append(tpl.substr(pos, open + 2 - pos));
      pos = open + 2;
      continue;
    }
    out.append(tpl.substr(pos, open - pos));
    out.append(it->second);
    pos = close + 2;
  }
  out.append(tpl.substr(std::min(pos, tpl.size())));
  return out;
}

std::string FindNode(const ReportOptions& options) {
  if (!options.node_executable.empty()) {
    if (::access(options.node_executable.c_str(), X_OK) != 0) {
      throw InputError(options.node_executable, 0, "",
                       "Node.js executable not found or not executable");
    }
    return options.node_executable;
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/local/bin:/usr/bin:/bin");
  std::vector<std::string> entries;
  for (std::string d; std::getline(dirs, d, ':');) entries.push_back(d.empty() ? "." : d);
  for (const char* name : {"node", "nodejs"}) {
    for (const auto& d : entries) {
      std::string candidate = (fs::path(d) / name).string();
      if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return candidate;
    }
  }
  throw InputError(
      "", 0, "plots",
      "Node.js is needed to render the figures and was not found on PATH (Debian package nodejs)");
}

void WriteFile(const fs::path& path, std::string_view content) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(content.data(), static_cast<std::streamsize>(content.size()));
  out.close();
  if (!out) throw InputError(path.string(), 0, "", "cannot write");
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A private temporary directory, removed on scope exit.
class TempDir {
 public:
  TempDir() {
    std::string tpl = (fs::temp_directory_path() / "lyapcert-plots-XXXXXX").string();
    if (::mkdtemp(tpl.data()) == nullptr)
      throw InputError(tpl, 0, "", "cannot create a temporary directory");
    path_ = tpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Runs argv without a shell (posix_spawn: safe in a threaded process);
// stdout and stderr go to files. Returns the exit status, 128 + signal, or
// -1 if it could not start.
int Run(const std::vector<std::string>& argv, const fs::path& out, const fs::path& err) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

}  // namespace

void WriteHtmlReport(const std::string& path, const std::string& certificate_json,
                     const Dataset& data, const ReportOptions& options) {
  ValidateOptions(options, data);
  const CertificateView cert = ParseCertificate(certificate_json, data);
  const std::string title = Title(data, options);
  const std::string payload = ScriptSafe(PlotPayload(data, cert, options, title));
  const std::string embedded = ScriptSafe(certificate_json);
  const std::string html =
      FillTemplate(RequireAsset("template.html"), {
                                                      {"VERSION", kVersion},
                                                      {"TITLE", HtmlEscape(title)},
                                                      {"STYLE", RequireAsset("report.css")},
                                                      {"CERTIFICATE", embedded},
                                                      {"DATA", payload},
                                                      {"ECHARTS", RequireAsset("echarts.js")},
                                                      {"CHARTS", RequireAsset("charts.js")},
                                                      {"PAGE", RequireAsset("page.js")},
                                                  });
  WriteFileAtomically(path, html);
}

std::vector<std::string> WritePlots(const std::string& dir, const std::string& certificate_json,
                                    const Dataset& data, const ReportOptions& options) {
  ValidateOptions(options, data);
  const CertificateView cert = ParseCertificate(certificate_json, data);
  const std::string node = FindNode(options);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir))
    throw InputError(dir, 0, "",
                     "cannot create the plot directory" + (ec ? ": " + ec.message() : ""));

  TempDir tmp;
  WriteFile(tmp.path() / "echarts.js", RequireAsset("echarts.js"));
  WriteFile(tmp.path() / "charts.js", RequireAsset("charts.js"));
  WriteFile(tmp.path() / "plots.cjs", RequireAsset("plots.cjs"));
  {
    std::string payload = "{\"width\":" + std::to_string(options.plot_width) +
                          ",\"height\":" + std::to_string(options.plot_height) +
                          ",\"certificate\":" + certificate_json +
                          ",\"data\":" + PlotPayload(data, cert, options, Title(data, options)) +
                          "}";
    WriteFile(tmp.path() / "payload.json", payload);
  }
  // Render into the temporary directory, then move each file into place.
  const fs::path rendered = tmp.path() / "out";
  fs::create_directory(rendered);
  const int status = Run({node, (tmp.path() / "plots.cjs").string(),
                          (tmp.path() / "payload.json").string(), rendered.string()},
                         tmp.path() / "stdout.txt", tmp.path() / "stderr.txt");
  if (status != 0) {
    std::string err = ReadFile(tmp.path() / "stderr.txt");
    if (err.size() > 2000) err.resize(2000);
    throw InputError(
        node, 0, "plots",
        "rendering the figures failed (exit status " + std::to_string(status) + "): " + err);
  }
  std::vector<std::string> written;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(rendered)) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) {
    const fs::path target = fs::path(dir) / f.filename();
    WriteFileAtomically(target.string(), ReadFile(f));
    written.push_back(target.string());
  }
  if (written.empty()) throw InputError(node, 0, "plots", "the renderer wrote no figure");
  return written;
}

}  // namespace lyapcert
