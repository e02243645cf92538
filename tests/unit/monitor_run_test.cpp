// RunMonitor end to end on small streams: options, malformed lines, a
// followed file that is truncated, stdin, TCP, alerts, stop requests, and the
// dashboard's HTTP endpoints.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "lyapcert/certificate.h"
#include "lyapcert/error.h"
#include "lyapcert/monitor.h"
#include "lyapcert/simulate.h"
#include "monitor/dashboard.h"
#include "support/temp_dir.h"

namespace lyapcert {
namespace {

constexpr double kMax = std::numeric_limits<double>::infinity();
// Bounds on waiting loops (events, not durations, are asserted).
constexpr int kWaitMs = 20;
constexpr int kMaxTries = 500;

// Every directory of this binary carries its name.
class TempDir : public testing::TempDir {
 public:
  TempDir() : testing::TempDir("lyapcert_monitor_run") {}
};

// A short stable log: a decaying oscillation from an initial error.
std::string ShortLog(double duration = 12) {
  SimulationSpec spec;
  spec.axes = {"x"};
  spec.stiffness = Eigen::MatrixXd::Constant(1, 1, 4.0);
  spec.damping = Eigen::MatrixXd::Constant(1, 1, 1.2);
  spec.duration = duration;
  spec.sample_period = 0.01;
  spec.initial_error = Eigen::VectorXd::Constant(1, 1.0);
  spec.sensor_noise = 0.002;
  spec.seed = 7;
  const RawSeries series = Simulate(spec);
  std::ostringstream out;
  out.precision(17);
  out << "time,x_ref,x\n";
  for (Eigen::Index i = 0; i < series.time.size(); ++i) {
    out << series.time(i) << ',' << series.reference(i, 0) << ',' << series.state(i, 0) << '\n';
  }
  return out.str();
}

std::string OptionError(MonitorOptions options) {
  try {
    std::ostringstream json, human;
    (void)RunMonitor(options, json, human);
  } catch (const InputError& error) {
    return error.what();
  }
  return "no error";
}

MonitorOptions Replay(const std::string& path, double every = 5) {
  MonitorOptions options;
  options.source = path;
  options.window = 10;
  options.every = every;
  options.replay = kMax;
  return options;
}

TEST(MonitorRun, BadOptionsNameTheFlagAndTheValue) {
  MonitorOptions none;
  EXPECT_EQ(OptionError(none),
            "column 'source': give a file to follow, '-' for stdin, or a listen address HOST:PORT");
  MonitorOptions both = Replay("log.csv");
  both.listen = "127.0.0.1:0";
  EXPECT_EQ(OptionError(both),
            "column 'listen': give either a source file or a listen address, not both");
  MonitorOptions window = Replay("log.csv");
  window.window = 0;
  EXPECT_EQ(OptionError(window), "column 'window': must be a positive number of seconds, got 0");
  MonitorOptions every = Replay("log.csv");
  every.every = std::nan("");
  EXPECT_EQ(OptionError(every), "column 'every': must be a positive number of seconds, got nan");
  MonitorOptions confirm = Replay("log.csv");
  confirm.confirm = -1;
  EXPECT_EQ(OptionError(confirm), "column 'confirm': must be a number of seconds >= 0, got -1");
  MonitorOptions replay = Replay("log.csv");
  replay.replay = -1;
  EXPECT_EQ(OptionError(replay), "column 'replay': must be a positive speed or infinity, got -1");
  MonitorOptions tcp_replay;
  tcp_replay.listen = "127.0.0.1:0";
  tcp_replay.replay = 2;
  EXPECT_EQ(OptionError(tcp_replay),
            "column 'replay': a TCP stream cannot be replayed; it needs a file or '-'");
  MonitorOptions certify = Replay("log.csv");
  certify.certify.neural.epochs = 0;
  EXPECT_EQ(OptionError(certify), "column 'epochs': must be >= 1, got 0");
  EXPECT_EQ(OptionError(Replay("/nonexistent/log.csv")),
            "/nonexistent/log.csv: cannot open the file to monitor: No such file or directory");
}

TEST(MonitorRun, ABadHeaderInAFileIsAnInputError) {
  TempDir dir;
  const std::string path = dir.File("log.csv");
  std::ofstream(path) << "time,a,b\n0,1,2\n";
  EXPECT_EQ(OptionError(Replay(path)),
            path +
                ":1: cannot tell the columns from header 'time,a,b': give the reference and "
                "state columns or the error columns");
}

TEST(MonitorRun, MalformedLinesAreCountedReportedAndSkipped) {
  TempDir dir;
  const std::string path = dir.File("log.csv");
  std::string log = ShortLog();
  // Damage a few rows in the middle of the stream.
  std::istringstream in(log);
  std::ostringstream damaged;
  std::string line;
  int row = 0;
  while (std::getline(in, line)) {
    if (row == 100) damaged << "garbage\n";
    if (row == 200) damaged << "1.5,abc,2\n";
    if (row == 300) line += ",extra";
    if (row == 400) damaged << "0.1,1,1\n";  // time goes back
    damaged << line << '\n';
    ++row;
  }
  std::ofstream(path) << damaged.str();
  std::ostringstream json, human;
  const MonitorSummary summary = RunMonitor(Replay(path), json, human);
  EXPECT_EQ(summary.end, MonitorEnd::kSourceEnded);
  EXPECT_EQ(summary.malformed_rows, 4u);
  EXPECT_EQ(summary.rows, 1200u);  // 1201 rows, one of them damaged
  EXPECT_EQ(summary.evaluations, 2u);
  EXPECT_NE(human.str().find("skipped malformed line: " + path + ":101: expected 3 fields, got 1"),
            std::string::npos)
      << human.str();
  EXPECT_NE(human.str().find("value 'abc' is not a finite number"), std::string::npos);
  EXPECT_NE(human.str().find("does not increase"), std::string::npos);
  // The count is in the JSON stream.
  std::istringstream lines(json.str());
  std::string last;
  while (std::getline(lines, line)) last = line;
  EXPECT_EQ(nlohmann::json::parse(last)["malformed_rows"], 4);
}

TEST(MonitorRun, EvaluatesEveryTickOfLogTimeAndBoundsTheWindow) {
  TempDir dir;
  const std::string path = dir.File("log.csv");
  std::ofstream(path) << ShortLog(12);
  MonitorOptions options = Replay(path, 4);
  options.window = 3;
  std::vector<MonitorEvaluation> seen;
  options.on_evaluation = [&](const MonitorEvaluation& e) { seen.push_back(e); };
  std::ostringstream json, human;
  const MonitorSummary summary = RunMonitor(options, json, human);
  ASSERT_EQ(seen.size(), 3u);
  for (std::size_t i = 0; i < seen.size(); ++i) {
    EXPECT_NEAR(seen[i].t, 4.0 * static_cast<double>(i + 1), 1e-9);
    EXPECT_TRUE(seen[i].window_full);
    EXPECT_NEAR(seen[i].window_span, 3.0, 1e-6);
    EXPECT_EQ(seen[i].samples, 301);
    EXPECT_GE(seen[i].latency_ms, 0);
  }
  EXPECT_EQ(summary.latencies_ms.size(), 3u);
}

// Without --window: 30 s at 100 Hz (100 intervals are 1 s), 100 intervals of
// a 1 Hz stream (a slow loop's capture spans minutes), chosen from the first
// intervals and said once.
TEST(MonitorRun, TheDefaultWindowHoldsAHundredSampleIntervals) {
  EXPECT_EQ(MonitorWindowSeconds(0.01), 30.0);
  EXPECT_EQ(MonitorWindowSeconds(1.0), 100.0);
  EXPECT_EQ(MonitorWindowSeconds(45.0), 4500.0);
  EXPECT_EQ(MonitorWindowSeconds(0.0), 30.0);
  TempDir dir;
  const std::string path = dir.File("log.csv");
  std::ofstream(path) << ShortLog(150);
  for (const double every : {0.01, 1.0}) {
    // The 100 Hz log, and every 100th row of it (1 Hz), with no window given.
    std::ifstream in(path);
    std::ostringstream kept;
    std::string line;
    for (int i = 0; std::getline(in, line); ++i) {
      if (i == 0 || (i - 1) % static_cast<int>(std::lround(every / 0.01)) == 0)
        kept << line << '\n';
    }
    const std::string thinned = dir.File("thinned.csv");
    std::ofstream(thinned) << kept.str();
    MonitorOptions options = Replay(thinned, 10);
    options.window.reset();
    std::vector<MonitorEvaluation> seen;
    options.on_evaluation = [&](const MonitorEvaluation& e) { seen.push_back(e); };
    std::ostringstream json, human;
    (void)RunMonitor(options, json, human);
    ASSERT_EQ(seen.size(), 15u);
    const double window = every < 0.1 ? 30 : 100;
    for (const MonitorEvaluation& e : seen) {
      EXPECT_EQ(e.window_full, e.t >= window) << "t = " << e.t << ", every " << every;
      EXPECT_LE(e.window_span, window + 1e-9);
    }
    EXPECT_NEAR(seen.back().window_span, window, 1e-6);
    EXPECT_EQ(human.str().find("window 100 s: 100 sample intervals") != std::string::npos,
              every > 0.1)
        << human.str();
  }
}

TEST(MonitorRun, RingBufferCapacityBoundsTheSamplesAndIsReported) {
  TempDir dir;
  const std::string path = dir.File("log.csv");
  std::ofstream(path) << ShortLog(12);
  MonitorOptions options = Replay(path, 12);
  options.window = 10;
  options.max_window_samples = 500;
  std::vector<MonitorEvaluation> seen;
  options.on_evaluation = [&](const MonitorEvaluation& e) { seen.push_back(e); };
  std::ostringstream json, human;
  const MonitorSummary summary = RunMonitor(options, json, human);
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].samples, 500);
  // The capacity, not the 10 s window, bounded the buffer all along.
  EXPECT_EQ(summary.dropped_for_capacity, 1201u - 500u);
  EXPECT_NE(human.str().find("more than 500 samples in the window"), std::string::npos);
}

