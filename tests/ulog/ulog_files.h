// The ULog test files (written by tests/ulog/ulog_writer.h): one with every
// kind of message the format has, a simulated altitude loop with its CSV
// equivalent, and malformed files. Shared by the unit tests, the CLI tests
// and the cross-check against @foxglove/ulog (tests/ulog/make_ulog_files.cpp).
#pragma once

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "lyapcert/simulate.h"
#include "ulog/ulog_writer.h"

namespace lyapcert::test {

inline constexpr int kFeatureSteps = 40;  // main part; 5 more steps appended
inline constexpr int kFeatureAppended = 5;
inline constexpr int kDropoutStep = 25;           // a 100 ms dropout after this step
inline constexpr int kFirstSetpointStep = 2;      // state samples 0 and 1 come before it
inline constexpr int kAltitudeFirstSetpoint = 3;  // state samples 0 and 2 come before it

inline std::uint64_t FeatureTime(int i) {
  return 1'000'000 + 10'000 * static_cast<std::uint64_t>(i) + (i > kDropoutStep ? 100'000 : 0);
}

inline std::string VehiclePosition(int i, bool with_padding) {
  Pack p;
  p.u64(FeatureTime(i)).f32(0.5f * i).f32(-0.25f * i).f32(100.0f + i);
  p.f32(0.1f * i).f32(0.0f).f32(-1.5f);
  p.f32(1.0f * i).f32(2.0f * i).f32(3.0f * i).u8(i % 2 == 0 ? 1 : 0);
  if (with_padding) p.zeros(3);
  return p.str();
}

inline std::string Setpoint(int i) {
  Pack p;
  p.u64(FeatureTime(i)).f32(0.5f * i).f32(std::numeric_limits<float>::quiet_NaN());
  p.f32(100.5f + i).f32(0.0f).f32(std::numeric_limits<float>::infinity()).f32(0.75f);
  p.f32(0.0f).f32(0.0f).f32(0.25f * i);
  return p.str();
}

inline std::string EscStatus(int i) {
  Pack p;
  p.u64(FeatureTime(i)).u16(i).i8(-3).chars("esc" + std::to_string(i), 6).zeros(7);
  for (int k = 0; k < 2; ++k) {
    p.u64(FeatureTime(i) + k).i32(1000 * k - i).f32(12.5f + k).zeros(4);
  }
  p.i64(-(std::int64_t{1} << 40) - i).f64(1e-3 * i).u32(0xdeadbeefu);
  return p.str();
}

inline std::string Accel(int i, int instance) {
  Pack p;
  p.u64(FeatureTime(i) + 5 * instance).u32(7 + instance);
  p.f32(0.01f * i + instance).f32(-0.02f * i).f32(9.81f).i16(-20 + i);
  if (instance == 0) p.zeros(2);  // instance 1 leaves the trailing padding out
  return p.str();
}

inline void FeatureDefinitions(UlogWriter& w) {
  w.Format(
      "vehicle_local_position:uint64_t timestamp;float x;float y;float z;float vx;float vy;"
      "float vz;float[3] acceleration;bool xy_valid;uint8_t[3] _padding0;");
  w.Format(
      "vehicle_local_position_setpoint:uint64_t timestamp;float x;float y;float z;float vx;"
      "float vy;float vz;float[3] acceleration;");
  w.Format("esc_report:uint64_t timestamp;int32_t rpm;float voltage;uint8_t[4] _padding0;");
  w.Format(
      "esc_status:uint64_t timestamp;uint16_t counter;int8_t count;char[6] label;"
      "uint8_t[7] _padding0;esc_report[2] esc;int64_t delta;double energy;uint32_t flags;");
  w.Format(
      "sensor_accel:uint64_t timestamp;uint32_t device_id;float x;float y;float z;"
      "int16_t temperature;uint8_t[2] _padding0;");
  w.Info("char[8] sys_name", "PX4_SITL");
  w.Info("int32_t ver_sw_release", Pack().i32(0x010e0300).str());
  w.Info("float test_float", Pack().f32(2.5f).str());
  w.Info("uint64_t test_u64", Pack().u64(12345678901234ull).str());
  w.InfoMulti(false, "char[11] perf_top", "first part");
  w.InfoMulti(true, "char[11] perf_top", "and more..");
  w.Parameter("int32_t MC_ALT_MODE", Pack().i32(3).str());
  w.Parameter("float MPC_Z_P", Pack().f32(1.0f).str());
  w.ParameterDefault(1, "float MPC_XY_P", Pack().f32(0.95f).str());
}

