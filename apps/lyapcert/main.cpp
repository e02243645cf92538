// lyapcert command-line tool: a thin client of the public API.
// Exit codes: 0 certified / certificate holds, 1 not certified, inconclusive
// or certificate does not hold, 2 usage or input error.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "lyapcert/certificate.h"
#include "lyapcert/certify.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"
#include "lyapcert/monitor.h"
#include "lyapcert/report.h"
#include "lyapcert/reverify.h"
#include "lyapcert/simulate.h"
#include "lyapcert/ulog.h"
#include "lyapcert/version.h"
#include "stop_signal.h"
#include "support/allocator.h"

namespace {

// The library names an option by its field ("column 'idle_timeout': ..."); the
// CLI names the flag that sets it ("--idle-timeout: ..."), where the
// subcommand run has one.
std::string WithFlagName(const lyapcert::InputError& e, const CLI::App& app) {
  std::string message = e.what();
  if (!e.file().empty() || e.line() != 0 || e.column().empty()) return message;
  std::string flag = "--" + e.column();
  std::replace(flag.begin(), flag.end(), '_', '-');
  const std::string prefix = "column '" + e.column() + "': ";
  for (const CLI::App* command : app.get_subcommands()) {
    if (command->get_option_no_throw(flag) != nullptr && message.rfind(prefix, 0) == 0) {
      return flag + ": " + message.substr(prefix.size());
    }
  }
  return message;
}

constexpr int kExitOk = 0;
constexpr int kExitNegative = 1;
constexpr int kExitError = 2;

// Flags that say which columns to read and how (shared by certify and verify).
struct InputFlags {
  std::string file;
  lyapcert::ColumnSpec columns;
  std::string delimiter;
  std::optional<double> smooth, from, to;
  double gap_factor = lyapcert::LoadOptions{}.gap_factor;
  std::vector<double> resolution;
  std::optional<double> read_timeout;
  bool skip_bad_rows = false;
  bool allow_extra_fields = false;

  void Add(CLI::App& app, bool monitor = false) {
    if (monitor) {
      app.add_option("SOURCE", file,
                     "CSV file being written (followed like tail -F), - for stdin, or a PX4 "
                     "ULog file (.ulg: replayed, not followed)");
    } else {
      app.add_option("FILE", file,
                     "CSV log with a header row, or a PX4 ULog file (.ulg; series named "
                     "topic.field, see `lyapcert topics`)")
          ->required();
    }
    app.add_option("--time", columns.time,
                   "time column (default: auto-detect time, t, timestamp, ...; CSV only: a ULog "
                   "is timed by each topic's timestamp)");
    app.add_option(
           "--reference", columns.reference,
           "reference columns, one per axis (comma-separated); a number means a constant setpoint")
        ->delimiter(',');
    app.add_option("--state", columns.state, "measured state columns, one per axis")
        ->delimiter(',');
    app.add_option("--error", columns.error,
                   "tracking-error columns e = r - x (instead of --reference/--state)")
        ->delimiter(',');
    app.add_option("--error-rate", columns.error_rate, "precomputed error-rate columns (optional)")
        ->delimiter(',');
    app.add_option("--error-accel", columns.error_accel,
                   "precomputed error-acceleration columns (optional)")
        ->delimiter(',');
    app.add_option("--reference-rate", columns.reference_rate,
                   "logged reference rate columns (e.g. target_qd), one per axis: the input "
                   "instead of the estimate")
        ->delimiter(',');
    app.add_option("--reference-accel", columns.reference_accel,
                   "logged reference acceleration columns (e.g. target_qdd), one per axis")
        ->delimiter(',');
    app.add_option("--input", columns.input,
                   "measured exogenous input columns (any number): the reference's motion beside "
                   "--error columns, a wind estimate, a feed-forward term")
        ->delimiter(',');
    app.add_option("--delimiter", delimiter,
                   "field separator: ',', ';' or 'tab' (default: sniffed)");
    app.add_option("--smooth", smooth,
                   "differentiator window in seconds, for every axis (default: chosen per axis "
                   "from the data)");
    app.add_option(
        "--gap-factor", gap_factor,
        "a time step above this many median steps splits the log (raise it for mixed rates)");
    app.add_option("--resolution", resolution,
                   "the state's measurement resolution (quantisation step), one value or one per "
                   "axis, e.g. 25 for ADS-B altitude in feet (default: detected from the log)")
        ->delimiter(',');
    if (monitor) return;  // a stream has no window to select; malformed lines are always skipped
    app.add_option("--read-timeout", read_timeout,
                   "seconds to wait for the next byte of a FIFO or pipe before an error "
                   "(default: wait)");
    app.add_option("--from", from, "first time stamp to use");
    app.add_option("--to", to, "last time stamp to use");
    app.add_flag("--skip-bad-rows", skip_bad_rows,
                 "drop (and count) rows with non-numeric, NaN or Inf cells");
    app.add_flag("--allow-extra-fields", allow_extra_fields,
                 "ignore fields beyond the header's (default: an error naming the line)");
  }