TEST(MonitorRun, AStopRequestEndsTheRun) {
  TempDir dir;
  const std::string path = dir.File("log.csv");
  std::ofstream(path) << ShortLog(12);
  MonitorOptions options = Replay(path);
  std::atomic<bool> stop{true};
  options.stop = &stop;
  std::ostringstream json, human;
  const MonitorSummary summary = RunMonitor(options, json, human);
  EXPECT_EQ(summary.end, MonitorEnd::kStopRequested);
  EXPECT_EQ(summary.evaluations, 0u);
  EXPECT_NE(human.str().find("stop requested"), std::string::npos);
}

// A followed file that grows by a line with no end: the stop request is
// honoured within a second, and the overlong line is dropped with a notice.
TEST(MonitorRun, AStopIsHonouredWhileALineWithoutEndKeepsArriving) {
  TempDir dir;
  const std::string path = dir.File("log.csv");
  std::ofstream(path) << "time,x_ref,x\n0,0,1\n";
  MonitorOptions options;
  options.source = path;  // followed: live
  std::atomic<bool> stop{false};
  std::atomic<bool> writing{true};
  options.stop = &stop;
  std::thread writer([&] {
    std::ofstream out(path, std::ios::app);
    const std::string block(1 << 16, '9');
    while (writing.load()) {  // ≈ 64 MB/s: more than the line limit each 20 ms
      out << block;
      out.flush();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    stop.store(true);
  });
  std::ostringstream json, human;
  const auto started = std::chrono::steady_clock::now();
  const MonitorSummary summary = RunMonitor(options, json, human);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  writing.store(false);
  writer.join();
  stopper.join();
  EXPECT_EQ(summary.end, MonitorEnd::kStopRequested);
  EXPECT_LT(seconds, 1.5);
  EXPECT_NE(human.str().find("skipped a line longer than 1 MiB"), std::string::npos) << human.str();
}

TEST(MonitorRun, AStopDuringAPacedReplayWritesTheLastCertificate) {
  TempDir dir;
  const std::string path = dir.File("log.csv");
  std::ofstream(path) << ShortLog(12);
  MonitorOptions options = Replay(path, 2);
  options.replay = 1.0;  // real time: the stop comes long before the end
  options.json_path = dir.File("last.json");
  std::atomic<bool> stop{false};
  options.stop = &stop;
  // The first evaluation starts learning (off the evaluation path); the
  // second verifies the learned Q: stop after it.
  int seen = 0;
  options.on_evaluation = [&](const MonitorEvaluation&) {
    if (++seen == 2) stop.store(true);
  };
  std::ostringstream json, human;
  const MonitorSummary summary = RunMonitor(options, json, human);
  EXPECT_EQ(summary.end, MonitorEnd::kStopRequested);
  EXPECT_EQ(summary.evaluations, 2u);
  std::ifstream in(options.json_path);
  ASSERT_TRUE(in.good()) << human.str();
  const nlohmann::json certificate = nlohmann::json::parse(in);
  EXPECT_EQ(certificate["schema_version"], kSchemaVersion);
  EXPECT_EQ(certificate["verdict"], std::string(to_string(summary.last->status)));
}

TEST(MonitorRun, FollowsAGrowingFileAcrossATruncationUntilIdle) {
  TempDir dir;
  const std::string path = dir.File("live.csv");
  const std::string log = ShortLog(12);
  const std::size_t half = log.find('\n', log.size() / 2) + 1;
  std::ofstream(path) << log.substr(0, half);
  MonitorOptions options;
  options.source = path;
  options.window = 10;
  options.every = 100;
  options.idle_timeout = 1.0;
  std::ostringstream json, human;
  std::thread writer([&] {
    ::usleep(300 * 1000);
    std::ofstream(path, std::ios::app) << log.substr(half);
    ::usleep(300 * 1000);
    std::ofstream(path, std::ios::trunc) << "time,x_ref,x\n0,0,0\n0.01,0,0.001\n";
  });
  const MonitorSummary summary = RunMonitor(options, json, human);
  writer.join();
  EXPECT_EQ(summary.end, MonitorEnd::kIdleTimeout);
  EXPECT_EQ(summary.rows, 1203u);
  EXPECT_EQ(summary.restarts, 1u);
  EXPECT_EQ(summary.malformed_rows, 0u);
  EXPECT_NE(human.str().find("file truncated"), std::string::npos) << human.str();
  EXPECT_NE(human.str().find("time went back"), std::string::npos) << human.str();
  EXPECT_NE(human.str().find("no new row for 1 s; stopping"), std::string::npos);
}

// A long-running monitor whose file is replaced by one with other columns
// (another logger, another loop) goes on, as a new run: it says so, and the
// evaluations after it are of the new axes.
TEST(MonitorRun, ARotationToOtherColumnsStartsANewRun) {
  TempDir dir;
  const std::string path = dir.File("live.csv");
  std::ofstream(path) << ShortLog(6);
  MonitorOptions options;
  options.source = path;
  options.window = 4;
  options.every = 2;
  options.idle_timeout = 1.5;
  std::vector<MonitorEvaluation> seen;
  options.on_evaluation = [&](const MonitorEvaluation& e) { seen.push_back(e); };
  std::thread writer([&] {
    ::usleep(500 * 1000);
    const std::string other = dir.File("other.csv");
    {
      std::ofstream out(other);
      out << "time,a_ref,a,b_ref,b\n";
      for (int i = 0; i < 600; ++i) {
        const double t = 0.01 * i;
        out << t << ",0," << std::exp(-t) << ",0," << 0.5 * std::exp(-2 * t) << "\n";
      }
    }
    std::filesystem::rename(other, path);  // rotation: a new file at the path
  });
  std::ostringstream json, human;
  const MonitorSummary summary = RunMonitor(options, json, human);
  writer.join();
  EXPECT_EQ(summary.end, MonitorEnd::kIdleTimeout);
  EXPECT_EQ(summary.layout_changes, 1u);
  EXPECT_NE(human.str().find("the stream's columns changed (now 2 axes: a, b); starting a new run"),
            std::string::npos)
      << human.str();
  // The new run's clock starts again; its windows are judged (not refused).
  std::size_t first_new = 0;
  for (std::size_t i = 1; i < seen.size(); ++i) {
    if (seen[i].t < seen[i - 1].t) first_new = i;
  }
  ASSERT_GT(first_new, 0u) << "no evaluation of the new run";
  for (std::size_t i = first_new; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].reason.find("not usable"), std::string::npos) << seen[i].reason;
  }
  ASSERT_TRUE(summary.last.has_value());
  EXPECT_EQ(summary.last->samples, seen.back().samples);
}