// Every kind of message: formats with nested types, arrays, strings and
// padding (a trailing padding left out, as the format allows), info and
// multi-info, parameters and defaults, logged and tagged strings, a sync
// message, a dropout, two instances of a topic, a topic removed and added
// again, and appended data after a message cut off (flag bits).
inline std::string FeaturesLog() {
  UlogWriter w(1'000'000);
  const std::size_t appended_at = w.FlagBits(0, 1);
  FeatureDefinitions(w);
  w.AddLogged(0, 0, "vehicle_local_position");
  w.AddLogged(0, 1, "vehicle_local_position_setpoint");
  w.AddLogged(0, 2, "esc_status");
  w.AddLogged(0, 3, "sensor_accel");
  w.AddLogged(1, 4, "sensor_accel");
  std::uint16_t esc_id = 2;
  for (int i = 0; i < kFeatureSteps; ++i) {
    w.Data(0, VehiclePosition(i, false));
    if (i >= kFirstSetpointStep && i % 2 == 0) w.Data(1, Setpoint(i));
    if (i % 4 == 0) w.Data(esc_id, EscStatus(i));
    w.Data(3, Accel(i, 0));
    w.Data(4, Accel(i, 1));
    if (i == 10) w.Log('6', FeatureTime(i), "Takeoff detected");
    if (i == 15) w.TaggedLog('4', 7, FeatureTime(i), "tagged warning");
    if (i == 20) w.Sync();
    if (i == kDropoutStep) w.Dropout(100);
    if (i == 30) {
      w.Parameter("float MPC_Z_P", Pack().f32(1.25f).str());
      w.RemoveLogged(2);
      esc_id = 5;
      w.AddLogged(0, esc_id, "esc_status");
    }
  }
  // The log stops in the middle of a message; appended data follows.
  UlogWriter cut;
  cut.Data(0, VehiclePosition(kFeatureSteps, false));
  w.Raw(cut.bytes().substr(16, 12));
  w.SetAppendedOffset(appended_at, w.size());
  for (int i = kFeatureSteps; i < kFeatureSteps + kFeatureAppended; ++i) {
    w.Data(0, VehiclePosition(i, true));
  }
  w.Log('6', FeatureTime(kFeatureSteps), "appended");
  return w.bytes();
}

// A small log for the fuzz corpus: the definitions and 12 steps of the
// series the fuzz target reads.
inline std::string SmallLog() {
  UlogWriter w(0);
  FeatureDefinitions(w);
  w.AddLogged(0, 0, "vehicle_local_position");
  w.AddLogged(0, 1, "vehicle_local_position_setpoint");
  w.AddLogged(1, 2, "sensor_accel");
  for (int i = 0; i < 12; ++i) {
    w.Data(1, Setpoint(i));
    w.Data(0, VehiclePosition(i, true));
    w.Data(2, Accel(i, 1));
    if (i == 6) w.Dropout(20);
  }
  return w.bytes();
}

// A simulated drone altitude loop (DemoSpec: 100 Hz, moves, gusts, sensor
// noise) logged at two rates: the setpoint (z, vz, acceleration[2]) every
// sample (100 Hz) from sample 3 on, vehicle_local_position every other
// sample (50 Hz), so the first two state samples come before any setpoint.
// `csv` receives the equivalent CSV: one row per state sample from the first
// setpoint on, the setpoint held (the latest at or before it).
inline std::string AltitudeLog(std::string* csv) {
  const SimulatedLog sim = SimulateWithTruth(DemoSpec());
  const RawSeries& p = sim.positions;
  UlogWriter w(0);
  FeatureDefinitions(w);
  w.AddLogged(0, 0, "vehicle_local_position");
  w.AddLogged(0, 1, "vehicle_local_position_setpoint");
  *csv =
      "time,vehicle_local_position.z,vehicle_local_position_setpoint.z,"
      "vehicle_local_position_setpoint.vz,vehicle_local_position_setpoint.acceleration[2]\n";
  float ref = 0, rate = 0, accel = 0;
  char row[256];
  for (Eigen::Index i = 0; i < p.time.size(); ++i) {
    const auto us = static_cast<std::uint64_t>(std::llround(p.time[i] * 1e6));
    const float z = static_cast<float>(p.state(i, 0));
    if (i >= kAltitudeFirstSetpoint) {
      ref = static_cast<float>(p.reference(i, 0));
      rate = static_cast<float>(sim.reference_rate(i, 0));
      accel = static_cast<float>(sim.reference_accel(i, 0));
      w.Data(1, Pack()
                    .u64(us)
                    .f32(0)
                    .f32(0)
                    .f32(ref)
                    .f32(0)
                    .f32(0)
                    .f32(rate)
                    .f32(0)
                    .f32(0)
                    .f32(accel)
                    .str());
    }
    if (i % 2 != 0) continue;
    w.Data(
        0,
        Pack().u64(us).f32(0).f32(0).f32(z).f32(0).f32(0).f32(0).f32(0).f32(0).f32(0).u8(1).str());
    if (i >= kAltitudeFirstSetpoint) {
      std::snprintf(row, sizeof row, "%.17g,%.17g,%.17g,%.17g,%.17g\n",
                    static_cast<double>(us) / 1e6, static_cast<double>(z), static_cast<double>(ref),
                    static_cast<double>(rate), static_cast<double>(accel));
      *csv += row;
    }
  }
  return w.bytes();
}

}  // namespace lyapcert::test
