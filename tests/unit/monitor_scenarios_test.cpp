// The monitor on the verdict of docs/verdict.md (issue 11), replayed as fast
// as possible (--replay max): stable loops with moving references and gusts
// never alert; a loss of damping, a slowly growing oscillation and a sudden
// loss of altitude in a sparse quantised log alert soon after the change and
// stay not_certified while the growth lasts. docs/monitor.md gives the
// measured figures (printed here as "[ measured ]" lines).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "lyapcert/monitor.h"
#include "lyapcert/simulate.h"
#include "monitor/scenario.h"
#include "support/temp_dir.h"

namespace lyapcert {
namespace {

using monitor::AltitudeLossSpec;
using monitor::LosingDamping20HzSpec;
using monitor::MovingReferenceSpec;

class TempDir : public testing::TempDir {
 public:
  TempDir() : testing::TempDir("lyapcert_monitor_scenarios") {}
};

struct Replay {
  std::vector<MonitorEvaluation> evaluations;
  MonitorSummary summary;
};

// LYAPCERT_MONITOR_TRACE=1 prints every evaluation (t, status, reason).
bool Trace() {
  const char* v = std::getenv("LYAPCERT_MONITOR_TRACE");
  return v != nullptr && *v == '1';
}

// `resolution`: --resolution (empty: the monitor detects the grid).
Replay ReplayLog(const RawSeries& series, double window, double every,
                 std::vector<double> resolution = {}) {
  TempDir dir;
  const std::string log = dir.File("log.csv");
  WriteCsv(series, log);
  MonitorOptions options;
  options.source = log;
  options.window = window;
  options.every = every;
  options.load.resolution = std::move(resolution);
  options.replay = std::numeric_limits<double>::infinity();
  Replay replay;
  options.on_evaluation = [&](const MonitorEvaluation& e) {
    replay.evaluations.push_back(e);
    if (Trace()) {
      std::cout << "  t=" << e.t << " " << to_string(e.status) << (e.warm ? " warm" : "")
                << (e.window_full ? "" : " filling") << " " << e.latency_ms << " ms  " << e.reason
                << "\n";
    }
  };
  std::ostringstream json, human;
  replay.summary = RunMonitor(options, json, human);
  return replay;
}

struct Counts {
  int full = 0, certified = 0, inconclusive = 0, not_certified = 0;
};

Counts Count(const Replay& replay, double before = std::numeric_limits<double>::infinity()) {
  Counts c;
  for (const MonitorEvaluation& e : replay.evaluations) {
    if (!e.window_full || e.t >= before) continue;
    ++c.full;
    c.certified += e.status == Verdict::kCertified;
    c.inconclusive += e.status == Verdict::kInconclusive;
    c.not_certified += e.status == Verdict::kNotCertified;
  }
  return c;
}

void PrintCounts(const std::string& name, const Counts& c, double minutes) {
  std::cout << "[ measured ] " << name << ": " << minutes << " min, " << c.full
            << " full windows: " << c.certified << " certified, " << c.inconclusive
            << " inconclusive, " << c.not_certified << " not_certified (alarms)\n";
}

// --- stable loops: zero alerts ------------------------------------------

struct StableCase {
  const char* name;
  int axes;
  double rate;
  bool errors;  // the log holds the errors only (no reference, no input)
  std::uint64_t seed;
  // Positions only: the fewest certified windows (of 286), a floor under the
  // measured count (docs/monitor.md) so the test is not vacuous. The 2-axis
  // loop's y axis is pushed about by gusts more than by its minimum-jerk
  // moves: most of its windows show no contraction and are inconclusive.
  int min_certified = 0;
};

class StableLoop : public ::testing::TestWithParam<StableCase> {};

TEST_P(StableLoop, NeverAlertsOverTenMinutes) {
  const StableCase& c = GetParam();
  constexpr double kDuration = 600;
  const RawSeries positions = Simulate(MovingReferenceSpec(c.axes, c.rate, kDuration, c.seed));
  const Replay replay = ReplayLog(c.errors ? ToErrorSeries(positions) : positions, 30, 2);
  const Counts counts = Count(replay);
  PrintCounts(c.name, counts, kDuration / 60);
  EXPECT_EQ(replay.summary.alerts, 0u);
  EXPECT_EQ(counts.not_certified, 0);
  EXPECT_GE(counts.full, 280);
  for (const MonitorEvaluation& e : replay.evaluations) {
    EXPECT_NE(e.status, Verdict::kNotCertified) << "t = " << e.t << ": " << e.reason;
  }
  EXPECT_GE(counts.certified, c.min_certified);
}

INSTANTIATE_TEST_SUITE_P(
    MovingReferencesAndGusts, StableLoop,
    ::testing::Values(StableCase{"1 axis, 20 Hz, positions", 1, 20, false, 31, 200},
                      StableCase{"2 axes, 200 Hz, positions", 2, 200, false, 32, 20},
                      StableCase{"1 axis, 200 Hz, errors", 1, 200, true, 33},
                      StableCase{"2 axes, 20 Hz, errors", 2, 20, true, 34}),
    [](const auto& info) {
      return std::to_string(info.param.axes) + "axes_" +
             std::to_string(static_cast<int>(info.param.rate)) + "hz_" +
             (info.param.errors ? "errors" : "positions");
    });

// --- losses of stability: alert soon after the change, then no respite ---

// The first full window at or after `change` that is not_certified, and
// whether every evaluation from then on stays not_certified.
struct Alert {
  double time = std::numeric_limits<double>::quiet_NaN();
  bool held = true;
  std::string first_reason;
  std::string broken_at;
};

Alert FindAlert(const Replay& replay, double change) {
  Alert a;
  for (const MonitorEvaluation& e : replay.evaluations) {
    if (!e.window_full || e.t < change) continue;
    if (std::isnan(a.time)) {
      if (e.status == Verdict::kNotCertified) {
        a.time = e.t;
        a.first_reason = e.reason;
      }
    } else if (e.status != Verdict::kNotCertified && a.held) {
      a.held = false;
      a.broken_at =
          "t = " + std::to_string(e.t) + " " + std::string(to_string(e.status)) + ": " + e.reason;
    }
  }
  return a;
}

// `known_false_alarms`: the verdict's alarms on the stable part of this log
// (a known miss of src/verify, listed in docs/monitor.md); asserted exactly,
// so a change either way is seen.
// `known_late`: > 0 when the target `bound` is a known miss (docs/monitor.md):
// the measured delay is then held to `known_late`, so a change either way is seen.
void ExpectTimelyAlert(const char* name, const Replay& replay, double change, double bound,
                       int known_false_alarms = 0, double known_late = 0) {
  const Counts before = Count(replay, change);
  PrintCounts(std::string(name) + ", before the change", before, change / 60);
  EXPECT_EQ(before.not_certified, known_false_alarms) << "alarms before the change";
  for (const MonitorEvaluation& e : replay.evaluations) {
    if (e.window_full && e.t < change && e.status == Verdict::kNotCertified) {
      std::cout << "[ known miss ] t = " << e.t << ": " << e.reason << "\n";
    }
  }
  const Alert alert = FindAlert(replay, change);
  ASSERT_FALSE(std::isnan(alert.time)) << name << ": never alerted";
  const double delay = alert.time - change;
  std::cout << "[ measured ] " << name << ": alert " << delay << " s after the change (bound "
            << bound << " s): " << alert.first_reason << "\n";
  if (known_late > 0) {
    std::cout << "[ known miss ] the target is " << bound << " s\n";
    EXPECT_LE(delay, known_late);
  } else {
    EXPECT_LE(delay, bound);
  }
  EXPECT_TRUE(alert.held) << "the status left not_certified during the growth at "
                          << alert.broken_at;
  // The alerts before the change are the known false alarms (each re-armed
  // by a certified window), plus the one after it.
  EXPECT_LE(replay.summary.alerts, static_cast<std::size_t>(known_false_alarms) + 1);
}

TEST(MonitorScenarios, LossOfDampingAt20HzAlertsWithinTwentySeconds) {
  constexpr double kChange = 200;
  const Replay replay = ReplayLog(Simulate(LosingDamping20HzSpec(-0.4, kChange, 250, 41)), 30, 2);
  ExpectTimelyAlert("loss of damping, 20 Hz", replay, kChange, 20);
}

TEST(MonitorScenarios, SlowlyGrowingOscillationAt20HzAlertsWithinTwentySeconds) {
  constexpr double kChange = 200;
  const Replay replay = ReplayLog(Simulate(LosingDamping20HzSpec(-0.1, kChange, 290, 42)), 30, 2);
  ExpectTimelyAlert("slowly growing oscillation, 20 Hz", replay, kChange, 20);
}

// ADS-B altitude comes in 25 ft steps, which the user gives (--resolution 25).
TEST(MonitorScenarios, SuddenLossOfAltitudeInASparseQuantisedLogAlertsWithinSixtySeconds) {
  constexpr double kChange = 3600;
  const Replay replay =
      ReplayLog(Simulate(AltitudeLossSpec(kChange, 3900, 0.5, 43)), 900, 30, {25});
  ExpectTimelyAlert("sudden loss of altitude, ADS-B-like", replay, kChange, 60);
}

// --- the same failures over other seeds (other gusts, moves, sample times) --

struct SeedSweep {
  int alerts_late = 0;  // alerts after the bound
  double worst = 0;     // the latest alert (s after the change)
};

// Every seed alerts, the status then stays not_certified, and no stable
// window before the change alarms; returns how many alert after `bound`.
SeedSweep Sweep(const char* name, int seeds, double bound,
                const std::function<Replay(std::uint64_t)>& replay_seed, double change) {
  SeedSweep sweep;
  std::ostringstream delays, stable_counts;
  for (int k = 0; k < seeds; ++k) {
    const std::uint64_t seed = 100 + static_cast<std::uint64_t>(k);
    const Replay replay = replay_seed(seed);
    const Counts stable = Count(replay, change);
    EXPECT_EQ(stable.not_certified, 0) << name << ", seed " << seed;
    stable_counts << " " << stable.certified << "/" << stable.inconclusive;
    const Alert alert = FindAlert(replay, change);
    if (std::isnan(alert.time)) {
      ADD_FAILURE() << name << ", seed " << seed << ": never alerted";
      continue;
    }
    EXPECT_TRUE(alert.held) << name << ", seed " << seed << ": " << alert.broken_at;
    const double delay = alert.time - change;
    delays << " " << delay;
    sweep.worst = std::max(sweep.worst, delay);
    sweep.alerts_late += delay > bound;
  }
  std::cout << "[ measured ] " << name << ", seeds 100-" << 99 + seeds << ": alerts after"
            << delays.str() << " s (bound " << bound
            << " s); full windows before the change, certified/inconclusive:" << stable_counts.str()
            << "\n";
  return sweep;
}

TEST(MonitorScenarios, LossOfDampingAlertsWithinTwentySecondsOverSeeds) {
  const SeedSweep sweep = Sweep(
      "loss of damping, 20 Hz", 5, 20,
      [](std::uint64_t seed) {
        return ReplayLog(Simulate(LosingDamping20HzSpec(-0.4, 200, 250, seed)), 30, 2);
      },
      200);
  EXPECT_EQ(sweep.alerts_late, 0);
}

// A known miss (docs/monitor.md): e^{0.05 t} grows by 2.7x in 20 s, and on
// some seeds the gusts and moves of the window's first half hide that long.
TEST(MonitorScenarios, SlowlyGrowingOscillationOverSeeds) {
  const SeedSweep sweep = Sweep(
      "slowly growing oscillation, 20 Hz", 5, 20,
      [](std::uint64_t seed) {
        return ReplayLog(Simulate(LosingDamping20HzSpec(-0.1, 200, 290, seed)), 30, 2);
      },
      200);
  std::cout << "[ known miss ] " << sweep.alerts_late << " of 5 seeds alert after 20 s\n";
  EXPECT_LE(sweep.alerts_late, 3);
  EXPECT_LE(sweep.worst, 40);
}

TEST(MonitorScenarios, SuddenLossOfAltitudeOverSeedsWithTheResolutionGiven) {
  const SeedSweep sweep = Sweep(
      "sudden loss of altitude, --resolution 25", 8, 60,
      [](std::uint64_t seed) {
        return ReplayLog(Simulate(AltitudeLossSpec(3600, 3900, 0.5, seed)), 900, 30, {25});
      },
      3600);
  EXPECT_EQ(sweep.alerts_late, 0);
}

// Without --resolution the grid is what the stream has shown (docs/monitor.md,
// "Resolution"). Known misses: where the first change of level the stream
// ever shows is the loss itself, that change is taken as the grid and the
// alert waits for the next sample (89.7 s on seed 43); one cruise window in
// the eight seeds alarms (seed 107: a 25 ft step whose ė the sparse fit
// inflates).
TEST(MonitorScenarios, SuddenLossOfAltitudeWithTheResolutionDetected) {
  int alarms = 0;
  std::ostringstream delays;
  for (std::uint64_t seed = 100; seed < 108; ++seed) {
    const Replay replay = ReplayLog(Simulate(AltitudeLossSpec(3600, 3900, 0.5, seed)), 900, 30);
    alarms += Count(replay, 3600).not_certified;
    const Alert alert = FindAlert(replay, 3600);
    ASSERT_FALSE(std::isnan(alert.time)) << "seed " << seed << ": never alerted";
    EXPECT_TRUE(alert.held) << "seed " << seed;
    EXPECT_LE(alert.time - 3600, 90) << "seed " << seed;
    delays << " " << alert.time - 3600;
  }
  std::cout << "[ measured ] resolution detected, seeds 100-107: alerts after" << delays.str()
            << " s; " << alarms << " cruise windows alarm\n";
  EXPECT_LE(alarms, 1);
}

}  // namespace
}  // namespace lyapcert