TEST(MonitorRun, ReadsStandardInputToItsEnd) {
  TempDir dir;
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const int saved = ::dup(STDIN_FILENO);
  ::dup2(fds[0], STDIN_FILENO);
  ::close(fds[0]);
  const std::string log = ShortLog(12);
  std::thread writer([&] {
    std::size_t done = 0;
    while (done < log.size()) {
      const ssize_t n =
          ::write(fds[1], log.data() + done, std::min<std::size_t>(4096, log.size() - done));
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    ::close(fds[1]);
  });
  MonitorOptions options = Replay("-", 6);
  options.json_path = dir.File("last.json");
  std::ostringstream json, human;
  const MonitorSummary summary = RunMonitor(options, json, human);
  writer.join();
  ::dup2(saved, STDIN_FILENO);
  ::close(saved);
  EXPECT_EQ(summary.end, MonitorEnd::kSourceEnded);
  EXPECT_EQ(summary.rows, 1201u);
  EXPECT_EQ(summary.evaluations, 2u);
  EXPECT_TRUE(std::filesystem::exists(options.json_path));
  EXPECT_NE(human.str().find("replaying <stdin>"), std::string::npos);
}

int FreePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  ::inet_pton(AF_INET, "127.0.0.1", &addr.sin_addr);
  ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
  socklen_t length = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &length);
  ::close(fd);
  return ntohs(addr.sin_port);
}

