// The ULog reader against files of known content written by the test
// writer (tests/ulog): values, naming, alignment, summary, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "data/ulog_table.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"
#include "lyapcert/ulog.h"
#include "support/temp_dir.h"
#include "ulog/ulog_files.h"

namespace lyapcert {
namespace {

using test::FeatureTime;
using test::Pack;
using test::UlogWriter;

class UlogTest : public ::testing::Test {
 protected:
  std::string Save(const std::string& name, const std::string& bytes) {
    const std::string path = dir_.File(name);
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return path;
  }
  // The message of the InputError that reading `bytes` as a table throws.
  std::string Error(const std::string& bytes, std::vector<std::string> names) {
    const std::string path = Save("bad.ulg", bytes);
    std::vector<data::UlogRequest> requests;
    for (auto& n : names) requests.push_back({n, false});
    try {
      (void)data::ReadUlogTable(path, requests);
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  }
  testing::TempDir dir_{"data_ulog_test"};
};

TEST_F(UlogTest, ValuesOfEveryKindOfField) {
  const std::string path = Save("features.ulg", test::FeaturesLog());
  const data::UlogTable t =
      data::ReadUlogTable(path, {{"vehicle_local_position.z", false},
                                 {"vehicle_local_position.acceleration[2]", false},
                                 {"vehicle_local_position.xy_valid", false},
                                 {"esc_status.esc[1].rpm", false},
                                 {"esc_status.delta", false},
                                 {"esc_status.energy", false},
                                 {"esc_status.flags", false},
                                 {"esc_status.count", false},
                                 {"sensor_accel[1].x", false},
                                 {"sensor_accel[0].temperature", false},
                                 {"sensor_accel.temperature", false},
                                 {"vehicle_local_position_setpoint.y", false}});
  // 40 steps and 5 appended, the first two before the first setpoint.
  ASSERT_EQ(t.base_messages, 45u);
  ASSERT_EQ(t.dropped_before, 2u);
  ASSERT_EQ(t.time.size(), 43u);
  for (std::size_t r = 0; r < t.time.size(); ++r) {
    const int i = static_cast<int>(r) + 2;
    EXPECT_EQ(t.time[r], static_cast<double>(FeatureTime(i)) / 1e6);
    EXPECT_EQ(t.columns[0][r], 100.0f + i);
    EXPECT_EQ(t.columns[1][r], 3.0f * i);
    EXPECT_EQ(t.columns[2][r], i % 2 == 0 ? 1.0 : 0.0);
    const int esc = std::min(i, 39) / 4 * 4;  // held: the latest esc_status at or before
    EXPECT_EQ(t.columns[3][r], 1000 - esc);
    EXPECT_EQ(t.columns[4][r], static_cast<double>(-(std::int64_t{1} << 40) - esc));
    EXPECT_EQ(t.columns[5][r], 1e-3 * esc);
    EXPECT_EQ(t.columns[6][r], 0xdeadbeefu);
    EXPECT_EQ(t.columns[7][r], -3);
    const int accel = std::min(i, 39);
    // Instance 1 is stamped 5 us after the state: the one before is held.
    EXPECT_EQ(t.columns[8][r], 0.01f * std::min(i - 1, 39) + 1);
    EXPECT_EQ(t.columns[9][r], -20 + accel);
    EXPECT_EQ(t.columns[10][r], -20 + accel);  // topic[0] is topic
    EXPECT_TRUE(std::isnan(t.columns[11][r]));
  }
}

TEST_F(UlogTest, SummaryListsTopicsDropoutsAndAppendedData) {
  const std::string path = Save("features.ulg", test::FeaturesLog());
  const UlogSummary s = ReadUlogSummary(path);
  ASSERT_EQ(s.topics.size(), 5u);
  EXPECT_EQ(s.topics[0].name, "vehicle_local_position");
  EXPECT_EQ(s.topics[0].messages, 45u);
  EXPECT_EQ(s.topics[2].name, "esc_status");
  EXPECT_EQ(s.topics[2].messages, 10u);  // removed and added again: one topic
  EXPECT_EQ(s.topics[4].prefix, "sensor_accel[1]");
  EXPECT_EQ(s.topics[4].instance, 1);
  ASSERT_EQ(s.dropouts.size(), 1u);
  EXPECT_DOUBLE_EQ(s.dropouts[0].duration, 0.1);
  EXPECT_EQ(s.log_messages, 3u);
  EXPECT_EQ(s.appended_parts, 1u);
  EXPECT_EQ(s.cut_messages, 1u);
  // Padding is not a field; a string is one field.
  std::vector<std::string> esc;
  for (const auto& f : s.topics[2].fields) esc.push_back(f.name + ":" + f.type);
  EXPECT_EQ(esc, (std::vector<std::string>{
                     "timestamp:uint64_t", "counter:uint16_t", "count:int8_t", "label:char[6]",
                     "esc[0].timestamp:uint64_t", "esc[0].rpm:int32_t", "esc[0].voltage:float",
                     "esc[1].timestamp:uint64_t", "esc[1].rpm:int32_t", "esc[1].voltage:float",
                     "delta:int64_t", "energy:double", "flags:uint32_t"}));
  EXPECT_NE(s.Text().find("info sys_name = PX4_SITL"), std::string::npos);
}

TEST_F(UlogTest, LoadLogDispatchesOnMagicAndHoldsTheReference) {
  // No .ulg extension: the magic bytes decide.
  const std::string path = Save("features.bin", test::FeaturesLog());
  ColumnSpec c;
  c.reference = {"vehicle_local_position_setpoint.z"};
  c.state = {"vehicle_local_position.z"};
  c.input = {"vehicle_local_position_setpoint.acceleration[2]"};
  const Dataset d = LoadLog(path, c);
  ASSERT_EQ(d.samples(), 43);
  EXPECT_EQ(d.samples_before_reference, 2u);
  EXPECT_EQ(d.rows_read, 45u);
  EXPECT_EQ(d.segments.size(), 2u);  // the dropout's gap splits the log
  for (Eigen::Index r = 0; r < d.samples(); ++r) {
    const int i = static_cast<int>(r) + 2;
    const int sp = std::min(i, 38) / 2 * 2;  // the setpoint logged every other step until 38
    EXPECT_EQ(d.reference(r, 0), 100.5f + sp) << r;
    EXPECT_EQ(d.state(r, 0), 100.0f + i);
    EXPECT_EQ(d.input(r, d.input.cols() - 1), 0.25f * sp);
  }
  EXPECT_EQ(d.input_sha256.size(), 64u);
  // A constant reference.
  c.reference = {"100"};
  c.input.clear();
  EXPECT_EQ(LoadLog(path, c).reference(0, 0), 100.0);
}

TEST_F(UlogTest, UnknownNamesListWhatExists) {
  const std::string bytes = test::FeaturesLog();
  EXPECT_NE(Error(bytes, {"nope.z"})
                .find("no topic 'nope' in the log; topics: "
                      "'vehicle_local_position', "
                      "'vehicle_local_position_setpoint', 'esc_status', "
                      "'sensor_accel', 'sensor_accel[1]'"),
            std::string::npos);
  EXPECT_NE(Error(bytes, {"sensor_accel[2].x"})
                .find("no instance 2 of topic 'sensor_accel'; logged: 'sensor_accel', "
                      "'sensor_accel[1]'"),
            std::string::npos);
  EXPECT_NE(Error(bytes, {"esc_status.rpm"})
                .find("topic 'esc_status' has no field 'rpm' (for 'esc_status.rpm'); its "
                      "fields: 'timestamp', 'counter', 'count', 'esc[0].timestamp'"),
            std::string::npos);
  EXPECT_NE(Error(bytes, {"esc_status.label"}).find("has no numeric field 'label'"),
            std::string::npos);
  EXPECT_NE(Error(bytes, {"z"}).find("not a ULog series name"), std::string::npos);
}

TEST_F(UlogTest, MalformedFilesAreLocatedErrors) {
  const std::string good = test::FeaturesLog();
  const std::vector<std::string> z = {"vehicle_local_position.z"};
  EXPECT_NE(Error(good.substr(0, 5), z).find("truncated ULog file: 5 bytes"), std::string::npos);
  EXPECT_NE(Error("ULog\x01\x12\x36" + good.substr(7), z).find("byte 0: not a ULog file"),
            std::string::npos);
  std::string v = good;
  v[7] = 2;
  EXPECT_NE(Error(v, z).find("byte 7: unsupported ULog version 2"), std::string::npos);
  // Cut inside a message: it runs past the end.
  EXPECT_NE(Error(good.substr(0, 2000), z).find("truncated file: the message's"),
            std::string::npos);
  // A format naming a type that does not exist.
  UlogWriter w;
  w.Format("a:uint64_t timestamp;nosuch b;");
  w.AddLogged(0, 0, "a");
  EXPECT_NE(Error(w.bytes(), {"a.timestamp"})
                .find("byte 16, message 1 ('F'): format 'a': field 'b' has unknown type 'nosuch'"),
            std::string::npos);
  // A format that contains itself; data for a msg_id never subscribed; a
  // data message of the wrong size; an unknown incompatible flag.
  UlogWriter loop;
  loop.Format("a:uint64_t timestamp;a inner;");
  loop.AddLogged(0, 0, "a");
  EXPECT_NE(Error(loop.bytes(), {"a.timestamp"}).find("nests deeper than"), std::string::npos);
  UlogWriter unsub;
  unsub.Format("a:uint64_t timestamp;float x;");
  unsub.Data(3, Pack().u64(1).f32(0).str());
  EXPECT_NE(Error(unsub.bytes(), {"a.x"}).find("data for msg_id 3, which no add-logged"),
            std::string::npos);
  UlogWriter size;
  size.Format("a:uint64_t timestamp;float x;");
  size.AddLogged(0, 0, "a");
  size.Data(0, Pack().u64(1).str());
  EXPECT_NE(
      Error(size.bytes(), {"a.x"}).find("data of 8 bytes for topic 'a', whose format 'a' has 12"),
      std::string::npos);
  UlogWriter flags;
  flags.FlagBits(0, 2);
  EXPECT_NE(Error(flags.bytes(), {"a.x"}).find("incompatible flag bits"), std::string::npos);
  // NUL bytes (a sparse file's hole) are not a message type.
  EXPECT_NE(Error(good.substr(0, 16) + std::string(64, '\0'), z).find("corrupt data"),
            std::string::npos);
}

TEST_F(UlogTest, TimeMustIncreaseOnTheStateTopic) {
  UlogWriter w;
  w.Format("a:uint64_t timestamp;float x;");
  w.AddLogged(0, 0, "a");
  for (std::uint64_t t : {10, 20, 20}) w.Data(0, Pack().u64(t).f32(1).str());
  EXPECT_NE(Error(w.bytes(), {"a.x"}).find("timestamp 20 of 'a.x' repeats"), std::string::npos);
}

}  // namespace
}  // namespace lyapcert