  lyapcert::LoadOptions Load() const {
    lyapcert::LoadOptions o;
    if (delimiter == "tab" || delimiter == "\\t") {
      o.delimiter = '\t';
    } else if (delimiter.size() == 1) {
      o.delimiter = delimiter[0];
    } else if (!delimiter.empty()) {
      throw lyapcert::InputError("", 0, "--delimiter",
                                 "expected one character or 'tab', got '" + delimiter + "'");
    }
    o.smooth_seconds = smooth;
    o.gap_factor = gap_factor;
    o.resolution = resolution;
    o.read_timeout = read_timeout;
    o.from = from;
    o.to = to;
    o.skip_bad_rows = skip_bad_rows;
    o.allow_extra_fields = allow_extra_fields;
    return o;
  }
};

struct LearnFlags {
  lyapcert::CertifySettings settings;

  void Add(CLI::App& app) {
    app.add_option("--method", settings.method,
                   "learner: neural (default), paper (the reference method), convex")
        ->check(CLI::IsMember({"neural", "paper", "convex"}));
    app.add_option("--lambda", settings.lambda,
                   "decay rate in 1/s (default: chosen from the data; see docs/verdict.md)");
    app.add_option("--gamma", settings.gamma,
                   "hinge margin (neural: scaled units, default 0.01; paper: 1e-4)");
    app.add_option("--epochs", settings.epochs,
                   "training epochs per restart (neural 300, paper 100)");
    app.add_option("--restarts", settings.restarts,
                   "restarts (neural: 4 in parallel; paper: up to 100 until accepted)");
    app.add_option("--learning-rate", settings.learning_rate,
                   "step size (neural 1e-2, paper 1e-2)");
    app.add_option("--hidden", settings.hidden, "hidden layer widths, e.g. 32,32")->delimiter(',');
    app.add_option("--optimizer", settings.optimizer, "neural optimiser: adam (default) or gd")
        ->check(CLI::IsMember({"adam", "gd"}));
    app.add_option("--seed", settings.seed, "master seed (every random stream derives from it)");
    app.add_option("--threads", settings.threads, "threads for restarts (0 = all cores)");
    app.add_option("--violation-budget", settings.violation_budget,
                   "allowed share of violations outside the claimed set");
    app.add_option("--confidence", settings.confidence,
                   "confidence level of the violation-rate bound");
    app.add_flag("--no-cross-check", settings.no_cross_check,
                 "skip the exact convex optimum beside the learner");
  }

  lyapcert::CertifyOptions Options() const { return settings.Options(); }
};

// The verdict thresholds of `verify` and `report`: this verifier's defaults or
// these flags, never the ones a certificate file records (docs/certificate.md).
struct VerifyFlags {
  lyapcert::VerifyOptions thresholds;
  std::string key;  // --key: the issuer's Ed25519 public key

  // "signature: valid (...)" when --key is given; throws InputError (exit
  // 2) for an unsigned, otherwise signed or altered certificate.
  [[nodiscard]] std::string CheckSignature(const lyapcert::StoredCertificate& cert,
                                           const std::string& path) const {
    if (key.empty()) return "";
    return "signature: valid (" + lyapcert::CheckCertificateSignature(cert.json, path, key) + ", " +
           key + ")\n";
  }