int Connect(int port) {
  for (int i = 0; i < kMaxTries; ++i) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    ::inet_pton(AF_INET, "127.0.0.1", &addr.sin_addr);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) == 0) return fd;
    ::close(fd);
    ::usleep(kWaitMs * 1000);
  }
  return -1;
}

void SendAll(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::send(fd, text.data() + done, text.size() - done, MSG_NOSIGNAL);
    if (n <= 0) return;
    done += static_cast<std::size_t>(n);
  }
}

TEST(MonitorRun, TakesRowsOverTcpFromOneClientAfterAnother) {
  const int port = FreePort();
  MonitorOptions options;
  options.listen = "127.0.0.1:" + std::to_string(port);
  options.window = 10;
  options.every = 100;
  std::atomic<bool> stop{false};
  options.stop = &stop;
  const std::string log = ShortLog(6);
  std::ostringstream json, human;
  MonitorSummary summary;
  std::thread monitor([&] { summary = RunMonitor(options, json, human); });
  const int first = Connect(port);
  ASSERT_GE(first, 0);
  SendAll(first, log);
  ::close(first);
  // A client with a bad header is ignored, not fatal.
  const int bad = Connect(port);
  ASSERT_GE(bad, 0);
  SendAll(bad, "time,a,b\n1,2,3\n");
  ::close(bad);
  const int second = Connect(port);
  ASSERT_GE(second, 0);
  SendAll(second, "time,x_ref,x\n100,0,0.5\n100.01,0,0.49\n");
  ::close(second);
  ::usleep(500 * 1000);
  stop.store(true);
  monitor.join();
  EXPECT_EQ(summary.end, MonitorEnd::kStopRequested);
  EXPECT_EQ(summary.rows, 601u + 2u);
  EXPECT_EQ(summary.restarts, 3u);
  EXPECT_EQ(summary.malformed_rows, 1u);
  EXPECT_NE(human.str().find("ignoring this client"), std::string::npos) << human.str();
}

