// Timeliness of the monitor on a replayed log: a loop well damped for two
// minutes loses its damping at t = 120 s. With --window 30 --every 2 the
// status must turn to not_certified soon after, and never before.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "lyapcert/certificate.h"
#include "lyapcert/monitor.h"
#include "lyapcert/simulate.h"
#include "monitor/scenario.h"

namespace lyapcert {
namespace {

constexpr double kChangeTime = 120;
// The bound this test holds the monitor to (log seconds after the change);
// docs/monitor.md gives the measured delay.
constexpr double kMaxAlertDelay = 20;

class MonitorReplay : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                     ("lyapcert_monitor_replay_" + std::to_string(::getpid())));
    std::filesystem::create_directories(*dir_);
    log_ = new std::string((*dir_ / "losing_damping.csv").string());
    WriteCsv(Simulate(monitor::LosingDampingSpec(170, kChangeTime)), *log_);

    MonitorOptions options;
    options.source = *log_;
    options.window = 30;
    options.every = 2;
    options.replay = std::numeric_limits<double>::infinity();
    options.json_path = (*dir_ / "last.json").string();
    evaluations_ = new std::vector<MonitorEvaluation>;
    options.on_evaluation = [](const MonitorEvaluation& e) { evaluations_->push_back(e); };
    std::ostringstream json, human;
    summary_ = new MonitorSummary(RunMonitor(options, json, human));
    json_ = new std::string(json.str());
    human_ = new std::string(human.str());
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
    delete log_;
    delete evaluations_;
    delete summary_;
    delete json_;
    delete human_;
  }

  static std::filesystem::path* dir_;
  static std::string* log_;
  static std::vector<MonitorEvaluation>* evaluations_;
  static MonitorSummary* summary_;
  static std::string* json_;
  static std::string* human_;
};

std::filesystem::path* MonitorReplay::dir_ = nullptr;
std::string* MonitorReplay::log_ = nullptr;
std::vector<MonitorEvaluation>* MonitorReplay::evaluations_ = nullptr;
MonitorSummary* MonitorReplay::summary_ = nullptr;
std::string* MonitorReplay::json_ = nullptr;
std::string* MonitorReplay::human_ = nullptr;

TEST_F(MonitorReplay, EndsCleanlyWithOneEvaluationEveryTwoSecondsOfLogTime) {
  EXPECT_EQ(summary_->end, MonitorEnd::kSourceEnded);
  EXPECT_EQ(summary_->malformed_rows, 0u);
  EXPECT_EQ(summary_->rows, 17001u);
  // Ticks at 2, 4, ..., 170 s of log time.
  ASSERT_EQ(evaluations_->size(), 85u);
  for (std::size_t i = 0; i < evaluations_->size(); ++i) {
    EXPECT_NEAR((*evaluations_)[i].t, 2.0 * static_cast<double>(i + 1), 1e-9);
  }
}

TEST_F(MonitorReplay, NoFalseAlarmOnTheStablePartOnceTheWindowIsFull) {
  int full_stable = 0, certified = 0, false_alarms = 0;
  for (const MonitorEvaluation& e : *evaluations_) {
    if (!e.window_full || e.t >= kChangeTime) continue;
    ++full_stable;
    if (e.status == Verdict::kCertified) ++certified;
    if (e.status == Verdict::kNotCertified) ++false_alarms;
  }
  EXPECT_EQ(full_stable, 45);  // t = 30, 32, ..., 118
  EXPECT_EQ(false_alarms, 0);
  // Not vacuous: the stable loop is positively certified, not just unjudged.
  EXPECT_EQ(certified, full_stable);
}

TEST_F(MonitorReplay, AlertsWithinTheBoundAfterTheLoopLosesItsDamping) {
  double alert_time = std::numeric_limits<double>::quiet_NaN();
  for (const MonitorEvaluation& e : *evaluations_) {
    if (e.t > kChangeTime && e.status == Verdict::kNotCertified) {
      alert_time = e.t;
      break;
    }
  }
  ASSERT_TRUE(std::isfinite(alert_time)) << "never alerted";
  const double delay = alert_time - kChangeTime;
  EXPECT_GT(delay, 0);
  EXPECT_LE(delay, kMaxAlertDelay);
  std::cout << "[ measured ] alert delay " << delay << " s of log time\n";
  // Once the growth is in the window it stays uncertified.
  for (const MonitorEvaluation& e : *evaluations_) {
    if (e.t >= alert_time) EXPECT_EQ(e.status, Verdict::kNotCertified) << "t = " << e.t;
  }
  EXPECT_EQ(summary_->alerts, 1u);
}

TEST_F(MonitorReplay, PrintsOneJsonLinePerEvaluationWithTheDocumentedFields) {
  std::istringstream lines(*json_);
  std::string line;
  std::size_t count = 0;
  while (std::getline(lines, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    for (const char* key : {"t", "status", "lambda_max", "epsilon", "ultimate_bound",
                            "violation_rate", "latency_ms", "learning", "alert"}) {
      EXPECT_TRUE(j.contains(key)) << key << " missing in " << line;
    }
    EXPECT_TRUE(j["ultimate_bound"].is_array());
    // Empty only before the first certificate has been learned (t = 2).
    const std::string reason = j["reason"];
    if (reason.rfind("no certificate to verify yet", 0) != 0) {
      EXPECT_EQ(j["ultimate_bound"].size(), 1u) << line;
    }
    const std::string status = j["status"];
    EXPECT_TRUE(status == "certified" || status == "not_certified" || status == "inconclusive")
        << status;
    EXPECT_GE(j["latency_ms"].get<double>(), 0);
    ++count;
  }
  EXPECT_EQ(count, evaluations_->size());
  EXPECT_NE(human_->find("ALERT t="), std::string::npos);
}

TEST_F(MonitorReplay, CertifiedWindowsStateBoundsSmallerThanTheErrorsSeen) {
  for (const MonitorEvaluation& e : *evaluations_) {
    if (e.status != Verdict::kCertified) continue;
    EXPECT_GT(e.lambda_max, 0);
    EXPECT_NEAR(e.lambda, 0.5 * e.lambda_max, 1e-9 + 0.1 * e.lambda_max);
    ASSERT_EQ(e.ultimate_bound.size(), 1u);
    EXPECT_GT(e.ultimate_bound[0], 0);
    EXPECT_GE(e.violation_rate, 0);
    EXPECT_LE(e.violation_rate, 1);
    EXPECT_LE(e.judged_until, e.t);
    EXPECT_GE(e.judged_until, e.t - e.window_span / 2);
    EXPECT_EQ(e.q.rows(), 2);
  }
}

TEST_F(MonitorReplay, WritesTheLastCertificateOnExit) {
  std::ifstream in(*dir_ / "last.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["verdict"], "not_certified");
  EXPECT_EQ(j["schema_version"], kSchemaVersion);
}

}  // namespace
}  // namespace lyapcert