  void Add(CLI::App& app) {
    app.add_option("--key", key,
                   "the issuer's Ed25519 public key (PEM): the certificate must carry its valid "
                   "signature (certify --sign)");
    app.add_option("--violation-budget", thresholds.violation_budget,
                   "allowed share of violations outside the claimed set")
        ->capture_default_str();
    app.add_option("--confidence", thresholds.confidence,
                   "confidence level of the violation-rate bound")
        ->capture_default_str();
    app.add_option("--max-bound-ratio", thresholds.max_bound_ratio,
                   "largest ultimate bound / largest |e| seen, on every axis")
        ->capture_default_str();
    app.add_option("--max-condition", thresholds.max_condition,
                   "largest condition number of Q in scaled coordinates")
        ->capture_default_str();
    app.add_option("--min-signal-to-noise", thresholds.min_signal_to_noise,
                   "an axis whose largest |e| is below this many noise sigmas is inconclusive")
        ->capture_default_str();
    app.add_option("--max-violation-bound", thresholds.max_violation_bound,
                   "certifying limit: largest upper confidence bound on the violation rate")
        ->capture_default_str();
  }
};

bool StderrIsTerminal() { return ::isatty(STDERR_FILENO) != 0; }

lyapcert::ProgressFn TerminalProgress(bool quiet) {
  if (quiet || !StderrIsTerminal()) return {};
  return [](double fraction) {
    std::fprintf(stderr, "\rlearning %3d%%", static_cast<int>(std::lround(100 * fraction)));
    if (fraction >= 1) std::fprintf(stderr, "\r             \r");
    std::fflush(stderr);
  };
}

int ExitFor(lyapcert::Verdict v) {
  return v == lyapcert::Verdict::kCertified ? kExitOk : kExitNegative;
}

// Flags of the HTML report and the figures (docs/report.md).
struct ReportFlags {
  std::string report;              // HTML file, empty: none
  std::string plots;               // directory for SVG figures, empty: none
  std::vector<std::string> units;  // one per axis
  std::string time_unit = "s";
  // The verifier's verdict to show (report re-verifies); empty: the file's.
  std::optional<lyapcert::Reverification> verification;

  void Add(CLI::App& app, bool with_report_option) {
    if (with_report_option) {
      app.add_option("--report", report, "write a self-contained HTML report (opens offline)");
    }
    app.add_option("--plots", plots, "write the report's figures as SVG files into this directory");
    app.add_option("--units", units,
                   "unit of each axis for the report (comma-separated, e.g. ft or m,m,rad)")
        ->delimiter(',');
    app.add_option("--time-unit", time_unit, "unit of the time stamps, for the report")
        ->capture_default_str();
  }

  lyapcert::ReportOptions Options() const {
    lyapcert::ReportOptions o;
    o.units = units;
    o.time_unit = time_unit;
    o.verification = verification;
    return o;
  }

  void Write(const std::string& certificate_json, const lyapcert::Dataset& data, bool quiet) const {
    if (!report.empty()) {
      lyapcert::WriteHtmlReport(report, certificate_json, data, Options());
      if (!quiet) std::cout << "report: " << report << "\n";
    }
    if (!plots.empty()) {
      const std::vector<std::string> files =
          lyapcert::WritePlots(plots, certificate_json, data, Options());
      if (!quiet) std::cout << "figures: " << files.size() << " SVG files in " << plots << "\n";
    }
  }
};

// Where certify writes its certificate, and the key it signs it with.
struct CertificateFlags {
  std::string json_path;
  std::string sign_key;

