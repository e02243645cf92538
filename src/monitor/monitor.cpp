#include "lyapcert/monitor.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <thread>

#include "lyapcert/certificate.h"
#include "lyapcert/error.h"
#include "lyapcert/ulog.h"
#include "monitor/alert.h"
#include "monitor/dashboard.h"
#include "monitor/recertify.h"
#include "monitor/row_parser.h"
#include "monitor/source.h"
#include "monitor/window.h"
#include "support/option_check.h"

namespace lyapcert {
namespace {

using Clock = std::chrono::steady_clock;
using monitor::LineSource;
using monitor::RowParser;

// Idle wait of the main loop: bounds how late a stop request is seen (ms).
constexpr int kPollMs = 100;
// Malformed lines reported one by one before only every kMalformedEvery-th.
constexpr std::size_t kMalformedShown = 10;
constexpr std::size_t kMalformedEvery = 100;
// Points of the window sent to the dashboard's plots.
constexpr Eigen::Index kDashboardPoints = 400;
// Relative slack on "the stream has lasted a full window" (time stamps are
// decimal fractions in the log).
constexpr double kWindowSlack = 1e-9;
// The window without --window: at least this long (log seconds).
constexpr double kDefaultWindowSeconds = 30;

nlohmann::ordered_json Number(double value) {
  return std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json BriefJson(const MonitorEvaluation& e, const std::vector<std::string>& axes) {
  nlohmann::ordered_json j;
  j["t"] = Number(e.t);
  j["status"] = std::string(to_string(e.status));
  j["lambda_max"] = Number(e.lambda_max);
  j["epsilon"] = Number(e.epsilon);
  nlohmann::ordered_json bounds = nlohmann::ordered_json::array();
  for (double b : e.ultimate_bound) bounds.push_back(Number(b));
  j["ultimate_bound"] = bounds;
  j["violation_rate"] = Number(e.violation_rate);
  j["latency_ms"] = Number(e.latency_ms);
  j["lambda"] = Number(e.lambda);
  j["level"] = Number(e.level);
  j["axes"] = axes;
  j["samples"] = e.samples;
  j["window_span"] = Number(e.window_span);
  j["window_full"] = e.window_full;
  j["judged_until"] = Number(e.judged_until);
  j["warm"] = e.warm;
  j["learning"] = e.learning;
  j["alert"] = e.alert;
  j["malformed_rows"] = e.malformed_rows;
  j["reason"] = e.reason;
  return j;
}

std::string FormatNumber(double value, int digits = 4) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

std::string HumanLine(const MonitorEvaluation& e, const std::vector<std::string>& axes) {
  std::string line = "t=" + FormatNumber(e.t, 8) + "  " + std::string(to_string(e.status));
  if (e.status == Verdict::kCertified) {
    line += "  lambda_max=" + FormatNumber(e.lambda_max) + "/s  bound";
    for (std::size_t k = 0; k < e.ultimate_bound.size(); ++k) {
      line += " " + (k < axes.size() ? axes[k] : "axis" + std::to_string(k + 1)) + "=" +
              FormatNumber(e.ultimate_bound[k]);
    }
  }
  line += "  violations=" + FormatNumber(100 * e.violation_rate, 3) + "%  " +
          FormatNumber(e.latency_ms, 3) + " ms";
  if (e.warm) line += " (warm)";
  if (e.judged_until < e.t) line += " (judged to t=" + FormatNumber(e.judged_until, 8) + ")";
  if (!e.window_full) line += " (window filling)";
  if (e.status != Verdict::kCertified && !e.reason.empty()) line += "  — " + e.reason;
  return line;
}

// The event for the dashboard: the brief fields plus Q and a thinned copy of
// the window's error and error rate for the plots.
std::string DashboardJson(const MonitorEvaluation& e, const std::vector<std::string>& axes,
                          const Dataset* data, double window, const std::string& source) {
  nlohmann::ordered_json j = BriefJson(e, axes);
  j["source"] = source;
  j["window"] = window;
  nlohmann::ordered_json q = nlohmann::ordered_json::array();
  for (Eigen::Index r = 0; r < e.q.rows(); ++r) {
    nlohmann::ordered_json row = nlohmann::ordered_json::array();
    for (Eigen::Index c = 0; c < e.q.cols(); ++c) row.push_back(Number(e.q(r, c)));
    q.push_back(row);
  }
  j["q"] = q;
  nlohmann::ordered_json recent;
  recent["t"] = nlohmann::ordered_json::array();
  recent["e"] = nlohmann::ordered_json::array();
  recent["e_dot"] = nlohmann::ordered_json::array();
  // The measured input (the reference's rate and acceleration per moving
  // axis, logged inputs), shown beside the error.
  recent["w"] = nlohmann::ordered_json::array();
  recent["w_names"] = nlohmann::ordered_json::array();
  if (data != nullptr && data->samples() > 0) {
    for (const std::string& name : data->input_names) recent["w_names"].push_back(name);
    const Eigen::Index n = data->samples();
    const int m = data->axis_count();
    const Eigen::Index stride =
        std::max<Eigen::Index>(1, (n + kDashboardPoints - 1) / kDashboardPoints);
    for (int k = 0; k < m; ++k) {
      recent["e"].push_back(nlohmann::ordered_json::array());
      recent["e_dot"].push_back(nlohmann::ordered_json::array());
    }
    const Eigen::Index p = data->input.rows() == n ? data->input.cols() : 0;
    for (Eigen::Index j = 0; j < p; ++j) recent["w"].push_back(nlohmann::ordered_json::array());
    for (Eigen::Index i = (n - 1) % stride; i < n; i += stride) {
      recent["t"].push_back(Number(data->time(i)));
      for (int k = 0; k < m; ++k) {
        recent["e"][k].push_back(Number(data->xi(i, k)));
        recent["e_dot"][k].push_back(Number(data->xi(i, m + k)));
      }
      for (Eigen::Index j = 0; j < p; ++j) recent["w"][j].push_back(Number(data->input(i, j)));
    }
  }
  j["recent"] = recent;
  return j.dump();
}

bool StopRequested(const MonitorOptions& options) {
  return options.stop != nullptr && options.stop->load();
}

std::string SourceLabel(const MonitorOptions& options) {
  if (!options.listen.empty()) return "tcp:" + options.listen;
  return options.source == "-" ? std::string("<stdin>") : options.source;
}

std::unique_ptr<monitor::Recertifier> NewRecertifier(const MonitorOptions& options) {
  return std::make_unique<monitor::Recertifier>(options.certify, options.relearn_every,
                                                options.every, options.confirm);
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

// The rows a window is built from: the load options of MonitorOptions
// without from/to (the window is the time range) and with malformed lines
// always skipped by the parser, never by the loader.
LoadOptions WindowLoadOptions(const LoadOptions& requested) {
  LoadOptions load = requested;
  load.from.reset();
  load.to.reset();
  load.skip_bad_rows = false;
  return load;
}

std::unique_ptr<LineSource> OpenSource(const MonitorOptions& options, std::ostream& human_err) {
  if (!options.listen.empty()) {
    int port = 0;
    std::unique_ptr<LineSource> source = monitor::OpenTcpSource(options.listen, &port);
    std::string host;
    int ignored = 0;
    monitor::ParseAddress(options.listen, "listen", &host, &ignored);
    human_err << "lyapcert monitor: listening for rows on " << host << ":" << port << "\n";
    if (!monitor::IsLoopbackHost(host)) {
      human_err << "lyapcert monitor: warning: " << host << " is not a loopback address: anyone "
                << "who can reach port " << port << " can send rows (there is no authentication)\n";
    }
    return source;
  }
  if (options.source == "-") return monitor::OpenDescriptorSource(STDIN_FILENO);
  if (IsUlogFile(options.source)) return monitor::OpenUlogSource(options.source, options.columns);
  return monitor::OpenFileSource(options.source, !options.replay.has_value());
}

// One monitoring run (docs/monitor.md): rows are read from the source and
// parsed into the ring window; an evaluation is due every `every` seconds of
// log time; each evaluation judges the window, prints it, raises an alert on
// a turn to not_certified and feeds the dashboard. At the end, the last
// certificate is written and a summary printed.
class MonitorRun {
 public:
  MonitorRun(const MonitorOptions& options, std::ostream& json_out, std::ostream& human_err)
      : options_(options),
        json_out_(json_out),
        human_err_(human_err),
        label_(SourceLabel(options)),
        live_(!options.replay.has_value()),
        source_(OpenSource(options, human_err)),
        parser_(options.columns, options.load.delimiter, label_),
        recertifier_(NewRecertifier(options)),
        alerts_(options.on_alert) {
    load_ = WindowLoadOptions(options.load);  // in the body: GCC 12 ICEs on it as an initialiser
    if (!options.serve.empty()) {
      dashboard_ = std::make_unique<monitor::Dashboard>(options.serve);
      human_err_ << "lyapcert monitor: dashboard at http://" << dashboard_->host() << ":"
                 << dashboard_->port() << "/\n";
      if (!monitor::IsLoopbackHost(dashboard_->host())) {
        human_err_ << "lyapcert monitor: warning: the dashboard on " << dashboard_->host()
                   << " is not on a loopback address: anyone who can reach port "
                   << dashboard_->port() << " can read the live data (there is no "
                   << "authentication)\n";
      }
    }
    human_err_ << "lyapcert monitor: " << (live_ ? "following " : "replaying ") << label_
               << ", window "
               << (options.window ? FormatNumber(*options.window) + " s"
                                  : std::string("30 s or 100 sample intervals if longer"))
               << ", every " << FormatNumber(options.every) << " s\n";
    human_err_.flush();
  }

  MonitorSummary Run() {
    std::string line;
    bool running = true;
    while (running) {
      if (StopRequested(options_)) {
        summary_.end = MonitorEnd::kStopRequested;
        human_err_ << "lyapcert monitor: stop requested; stopping\n";
        break;
      }
      for (const std::string& note : alerts_.Reap()) Note(note);
      const LineSource::Event event = source_->Next(&line, kPollMs);
      const std::string notice = source_->TakeNotice();
      if (!notice.empty()) Note(notice);
      running = Handle(event, line);
      // Live: when a backlog is buffered, due evaluations merge into one on
      // the newest rows. Replay: every due evaluation is made in turn.
      if (due_ && (!live_ || !source_->Backlog() || !running)) Evaluate();
    }
    if (dashboard_) dashboard_->Stop();
    WriteLastCertificate();
    human_err_ << "lyapcert monitor: " << summary_.rows << " rows, " << summary_.malformed_rows
               << " malformed lines skipped, " << summary_.evaluations << " evaluations, "
               << summary_.alerts << " alerts\n";
    human_err_.flush();
    return std::move(summary_);
  }

 private:
  void Note(const std::string& text) { human_err_ << "lyapcert monitor: " << text << '\n'; }

  // Returns false when the run ends (the source's end, the idle timeout).
  bool Handle(LineSource::Event event, const std::string& line) {
    switch (event) {
      case LineSource::Event::kLine:
        if (!skip_until_restart_) HandleLine(line);
        return true;
      case LineSource::Event::kRestart:
        ++summary_.restarts;
        parser_.Restart();
        resolution_.NewStream();
        skip_until_restart_ = false;
        return true;
      case LineSource::Event::kIdle:
        if (options_.idle_timeout > 0 &&
            std::chrono::duration<double>(Clock::now() - last_row_wall_).count() >=
                options_.idle_timeout) {
          Note("no new row for " + FormatNumber(options_.idle_timeout) + " s; stopping");
          summary_.end = MonitorEnd::kIdleTimeout;
          return false;
        }
        return true;
      case LineSource::Event::kEnd:
        return false;
    }
    return true;
  }

  void HandleLine(const std::string& line) {
    RowParser::Result result;
    try {
      result = parser_.Feed(line);
    } catch (const InputError& error) {
      if (options_.listen.empty()) throw;
      // A client with a bad header is ignored until the next connection.
      Note(std::string(error.what()) + "; ignoring this client");
      ++summary_.malformed_rows;
      skip_until_restart_ = true;
      return;
    }
    if (result == RowParser::Result::kMalformed) {
      ReportMalformed(parser_.error());
    } else if (result == RowParser::Result::kHeader && parser_.layout_changed()) {
      StartNewRun();
    } else if (result == RowParser::Result::kRow && Pace(parser_.time())) {
      AcceptRow();
    }
  }

  // A restarted stream with other columns (a rotated file from another
  // logger, another client) is another loop: the run goes on, as a new one
  // (docs/monitor.md, "Restarts"). The last certificate of the old columns
  // is not carried over.
  void StartNewRun() {
    Note("the stream's columns changed (now " + std::to_string(parser_.layout().axes) +
         " axes: " + JoinNames(parser_.layout().axis_names) +
         "); starting a new run: a new window, certificate and resolution");
    recertifier_->AwaitLearning();
    recertifier_ = NewRecertifier(options_);
    window_.reset();
    resolution_.Clear();
    stream_started_ = false;
    ++summary_.layout_changes;
  }

  void ReportMalformed(const std::string& message) {
    ++summary_.malformed_rows;
    if (summary_.malformed_rows <= kMalformedShown) {
      Note("skipped malformed line: " + message);
    } else if (summary_.malformed_rows % kMalformedEvery == 0) {
      Note(std::to_string(summary_.malformed_rows) +
           " malformed lines skipped so far (latest: " + message + ")");
    }
  }

  // Paces a replay: row time t is due at wall start + (t − t0) / speed.
  // Returns false if a stop was requested while waiting.
  bool Pace(double t) {
    if (live_ || std::isinf(*options_.replay)) return true;
    if (!replay_started_) {
      replay_started_ = true;
      replay_wall_start_ = Clock::now();
      replay_log_start_ = t;
      return true;
    }
    const auto target = replay_wall_start_ +
                        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                            (t - replay_log_start_) / *options_.replay));
    while (true) {
      if (StopRequested(options_)) return false;
      const auto now = Clock::now();
      if (now >= target) return true;
      std::this_thread::sleep_for(
          std::min<Clock::duration>(target - now, std::chrono::milliseconds(kPollMs)));
    }
  }

  // The row enters the window; rows older than `window` leave it; an
  // evaluation is due at the next multiple of `every` after the stream's start.
  void AcceptRow() {
    const double t = parser_.time();
    if (!window_) {
      window_ = std::make_unique<monitor::RingWindow>(parser_.layout().width(),
                                                      options_.max_window_samples);
    }
    if (!window_->empty() && !(t > window_->back_time())) {
      // A restarted stream whose clock went back: a new run, a new window.
      Note("time went back to " + FormatNumber(t, 8) + " after a restart; starting a new window");
      window_->Clear();
      resolution_.Clear();
      stream_started_ = false;
    }
    if (!stream_started_) {
      stream_started_ = true;
      stream_start_ = t;
      next_tick_ = t + options_.every;
    }
    resolution_.Push(parser_.layout(), parser_.values());
    if (window_->Push(t, parser_.values())) {
      ++summary_.dropped_for_capacity;
      if (!capacity_warned_) {
        capacity_warned_ = true;
        Note("more than " + std::to_string(options_.max_window_samples) +
             " samples in the window; the oldest are dropped (shorter window)");
      }
    }
    ChooseWindow(t);
    window_->DropBefore(t - window_seconds_);
    ++summary_.rows;
    last_row_wall_ = Clock::now();
    if (t >= next_tick_) due_ = true;
  }

  // Without --window: the window follows the median of the stream's first
  // intervals until 10 are seen (MonitorWindowSeconds), then stays.
  void ChooseWindow(double t) {
    if (window_chosen_) return;
    if (last_time_ && t > *last_time_) first_intervals_.push_back(t - *last_time_);
    last_time_ = t;
    if (first_intervals_.empty()) return;
    std::vector<double> sorted = first_intervals_;
    std::nth_element(sorted.begin(),
                     sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    window_seconds_ = MonitorWindowSeconds(sorted[sorted.size() / 2]);
    if (first_intervals_.size() >= kWindowIntervals) {
      window_chosen_ = true;
      if (window_seconds_ > kDefaultWindowSeconds) {
        Note("window " + FormatNumber(window_seconds_) + " s: 100 sample intervals of " +
             FormatNumber(sorted[sorted.size() / 2]) + " s (give --window to choose another)");
      }
    }
  }

  void Evaluate() {
    due_ = false;
    if (!window_ || window_->empty()) return;
    const double t = window_->back_time();
    next_tick_ =
        stream_start_ + options_.every * (std::floor((t - stream_start_) / options_.every) + 1);
    bool have_data = false;
    MonitorEvaluation evaluation = Judge(t, &have_data);
    const std::vector<std::string>& axes = parser_.layout().axis_names;
    // An alert fires when a full window turns not_certified; it is re-armed
    // by the next certified window (not by an inconclusive one).
    if (evaluation.status == Verdict::kCertified) alert_armed_ = true;
    evaluation.alert =
        evaluation.status == Verdict::kNotCertified && evaluation.window_full && alert_armed_;
    json_out_ << MonitorEvaluationJson(evaluation, axes) << '\n';
    json_out_.flush();
    human_err_ << HumanLine(evaluation, axes) << '\n';
    if (evaluation.alert) RaiseAlert(evaluation, axes);
    human_err_.flush();
    previous_ = evaluation.status;
    if (dashboard_) {
      dashboard_->Publish(
          DashboardJson(evaluation, axes, have_data ? &recertifier_->window_dataset() : nullptr,
                        window_seconds_, label_),
          MonitorEvaluationJson(evaluation, axes));
    }
    ++summary_.evaluations;
    summary_.latencies_ms.push_back(evaluation.latency_ms);
    if (options_.on_evaluation) options_.on_evaluation(evaluation);
    summary_.last = std::move(evaluation);
  }

  // The window's verdict at log time t (the recertifier's), timed.
  MonitorEvaluation Judge(double t, bool* have_data) {
    // A replay lets a background learning finish first, as the log time
    // between two evaluations would live (learning takes a fraction of
    // --every): the verdicts do not depend on the replay speed or the load.
    if (!live_) recertifier_->AwaitLearning();
    const auto started = Clock::now();
    MonitorEvaluation evaluation;
    try {
      // The sensor's grid as the stream so far shows it, unless given.
      LoadOptions load = load_;
      if (load.resolution.empty()) load.resolution = resolution_.Resolution();
      evaluation = recertifier_->Evaluate(window_->ToSeries(parser_.layout(), label_), load);
      *have_data = true;
    } catch (const InputError& error) {
      evaluation.status = Verdict::kInconclusive;
      evaluation.reason = std::string("window not usable: ") + error.what();
    }
    evaluation.latency_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - started).count();
    evaluation.t = t;
    evaluation.samples = static_cast<Eigen::Index>(window_->size());
    evaluation.window_span = t - window_->front_time();
    evaluation.window_full = t - stream_start_ >= window_seconds_ * (1 - kWindowSlack);
    evaluation.malformed_rows = summary_.malformed_rows;
    return evaluation;
  }

  void RaiseAlert(const MonitorEvaluation& evaluation, const std::vector<std::string>& axes) {
    alert_armed_ = false;
    ++summary_.alerts;
    human_err_ << "ALERT t=" << FormatNumber(evaluation.t, 8)
               << ": stability can no longer be certified\n";
    if (!alerts_.enabled()) return;
    const std::string problem =
        alerts_.Run({{"LYAPCERT_T", FormatNumber(evaluation.t, 12)},
                     {"LYAPCERT_STATUS", std::string(to_string(evaluation.status))},
                     {"LYAPCERT_PREVIOUS_STATUS", std::string(to_string(previous_))},
                     {"LYAPCERT_LAMBDA_MAX", FormatNumber(evaluation.lambda_max, 12)},
                     {"LYAPCERT_REASON", evaluation.reason},
                     {"LYAPCERT_SOURCE", label_},
                     {"LYAPCERT_JSON", MonitorEvaluationJson(evaluation, axes)}});
    if (!problem.empty()) Note(problem);
  }

  void WriteLastCertificate() {
    if (options_.json_path.empty()) return;
    if (!recertifier_->last_result() || !recertifier_->dataset()) {
      Note("no window was certified or evaluated; " + options_.json_path + " not written");
      return;
    }
    try {
      WriteFileAtomically(options_.json_path,
                          CertificateJson(*recertifier_->last_result(), *recertifier_->dataset(),
                                          options_.certify));
      Note("last certificate written to " + options_.json_path);
    } catch (const InputError& error) {
      Note(error.what());
      summary_.output_error = error.what();
    }
  }

  const MonitorOptions& options_;
  std::ostream& json_out_;
  std::ostream& human_err_;
  const std::string label_;
  const bool live_;
  LoadOptions load_;
  std::unique_ptr<LineSource> source_;
  std::unique_ptr<monitor::Dashboard> dashboard_;
  RowParser parser_;
  std::unique_ptr<monitor::RingWindow> window_;
  monitor::ResolutionTracker resolution_;
  std::unique_ptr<monitor::Recertifier> recertifier_;
  monitor::AlertRunner alerts_;
  MonitorSummary summary_;

  Verdict previous_ = Verdict::kNotRun;
  bool alert_armed_ = true;
  bool stream_started_ = false;  // a row of the current stream arrived
  double stream_start_ = 0;      // its first time stamp
  double next_tick_ = 0;
  bool due_ = false;
  bool skip_until_restart_ = false;
  bool capacity_warned_ = false;
  static constexpr std::size_t kWindowIntervals = 10;
  // The window's length: --window, else chosen from the first intervals.
  double window_seconds_ = options_.window.value_or(kDefaultWindowSeconds);
  bool window_chosen_ = options_.window.has_value();
  std::vector<double> first_intervals_;
  std::optional<double> last_time_;  // the previous row's, while the window is chosen
  Clock::time_point replay_wall_start_;
  double replay_log_start_ = 0;
  bool replay_started_ = false;
  Clock::time_point last_row_wall_ = Clock::now();
};

}  // namespace

double MonitorWindowSeconds(double median_interval) {
  constexpr double kSamples = 100;
  return std::isfinite(median_interval) && median_interval > 0
             ? std::max(kDefaultWindowSeconds, kSamples * median_interval)
             : kDefaultWindowSeconds;
}

std::string MonitorEvaluationJson(const MonitorEvaluation& evaluation,
                                  const std::vector<std::string>& axes) {
  return BriefJson(evaluation, axes).dump();
}

void MonitorOptions::Validate() const {
  using internal::RequireOption;
  if (source.empty() && listen.empty()) {
    throw InputError("", 0, "source",
                     "give a file to follow, '-' for stdin, or a listen address HOST:PORT");
  }
  if (!source.empty() && !listen.empty()) {
    throw InputError("", 0, "listen", "give either a source file or a listen address, not both");
  }
  if (window) {
    RequireOption(*window > 0 && std::isfinite(*window), "window", "a positive number of seconds",
                  *window);
  }
  RequireOption(every > 0 && std::isfinite(every), "every", "a positive number of seconds", every);
  RequireOption(confirm >= 0 && std::isfinite(confirm), "confirm", "a number of seconds >= 0",
                confirm);
  if (replay) RequireOption(*replay > 0, "replay", "a positive speed or infinity", *replay);
  if (replay && !listen.empty()) {
    throw InputError("", 0, "replay", "a TCP stream cannot be replayed; it needs a file or '-'");
  }
  RequireOption(max_window_samples >= 16, "max_window_samples", ">= 16",
                static_cast<double>(max_window_samples));
  RequireOption(idle_timeout >= 0 && std::isfinite(idle_timeout), "idle_timeout", ">= 0 seconds",
                idle_timeout);
  RequireOption(relearn_every >= 0, "relearn_every", ">= 0", static_cast<double>(relearn_every));
  certify.Validate();
}

MonitorSummary RunMonitor(const MonitorOptions& options, std::ostream& json_out,
                          std::ostream& human_err) {
  options.Validate();
  MonitorRun run(options, json_out, human_err);
  return run.Run();
}

}  // namespace lyapcert
