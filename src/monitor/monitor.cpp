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
#include "monitor/alert.h"
#include "monitor/dashboard.h"
#include "monitor/recertify.h"
#include "monitor/row_parser.h"
#include "monitor/source.h"
#include "monitor/window.h"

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

}  // namespace

std::string MonitorEvaluationJson(const MonitorEvaluation& evaluation,
                                  const std::vector<std::string>& axes) {
  return BriefJson(evaluation, axes).dump();
}

void MonitorOptions::Validate() const {
  // The option field by name, its rule and value (the CLI names the flag).
  auto bad = [](const std::string& field, const std::string& rule, double value) {
    throw InputError("", 0, field, "must be " + rule + ", got " + FormatNumber(value, 6));
  };
  if (source.empty() && listen.empty()) {
    throw InputError("", 0, "source",
                     "give a file to follow, '-' for stdin, or a listen address HOST:PORT");
  }
  if (!source.empty() && !listen.empty()) {
    throw InputError("", 0, "listen", "give either a source file or a listen address, not both");
  }
  if (!(window > 0) || !std::isfinite(window))
    bad("window", "a positive number of seconds", window);
  if (!(every > 0) || !std::isfinite(every)) bad("every", "a positive number of seconds", every);
  if (replay && !(*replay > 0)) bad("replay", "a positive speed or infinity", *replay);
  if (replay && !listen.empty()) {
    throw InputError("", 0, "replay", "a TCP stream cannot be replayed; it needs a file or '-'");
  }
  if (max_window_samples < 16) {
    bad("max_window_samples", ">= 16", static_cast<double>(max_window_samples));
  }
  if (!(idle_timeout >= 0) || !std::isfinite(idle_timeout)) {
    bad("idle_timeout", ">= 0 seconds", idle_timeout);
  }
  if (relearn_every < 0) bad("relearn_every", ">= 0", relearn_every);
  certify.Validate();
}