  void Add(CLI::App& app) {
    app.add_option("--json", json_path, "write the certificate (JSON, written atomically)");
    app.add_option("--sign", sign_key,
                   "sign the certificate with this Ed25519 private key (PEM; openssl genpkey "
                   "-algorithm ed25519): verify --key checks who issued it");
  }
};

int RunCertify(const InputFlags& in, const LearnFlags& learn, const CertificateFlags& out,
               const ReportFlags& report, bool quiet, bool full) {
  const std::string& json_path = out.json_path;
  const std::string& sign_key = out.sign_key;
  lyapcert::CertifyOptions options = learn.Options();
  options.Validate();
  if (!sign_key.empty()) lyapcert::CheckSigningKey(sign_key);  // before the work
  options.progress = TerminalProgress(quiet);
  lyapcert::LoadOptions load = in.Load();
  // Only the report's figures draw the reference and the state.
  load.keep_positions = !report.report.empty() || !report.plots.empty();
  const lyapcert::Dataset data = lyapcert::LoadLog(in.file, in.columns, load);
  const lyapcert::CertifyResult result = lyapcert::Certify(data, options);
  std::string json = lyapcert::CertificateJson(result, data, options, &in.columns, &load);
  if (!sign_key.empty()) json = lyapcert::SignCertificate(json, sign_key);
  if (!json_path.empty()) lyapcert::WriteFileAtomically(json_path, json);
  if (!quiet) {
    std::cout << lyapcert::CertifySummary(result, data, full);
    if (!json_path.empty()) std::cout << "certificate: " << json_path << "\n";
  }
  report.Write(json, data, quiet);
  return ExitFor(result.verdict);
}

// Reads FILE with the given column flags or, when none are given, the way the
// certificate's own data was read (columns, window, delimiter as recorded).
lyapcert::Dataset LoadLikeCertificate(const lyapcert::StoredCertificate& cert, InputFlags in) {
  const bool no_columns =
      in.columns.reference.empty() && in.columns.state.empty() && in.columns.error.empty();
  lyapcert::LoadOptions load = in.Load();
  if (no_columns) {
    const std::string time = in.columns.time;
    in.columns = cert.columns;
    if (!time.empty()) in.columns.time = time;
    if (!in.smooth) load.smooth_seconds = cert.load.smooth_seconds;
    if (in.delimiter.empty()) load.delimiter = cert.load.delimiter;
    if (in.gap_factor == lyapcert::LoadOptions{}.gap_factor) load.gap_factor = cert.load.gap_factor;
    if (!in.allow_extra_fields) load.allow_extra_fields = cert.load.allow_extra_fields;
    if (in.resolution.empty()) load.resolution = cert.load.resolution;
  }
  return lyapcert::LoadLog(in.file, in.columns, load);
}

int RunVerify(const std::string& cert_path, const InputFlags& in, const VerifyFlags& flags,
              bool quiet) {
  const lyapcert::StoredCertificate cert = lyapcert::ReadCertificate(cert_path);
  const std::string signature = flags.CheckSignature(cert, cert_path);
  const lyapcert::Dataset data = LoadLikeCertificate(cert, in);
  const lyapcert::Reverification r = lyapcert::Reverify(cert, data, flags.thresholds);
  if (!quiet) std::cout << signature << lyapcert::VerifySummary(cert, data, r, cert_path);
  return r.holds() ? kExitOk : kExitNegative;
}

// `lyapcert report CERT.json FILE`: the HTML report of an existing
// certificate on its log (columns as recorded in the certificate unless given).
// The certificate is re-verified on that log with this verifier's thresholds
// (as `verify` does) and the page shows that verdict, not the file's; the exit
// code is verify's (0 holds, 1 does not hold, 2 error).
int RunReport(const std::string& cert_path, const InputFlags& in, ReportFlags report,
              const VerifyFlags& flags, bool quiet) {
  const lyapcert::StoredCertificate cert = lyapcert::ReadCertificate(cert_path);
  const std::string signature = flags.CheckSignature(cert, cert_path);
  if (!quiet) std::cout << signature;
  const lyapcert::Dataset data = LoadLikeCertificate(cert, in);
  if (!cert.input_sha256.empty() && cert.input_sha256 != data.input_sha256 && !quiet) {
    std::cerr << "lyapcert: note: " << in.file
              << " is not the certificate's input (sha256 differs)\n";
  }
  lyapcert::Reverification r = lyapcert::Reverify(cert, data, flags.thresholds);
  const bool holds = r.holds();
  if (!quiet) {
    std::cout << "certificate " << (holds ? "holds" : "does not hold") << " on " << data.source
              << ": " << lyapcert::to_string(r.verification.verdict)
              << "\n  why: " << r.verification.reason << "\n";
    if (r.issued_verdict != r.verification.verdict) {
      std::cout << "  the certificate file claims: " << lyapcert::to_string(r.issued_verdict)
                << " (not used: the report shows this verifier's verdict)\n";
    }
  }
  report.verification = std::move(r);
  report.Write(cert.json, data, quiet);
  return holds ? kExitOk : kExitNegative;
}

int RunDemo(const std::string& out_dir, const LearnFlags& learn, bool quiet) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw lyapcert::InputError(out_dir, 0, "", "cannot create directory: " + ec.message());
  const lyapcert::SimulationSpec spec = lyapcert::DemoSpec();
  const std::string csv = (fs::path(out_dir) / "drone_altitude.csv").string();
  const std::string tmp = csv + ".tmp";
  lyapcert::WriteCsv(lyapcert::Simulate(spec), tmp);
  fs::rename(tmp, csv);
  InputFlags in;
  in.file = csv;
  for (const auto& axis : spec.axes) {
    in.columns.reference.push_back(axis + "_ref");
    in.columns.state.push_back(axis);
  }
  in.columns.time = "time";
  if (!quiet) {
    std::cout << "demo: simulated a drone altitude-hold loop (sensor noise, gusts) -> " << csv
              << "\n"
              << "      lyapcert certify " << csv
              << " --time time --reference altitude_ref --state altitude"
              << " --json " << (fs::path(out_dir) / "certificate.json").string() << "\n\n";
  }
  ReportFlags report;
  report.report = (fs::path(out_dir) / "report.html").string();
  report.units = {"m"};
  CertificateFlags out;
  out.json_path = (fs::path(out_dir) / "certificate.json").string();
  return RunCertify(in, learn, out, report, quiet, false);
}