// A loop with negative damping from t = 0 (e^{0.3 t}), 100 Hz, `duration` s.
// `errors_only`: the log holds the errors alone (no reference, no input),
// as when a loop's errors are logged without what drove them.
void WriteDivergingLog(const std::string& path, double duration, bool errors_only = false) {
  SimulationSpec spec;
  spec.axes = {"x"};
  spec.stiffness = Eigen::MatrixXd::Constant(1, 1, 4.0);
  spec.damping = Eigen::MatrixXd::Constant(1, 1, -0.6);
  spec.duration = duration;
  spec.sample_period = 0.01;
  spec.initial_error = Eigen::VectorXd::Constant(1, 0.5);
  spec.sensor_noise = 0.002;
  spec.seed = 9;
  const RawSeries positions = Simulate(spec);
  WriteCsv(errors_only ? ToErrorSeries(positions) : positions, path);
}

TEST(MonitorRun, RunsTheAlertCommandWhenTheStatusTurnsToNotCertified) {
  TempDir dir;
  const std::string path = dir.File("diverging.csv");
  WriteDivergingLog(path, 12);
  MonitorOptions options = Replay(path, 6);
  options.confirm = 0;  // the alert at the first not_certified window (see below for 4 s)
  const std::string out = dir.File("alerts.txt");
  options.on_alert =
      "echo \"$LYAPCERT_STATUS $LYAPCERT_PREVIOUS_STATUS $LYAPCERT_T\" >> '" + out + "'";
  std::ostringstream json, human;
  const MonitorSummary summary = RunMonitor(options, json, human);
  ASSERT_EQ(summary.evaluations, 2u);
  ASSERT_EQ(summary.last->status, Verdict::kNotCertified) << summary.last->reason;
  EXPECT_EQ(summary.alerts, 1u);
  std::string text;
  for (int i = 0; i < kMaxTries && text.empty(); ++i) {
    std::ifstream in(out);
    std::getline(in, text);
    if (text.empty()) ::usleep(kWaitMs * 1000);
  }
  // The window (10 s) is full from t = 10 on: the t = 6 evaluation (no
  // certificate yet, learning in the background: inconclusive) is not an
  // alert, the t = 12 one is.
  EXPECT_EQ(text, "not_certified inconclusive 12");
}