MonitorSummary RunMonitor(const MonitorOptions& options, std::ostream& json_out,
                          std::ostream& human_err) {
  options.Validate();
  MonitorSummary summary;
  const std::string label = SourceLabel(options);
  const bool live = !options.replay.has_value();
  const bool tcp = !options.listen.empty();

  std::unique_ptr<LineSource> source;
  if (tcp) {
    int port = 0;
    source = monitor::OpenTcpSource(options.listen, &port);
    std::string host;
    int ignored = 0;
    monitor::ParseAddress(options.listen, "listen", &host, &ignored);
    human_err << "lyapcert monitor: listening for rows on " << host << ":" << port << "\n";
  } else if (options.source == "-") {
    source = monitor::OpenDescriptorSource(STDIN_FILENO);
  } else {
    source = monitor::OpenFileSource(options.source, live);
  }

  std::unique_ptr<monitor::Dashboard> dashboard;
  if (!options.serve.empty()) {
    dashboard = std::make_unique<monitor::Dashboard>(options.serve);
    human_err << "lyapcert monitor: dashboard at http://" << dashboard->host() << ":"
              << dashboard->port() << "/\n";
  }
  human_err << "lyapcert monitor: " << (live ? "following " : "replaying ") << label << ", window "
            << FormatNumber(options.window) << " s, every " << FormatNumber(options.every)
            << " s\n";
  human_err.flush();

  LoadOptions load = options.load;
  load.from.reset();
  load.to.reset();
  load.skip_bad_rows = false;

  RowParser parser(options.columns, options.load.delimiter, label);
  std::unique_ptr<monitor::RingWindow> window;
  monitor::Recertifier recertifier(options.certify, options.relearn_every, options.every);
  monitor::AlertRunner alerts(options.on_alert);

  Verdict previous = Verdict::kNotRun;
  bool alert_armed = true;
  bool stream_started = false;  // a row of the current stream arrived
  double stream_start = 0;      // its first time stamp
  double next_tick = 0;
  bool due = false;
  bool skip_until_restart = false;
  bool capacity_warned = false;
  Clock::time_point replay_wall_start;
  double replay_log_start = 0;
  bool replay_started = false;
  Clock::time_point last_row_wall = Clock::now();

  auto evaluate = [&] {
    due = false;
    if (!window || window->empty()) return;
    const double t = window->back_time();
    next_tick = stream_start + options.every * (std::floor((t - stream_start) / options.every) + 1);
    // A replay lets a background learning finish first, as the log time
    // between two evaluations would live (learning takes a fraction of
    // --every): the verdicts do not depend on the replay speed or the load.
    if (!live) recertifier.AwaitLearning();
    const auto started = Clock::now();
    MonitorEvaluation evaluation;
    bool have_data = false;
    try {
      evaluation = recertifier.Evaluate(window->ToSeries(parser.layout(), label), load);
      have_data = true;
    } catch (const InputError& error) {
      evaluation.status = Verdict::kInconclusive;
      evaluation.reason = std::string("window not usable: ") + error.what();
    }
    evaluation.latency_ms =
        std::chrono::duration<double, std::milli>(Clock::now() - started).count();
    evaluation.t = t;
    evaluation.samples = static_cast<Eigen::Index>(window->size());
    evaluation.window_span = t - window->front_time();
    evaluation.window_full = t - stream_start >= options.window * (1 - kWindowSlack);
    evaluation.malformed_rows = summary.malformed_rows;
    const std::vector<std::string>& axes = parser.layout().axis_names;

    // An alert fires when a full window turns not_certified; it is re-armed
    // by the next certified window (not by an inconclusive one).
    if (evaluation.status == Verdict::kCertified) alert_armed = true;
    evaluation.alert =
        evaluation.status == Verdict::kNotCertified && evaluation.window_full && alert_armed;
    json_out << MonitorEvaluationJson(evaluation, axes) << '\n';
    json_out.flush();
    human_err << HumanLine(evaluation, axes) << '\n';
    if (evaluation.alert) {
      alert_armed = false;
      ++summary.alerts;
      human_err << "ALERT t=" << FormatNumber(t, 8) << ": stability can no longer be certified\n";
      if (alerts.enabled()) {
        const std::string problem =
            alerts.Run({{"LYAPCERT_T", FormatNumber(t, 12)},
                        {"LYAPCERT_STATUS", std::string(to_string(evaluation.status))},
                        {"LYAPCERT_PREVIOUS_STATUS", std::string(to_string(previous))},
                        {"LYAPCERT_LAMBDA_MAX", FormatNumber(evaluation.lambda_max, 12)},
                        {"LYAPCERT_REASON", evaluation.reason},
                        {"LYAPCERT_SOURCE", label},
                        {"LYAPCERT_JSON", MonitorEvaluationJson(evaluation, axes)}});
        if (!problem.empty()) human_err << "lyapcert monitor: " << problem << '\n';
      }
    }
    human_err.flush();
    previous = evaluation.status;
    if (dashboard) {
      dashboard->Publish(
          DashboardJson(evaluation, axes, have_data ? &recertifier.window_dataset() : nullptr,
                        options.window, label),
          MonitorEvaluationJson(evaluation, axes));
    }
    ++summary.evaluations;
    summary.latencies_ms.push_back(evaluation.latency_ms);
    if (options.on_evaluation) options.on_evaluation(evaluation);
    summary.last = std::move(evaluation);
  };

  auto report_malformed = [&](const std::string& message) {
    ++summary.malformed_rows;
    if (summary.malformed_rows <= kMalformedShown) {
      human_err << "lyapcert monitor: skipped malformed line: " << message << '\n';
    } else if (summary.malformed_rows % kMalformedEvery == 0) {
      human_err << "lyapcert monitor: " << summary.malformed_rows
                << " malformed lines skipped so far (latest: " << message << ")\n";
    }
  };

  // Paces a replay: row time t is due at wall start + (t − t0) / speed.
  // Returns false if a stop was requested while waiting.
  auto pace = [&](double t) {
    if (live || std::isinf(*options.replay)) return true;
    if (!replay_started) {
      replay_started = true;
      replay_wall_start = Clock::now();
      replay_log_start = t;
      return true;
    }
    const auto target = replay_wall_start +
                        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                            (t - replay_log_start) / *options.replay));
    while (true) {
      if (StopRequested(options)) return false;
      const auto now = Clock::now();
      if (now >= target) return true;
      std::this_thread::sleep_for(
          std::min<Clock::duration>(target - now, std::chrono::milliseconds(kPollMs)));
    }
  };

  auto accept_row = [&] {
    const double t = parser.time();
    if (!window) {
      window = std::make_unique<monitor::RingWindow>(parser.layout().width(),
                                                     options.max_window_samples);
    }
    if (!window->empty() && !(t > window->back_time())) {
      // A restarted stream whose clock went back: a new run, a new window.
      human_err << "lyapcert monitor: time went back to " << FormatNumber(t, 8)
                << " after a restart; starting a new window\n";
      window->Clear();
      stream_started = false;
    }
    if (!stream_started) {
      stream_started = true;
      stream_start = t;
      next_tick = t + options.every;
    }
    if (window->Push(t, parser.values())) {
      ++summary.dropped_for_capacity;
      if (!capacity_warned) {
        capacity_warned = true;
        human_err << "lyapcert monitor: more than " << options.max_window_samples
                  << " samples in the window; the oldest are dropped (shorter window)\n";
      }
    }
    window->DropBefore(t - options.window);
    ++summary.rows;
    last_row_wall = Clock::now();
    if (t >= next_tick) due = true;
  };

  std::string line;
  bool running = true;
  while (running) {
    if (StopRequested(options)) {
      summary.end = MonitorEnd::kStopRequested;
      human_err << "lyapcert monitor: stop requested; stopping\n";
      break;
    }
    for (const std::string& note : alerts.Reap()) human_err << "lyapcert monitor: " << note << '\n';
    const LineSource::Event event = source->Next(&line, kPollMs);
    const std::string notice = source->TakeNotice();
    if (!notice.empty()) human_err << "lyapcert monitor: " << notice << '\n';
    switch (event) {
      case LineSource::Event::kLine: {
        if (skip_until_restart) break;
        RowParser::Result result;
        try {
          result = parser.Feed(line);
        } catch (const InputError& error) {
          if (!tcp) throw;
          // A client with a bad header is ignored until the next connection.
          human_err << "lyapcert monitor: " << error.what() << "; ignoring this client\n";
          ++summary.malformed_rows;
          skip_until_restart = true;
          break;
        }
        if (result == RowParser::Result::kMalformed) {
          report_malformed(parser.error());
        } else if (result == RowParser::Result::kRow) {
          if (!pace(parser.time())) break;
          accept_row();
        }
        break;
      }
      case LineSource::Event::kRestart:
        ++summary.restarts;
        parser.Restart();
        skip_until_restart = false;
        break;
      case LineSource::Event::kIdle:
        if (options.idle_timeout > 0 &&
            std::chrono::duration<double>(Clock::now() - last_row_wall).count() >=
                options.idle_timeout) {
          human_err << "lyapcert monitor: no new row for " << FormatNumber(options.idle_timeout)
                    << " s; stopping\n";
          summary.end = MonitorEnd::kIdleTimeout;
          running = false;
        }
        break;
      case LineSource::Event::kEnd:
        running = false;
        break;
    }
    // Live: when a backlog is buffered, due evaluations merge into one on
    // the newest rows. Replay: every due evaluation is made in turn.
    if (due && (!live || !source->Backlog() || !running)) evaluate();
  }

  if (dashboard) dashboard->Stop();
  if (!options.json_path.empty()) {
    if (recertifier.last_result() && recertifier.dataset()) {
      try {
        WriteFileAtomically(
            options.json_path,
            CertificateJson(*recertifier.last_result(), *recertifier.dataset(), options.certify));
        human_err << "lyapcert monitor: last certificate written to " << options.json_path << '\n';
      } catch (const InputError& error) {
        human_err << "lyapcert monitor: " << error.what() << '\n';
        summary.output_error = error.what();
      }
    } else {
      human_err << "lyapcert monitor: no window was certified or evaluated; " << options.json_path
                << " not written\n";
    }
  }
  human_err << "lyapcert monitor: " << summary.rows << " rows, " << summary.malformed_rows
            << " malformed lines skipped, " << summary.evaluations << " evaluations, "
            << summary.alerts << " alerts\n";
  human_err.flush();
  return summary;
}

}  // namespace lyapcert