// `lyapcert topics FILE.ulg`: what a PX4 ULog holds, or (--dump) every
// message as JSON (the reader's cross-check, tests/ulog).
int RunTopics(const std::string& file, bool json, bool dump) {
  if (dump) {
    std::cout << lyapcert::UlogDumpJson(file);
    return kExitOk;
  }
  const lyapcert::UlogSummary summary = lyapcert::ReadUlogSummary(file);
  std::cout << (json ? summary.Json() : summary.Text());
  return kExitOk;
}

int RunMonitorCommand(const InputFlags& in, const LearnFlags& learn, lyapcert::MonitorOptions o,
                      const std::string& replay) {
  o.source = in.file;
  o.columns = in.columns;
  o.load = in.Load();
  o.certify = learn.Options();
  // Live re-certification favours latency: the convex cross-check (seconds at
  // n = 12) is for offline `certify`.
  o.certify.cross_check = false;
  if (replay == "max") {
    o.replay = std::numeric_limits<double>::infinity();
  } else if (!replay.empty()) {
    double speed = 0;
    const auto [end, ec] = std::from_chars(replay.data(), replay.data() + replay.size(), speed);
    if (ec != std::errc() || end != replay.data() + replay.size() || !(speed > 0)) {
      throw lyapcert::InputError("", 0, "--replay",
                                 "expected a positive speed or 'max', got '" + replay + "'");
    }
    o.replay = speed;
  }
  if (o.source.empty() && o.listen.empty()) {
    throw lyapcert::InputError("", 0, "SOURCE",
                               "give a CSV file, - for standard input, or --listen HOST:PORT");
  }
  o.stop = lyapcert::cli::InstallStopSignalHandlers();
  const lyapcert::MonitorSummary summary = lyapcert::RunMonitor(o, std::cout, std::cerr);
  if (summary.end == lyapcert::MonitorEnd::kStopRequested) {
    std::cerr << "lyapcert monitor: stopped by signal " << lyapcert::cli::StopSignal() << '\n';
  }
  return lyapcert::cli::MonitorExitCode(summary);
}

}  // namespace