// In a log of errors alone a not_certified verdict stands (and alerts) only
// once it has lasted `confirm` seconds of log time (a push the log does not
// hold looks like growth while it lasts); until then the status is
// inconclusive and says why.
// The 20 s diverging loop replayed every 2 s with a 4 s confirmation: every
// evaluation, and the summary.
std::vector<MonitorEvaluation> ReplayDiverging(bool errors_only, MonitorSummary* summary) {
  TempDir dir;
  const std::string path = dir.File("diverging.csv");
  WriteDivergingLog(path, 20, errors_only);
  MonitorOptions options = Replay(path, 2);
  options.confirm = 4;
  std::vector<MonitorEvaluation> seen;
  options.on_evaluation = [&](const MonitorEvaluation& e) { seen.push_back(e); };
  std::ostringstream json, human;
  *summary = RunMonitor(options, json, human);
  return seen;
}

TEST(MonitorRun, ANotCertifiedVerdictAlertsOnceItHasLastedTheConfirmationTime) {
  MonitorSummary summary;
  const std::vector<MonitorEvaluation> seen = ReplayDiverging(/*errors_only=*/true, &summary);
  EXPECT_EQ(summary.alerts, 1u);
  double pending_since = -1, alerted = -1;
  for (const MonitorEvaluation& e : seen) {
    if (e.status == Verdict::kInconclusive &&
        e.reason.find("an alert needs it to last 4 s") != std::string::npos && pending_since < 0) {
      pending_since = e.t;
    }
    if (e.alert) alerted = e.t;
  }
  ASSERT_GE(pending_since, 0) << "no pending not_certified verdict";
  ASSERT_GE(alerted, 0) << "no alert";
  EXPECT_GE(alerted - pending_since, 4.0);
  EXPECT_LE(alerted - pending_since, 6.0);
  EXPECT_EQ(summary.last->status, Verdict::kNotCertified) << summary.last->reason;
}

// Where the log holds its reference, growth it does not explain is the
// error's own: it stands, and alerts, at the first evaluation that shows it.
TEST(MonitorRun, GrowthTheLoggedReferenceDoesNotExplainAlertsAtOnce) {
  MonitorSummary summary;
  const std::vector<MonitorEvaluation> seen = ReplayDiverging(/*errors_only=*/false, &summary);
  EXPECT_EQ(summary.alerts, 1u);
  const MonitorEvaluation* first = nullptr;
  for (const MonitorEvaluation& e : seen) {
    EXPECT_EQ(e.reason.find("an alert needs it to last"), std::string::npos) << e.reason;
    if (first == nullptr && e.window_full && e.status == Verdict::kNotCertified) first = &e;
  }
  ASSERT_NE(first, nullptr) << "no full window not_certified";
  EXPECT_TRUE(first->alert) << "t = " << first->t;
  EXPECT_NE(first->reason.find("growth no input explains"), std::string::npos) << first->reason;
}

// A minimal HTTP/1.0 client: the response (headers and body) as text.
// Reads until the peer closes or `until` has arrived (for event streams).
std::string HttpGet(int port, const std::string& path, const std::string& until = "",
                    const std::string& host = "127.0.0.1") {
  const int fd = Connect(port);
  if (fd < 0) return "";
  SendAll(fd, "GET " + path + " HTTP/1.0\r\nHost: " + host + "\r\n\r\n");
  std::string response;
  char buffer[4096];
  while (until.empty() || response.find(until) == std::string::npos) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    response.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return response;
}

TEST(MonitorDashboard, ServesTheEmbeddedPageTheStateAndAnEventStream) {
  monitor::Dashboard dashboard("127.0.0.1:0");
  ASSERT_GT(dashboard.port(), 0);
  EXPECT_EQ(dashboard.host(), "127.0.0.1");
  const std::string page = HttpGet(dashboard.port(), "/");
  EXPECT_NE(page.find("200 OK"), std::string::npos);
  EXPECT_NE(page.find("text/html"), std::string::npos);
  EXPECT_NE(page.find("id=\"status\""), std::string::npos);
  EXPECT_NE(page.find("Content-Security-Policy: default-src 'self'"), std::string::npos);
  EXPECT_NE(HttpGet(dashboard.port(), "/app.js").find("EventSource('/events')"), std::string::npos);
  EXPECT_NE(HttpGet(dashboard.port(), "/style.css").find("text/css"), std::string::npos);
  EXPECT_NE(HttpGet(dashboard.port(), "/nothing").find("404"), std::string::npos);
  EXPECT_NE(HttpGet(dashboard.port(), "/state").find("{}"), std::string::npos);

  dashboard.Publish(R"({"t":1,"status":"certified","recent":{}})",
                    R"({"t":1,"status":"certified"})");
  dashboard.Publish(R"({"t":2,"status":"not_certified","recent":{}})",
                    R"({"t":2,"status":"not_certified"})");
  EXPECT_NE(HttpGet(dashboard.port(), "/state").find(R"("t":2,"status":"not_certified")"),
            std::string::npos);
  // The stream starts with the history, then the latest full event.
  const std::string events = HttpGet(dashboard.port(), "/events", "\"recent\":{}}\n\n");
  EXPECT_NE(events.find("text/event-stream"), std::string::npos);
  EXPECT_NE(
      events.find("event: history\ndata: [{\"t\":1,\"status\":\"certified\"},{\"t\":2,\"status\":"
                  "\"not_certified\"}]\n\n"),
      std::string::npos)
      << events;
  EXPECT_NE(events.find("event: evaluation\ndata: {\"t\":2,\"status\":\"not_certified\""),
            std::string::npos);
  dashboard.Stop();
}

TEST(MonitorDashboard, AnswersOnlyRequestsThatNameItByItsAddress) {
  EXPECT_TRUE(monitor::AcceptedHost("127.0.0.1:8080", "127.0.0.1", 8080));
  EXPECT_TRUE(monitor::AcceptedHost("localhost:8080", "127.0.0.1", 8080));
  EXPECT_TRUE(monitor::AcceptedHost("[::1]:8080", "127.0.0.1", 8080));
  EXPECT_TRUE(monitor::AcceptedHost("192.168.1.5:8080", "0.0.0.0", 8080));
  EXPECT_TRUE(monitor::AcceptedHost("127.0.0.1", "127.0.0.1", 8080));  // HTTP/1.0, no port
  EXPECT_FALSE(monitor::AcceptedHost("rebind.example:8080", "127.0.0.1", 8080));
  EXPECT_FALSE(monitor::AcceptedHost("127.0.0.1:9090", "127.0.0.1", 8080));
  EXPECT_FALSE(monitor::AcceptedHost("", "127.0.0.1", 8080));
  EXPECT_FALSE(monitor::AcceptedHost("127.0.0.1.rebind.example:8080", "127.0.0.1", 8080));

  monitor::Dashboard dashboard("127.0.0.1:0");
  const std::string port = std::to_string(dashboard.port());
  const std::string refused = HttpGet(dashboard.port(), "/state", "", "rebind.example:" + port);
  EXPECT_NE(refused.find("421"), std::string::npos) << refused;
  EXPECT_EQ(refused.find("rebind.example"), std::string::npos) << "the header is echoed";
  EXPECT_NE(HttpGet(dashboard.port(), "/state", "", "127.0.0.1:" + port).find("200 OK"),
            std::string::npos);
  EXPECT_NE(HttpGet(dashboard.port(), "/state", "", "localhost:" + port).find("200 OK"),
            std::string::npos);
}