int main(int argc, char** argv) {
  lyapcert::support::TuneAllocator();
  CLI::App app{"lyapcert: certify from logged data that a black-box controller is stabilising"};
  app.set_version_flag("--version", std::string("lyapcert ") + lyapcert::kVersion);
  app.require_subcommand(1);

  bool quiet = false;
  bool full = false;
  CertificateFlags certify_out;

  InputFlags certify_in;
  LearnFlags certify_learn;
  CLI::App* certify =
      app.add_subcommand("certify", "learn a Lyapunov certificate from a log and verify it");
  certify_in.Add(*certify);
  certify_learn.Add(*certify);
  certify_out.Add(*certify);
  ReportFlags certify_report;
  certify_report.Add(*certify, true);
  certify->add_flag("--quiet,-q", quiet, "print nothing; the exit code tells the verdict");
  certify->add_flag("--full", full, "print all evidence (worst violations, every training run)");

  std::string cert_path;
  InputFlags verify_in;
  VerifyFlags verify_flags;
  CLI::App* verify =
      app.add_subcommand("verify", "re-check a certificate on the same or other data");
  verify->add_option("CERT", cert_path, "certificate JSON written by certify")->required();
  verify_in.Add(*verify);
  verify_flags.Add(*verify);
  verify->add_flag("--quiet,-q", quiet, "print nothing; the exit code tells");

  std::string report_cert;
  InputFlags report_in;
  ReportFlags report_flags;
  report_flags.report = "report.html";
  CLI::App* report =
      app.add_subcommand("report", "write the HTML report of a certificate on its log");
  report->add_option("CERT", report_cert, "certificate JSON written by certify")->required();
  report_in.Add(*report);
  report->add_option("--out,-o", report_flags.report, "HTML file to write")->capture_default_str();
  report_flags.Add(*report, false);
  VerifyFlags report_verify_flags;
  report_verify_flags.Add(*report);
  report->add_flag("--quiet,-q", quiet, "print nothing; the exit code tells (as verify)");

  std::string demo_dir = "demo";
  LearnFlags demo_learn;
  CLI::App* demo =
      app.add_subcommand("demo", "simulate a drone altitude-hold loop, certify its log");
  demo->add_option("--out", demo_dir, "directory for the log and the certificate");
  demo_learn.Add(*demo);
  demo->add_flag("--quiet,-q", quiet, "print nothing");

  InputFlags monitor_in;
  LearnFlags monitor_learn;
  lyapcert::MonitorOptions monitor_options;
  std::string monitor_replay;
  CLI::App* monitor = app.add_subcommand(
      "monitor", "re-certify a running system on a sliding window, alert (docs/monitor.md)");
  monitor_in.Add(*monitor, true);
  monitor_learn.Add(*monitor);
  monitor->add_option("--listen", monitor_options.listen,
                      "HOST:PORT: take rows over TCP (one client at a time)");
  monitor->add_option("--window", monitor_options.window,
                      "window length in seconds of log time (default: 30, or 100 sample "
                      "intervals of a slower stream)");
  monitor->add_option("--every", monitor_options.every, "log time between evaluations, seconds");
  monitor->add_option("--confirm", monitor_options.confirm,
                      "log time a not_certified verdict must last before it alerts, seconds "
                      "(default 4; 0: at once)");
  monitor->add_option("--replay", monitor_replay,
                      "replay a finished log at SPEED x real time, or 'max'");
  monitor->add_option("--on-alert", monitor_options.on_alert,
                      "shell command run when the status turns to not_certified");
  monitor->add_option("--serve", monitor_options.serve,
                      "HOST:PORT of the live dashboard (loopback by default)");
  monitor->add_option("--json", monitor_options.json_path,
                      "write the last certificate here on exit");
  monitor->add_option("--idle-timeout", monitor_options.idle_timeout,
                      "stop after this many seconds without a row");

  std::string topics_file;
  bool topics_json = false;
  bool topics_dump = false;
  CLI::App* topics = app.add_subcommand(
      "topics",
      "list the topics of a PX4 ULog file: fields, types, message counts, rates, dropouts");
  topics->add_option("FILE", topics_file, "PX4 ULog file (.ulg)")->required();
  topics->add_flag("--json", topics_json, "the listing as JSON");
  topics->add_flag("--dump", topics_dump,
                   "diagnostic: every message with every field as JSON (the reader's cross-check)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitError;
  }

  try {
    if (*certify)
      return RunCertify(certify_in, certify_learn, certify_out, certify_report, quiet, full);
    if (*report) return RunReport(report_cert, report_in, report_flags, report_verify_flags, quiet);
    if (*verify) return RunVerify(cert_path, verify_in, verify_flags, quiet);
    if (*demo) return RunDemo(demo_dir, demo_learn, quiet);
    if (*topics) return RunTopics(topics_file, topics_json, topics_dump);
    if (*monitor)
      return RunMonitorCommand(monitor_in, monitor_learn, monitor_options, monitor_replay);
  } catch (const lyapcert::InputError& e) {
    std::cerr << "lyapcert: error: " << WithFlagName(e, app) << "\n";
    return kExitError;
  }
  return kExitError;
}