// Every open page holds one event stream: a stated number of them are
// served, one more is refused with a message, and the page stays served.
TEST(MonitorDashboard, RefusesEventStreamsBeyondItsLimitAndKeepsServingThePage) {
  monitor::Dashboard dashboard("127.0.0.1:0");
  dashboard.Publish(R"({"t":1,"recent":{}})", R"({"t":1})");
  std::vector<int> open;
  for (int i = 0; i < monitor::kMaxDashboardStreams; ++i) {
    const int fd = Connect(dashboard.port());
    ASSERT_GE(fd, 0);
    SendAll(fd, "GET /events HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n");
    std::string head;
    char buffer[4096];
    while (head.find("event: evaluation") == std::string::npos) {
      const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
      ASSERT_GT(n, 0) << "stream " << i << " ended: " << head;
      head.append(buffer, static_cast<std::size_t>(n));
    }
    open.push_back(fd);
  }
  const std::string beyond = HttpGet(dashboard.port(), "/events");
  EXPECT_NE(beyond.find("503"), std::string::npos) << beyond;
  EXPECT_NE(beyond.find("too many live views open (16)"), std::string::npos) << beyond;
  EXPECT_NE(HttpGet(dashboard.port(), "/").find("200 OK"), std::string::npos);
  EXPECT_NE(HttpGet(dashboard.port(), "/state").find("200 OK"), std::string::npos);
  // A closed page frees its stream.
  ::close(open.back());
  open.pop_back();
  std::string again;
  for (int i = 0; i < kMaxTries && again.find("text/event-stream") == std::string::npos; ++i) {
    // The server sees the page gone when it next writes to it: publish.
    dashboard.Publish(R"({"t":2,"recent":{}})", R"({"t":2})");
    ::usleep(kWaitMs * 1000);
    again = HttpGet(dashboard.port(), "/events", "event: evaluation");
  }
  EXPECT_NE(again.find("text/event-stream"), std::string::npos) << again;
  for (int fd : open) ::close(fd);
  dashboard.Stop();
}

TEST(MonitorRun, WarnsThatANonLoopbackDashboardIsOpenToTheNetwork) {
  TempDir dir;
  const std::string path = dir.File("diverging.csv");
  WriteDivergingLog(path, 4);
  MonitorOptions options = Replay(path, 2);
  options.serve = "0.0.0.0:0";
  std::ostringstream json, human;
  (void)RunMonitor(options, json, human);
  EXPECT_NE(human.str().find("warning: the dashboard on 0.0.0.0 is not on a loopback address"),
            std::string::npos)
      << human.str();
  options.serve = "127.0.0.1:0";
  std::ostringstream json2, human2;
  (void)RunMonitor(options, json2, human2);
  EXPECT_EQ(human2.str().find("warning"), std::string::npos) << human2.str();
}

TEST(MonitorDashboard, AnAddressInUseIsAnInputError) {
  monitor::Dashboard first("127.0.0.1:0");
  try {
    monitor::Dashboard second("127.0.0.1:" + std::to_string(first.port()));
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()),
              "column 'serve': cannot serve the dashboard on '127.0.0.1:" +
                  std::to_string(first.port()) + "'");
  }
}

TEST(MonitorJson, WritesNullForNonFiniteNumbersAndOneLine) {
  MonitorEvaluation e;
  e.t = 3.5;
  e.status = Verdict::kInconclusive;
  e.lambda_max = std::nan("");
  e.ultimate_bound = {1.25, std::numeric_limits<double>::infinity()};
  e.reason = "line one\nline two";
  const std::string text = MonitorEvaluationJson(e, {"x", "y"});
  EXPECT_EQ(text.find('\n'), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["t"], 3.5);
  EXPECT_EQ(j["status"], "inconclusive");
  EXPECT_TRUE(j["lambda_max"].is_null());
  EXPECT_EQ(j["ultimate_bound"][0], 1.25);
  EXPECT_TRUE(j["ultimate_bound"][1].is_null());
  EXPECT_EQ(j["axes"], nlohmann::json::array({"x", "y"}));
  EXPECT_EQ(j["reason"], "line one\nline two");
}

}  // namespace
}  // namespace lyapcert
