// The monitor's streaming row parser and ring-buffer window.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "lyapcert/error.h"
#include "monitor/row_parser.h"
#include "monitor/window.h"

namespace lyapcert::monitor {
namespace {

using Result = RowParser::Result;

std::string HeaderError(ColumnSpec columns, const std::string& header) {
  RowParser parser(std::move(columns), '\0', "log.csv");
  try {
    (void)parser.Feed(header);
  } catch (const InputError& error) {
    return error.what();
  }
  return "no error";
}

TEST(MonitorRowParser, DetectsReferenceStatePairsAsTheSimulatorWritesThem) {
  RowParser parser({}, '\0', "log.csv");
  ASSERT_EQ(parser.Feed("time,x_ref,x,y_ref,y"), Result::kHeader);
  EXPECT_TRUE(parser.layout().positions);
  EXPECT_EQ(parser.layout().axes, 2);
  EXPECT_EQ(parser.layout().axis_names, (std::vector<std::string>{"x", "y"}));
  ASSERT_EQ(parser.Feed("0.5,1,0.25,-2,-1.5"), Result::kRow);
  EXPECT_DOUBLE_EQ(parser.time(), 0.5);
  // Layout: references, then states.
  EXPECT_EQ(parser.values(), (std::vector<double>{1, -2, 0.25, -1.5}));
}

TEST(MonitorRowParser, DetectsErrorColumnsAndNamesTheAxesWithoutTheSuffix) {
  RowParser parser({}, '\0', "log.csv");
  ASSERT_EQ(parser.Feed("t,pitch_err,roll_err"), Result::kHeader);
  EXPECT_FALSE(parser.layout().positions);
  EXPECT_EQ(parser.layout().axis_names, (std::vector<std::string>{"pitch", "roll"}));
  ASSERT_EQ(parser.Feed("1,0.1,-0.2"), Result::kRow);
  EXPECT_EQ(parser.values(), (std::vector<double>{0.1, -0.2}));
}

TEST(MonitorRowParser, ReadsGivenColumnsInAnyOrderWithAConstantSetpoint) {
  ColumnSpec columns;
  columns.time = "stamp";
  columns.reference = {"5.5"};
  columns.state = {"alt"};
  RowParser parser(columns, '\0', "log.csv");
  ASSERT_EQ(parser.Feed("alt,other,stamp"), Result::kHeader);
  ASSERT_EQ(parser.Feed("5.0,xyz,12"), Result::kRow);
  EXPECT_DOUBLE_EQ(parser.time(), 12);
  EXPECT_EQ(parser.values(), (std::vector<double>{5.5, 5.0}));
}

TEST(MonitorRowParser, ReadsErrorRatesWhenGiven) {
  ColumnSpec columns;
  columns.error = {"e"};
  columns.error_rate = {"de"};
  RowParser parser(columns, '\0', "log.csv");
  ASSERT_EQ(parser.Feed("time,e,de"), Result::kHeader);
  EXPECT_TRUE(parser.layout().has_rate);
  EXPECT_EQ(parser.layout().width(), 2);
  ASSERT_EQ(parser.Feed("0,1,2"), Result::kRow);
  EXPECT_EQ(parser.values(), (std::vector<double>{1, 2}));
}

TEST(MonitorRowParser, SniffsSemicolonAndTabAndHonoursAGivenDelimiter) {
  RowParser semicolon({}, '\0', "log.csv");
  ASSERT_EQ(semicolon.Feed("time;x_ref;x"), Result::kHeader);
  EXPECT_EQ(semicolon.delimiter(), ';');
  ASSERT_EQ(semicolon.Feed("0;1;2"), Result::kRow);
  RowParser tab({}, '\0', "log.csv");
  ASSERT_EQ(tab.Feed("time\tx_ref\tx"), Result::kHeader);
  EXPECT_EQ(tab.delimiter(), '\t');
  ASSERT_EQ(tab.Feed("0\t1\t2"), Result::kRow);
  RowParser given({}, ';', "log.csv");
  ASSERT_EQ(given.Feed("time;x_ref;x;note,with,commas"), Result::kHeader);
  ASSERT_EQ(given.Feed("0;1;2;a,b,c"), Result::kRow);
  EXPECT_EQ(given.delimiter(), ';');
}

TEST(MonitorRowParser, DropsABomCrlfQuotesAndBlanks) {
  RowParser parser({}, '\0', "log.csv");
  ASSERT_EQ(parser.Feed("\xEF\xBB\xBF\"time\", \"x_ref\" ,x\r"), Result::kHeader);
  EXPECT_EQ(parser.Feed(""), Result::kSkipped);
  EXPECT_EQ(parser.Feed("  \r"), Result::kSkipped);
  ASSERT_EQ(parser.Feed("1, 2 ,+3\r"), Result::kRow);
  EXPECT_EQ(parser.values(), (std::vector<double>{2, 3}));
}

TEST(MonitorRowParser, AutoDetectsConventionalTimeNames) {
  for (const std::string name : {"Time (s)", "timestamp", "T", "time_us_since_boot"}) {
    RowParser parser({}, '\0', "log.csv");
    ASSERT_EQ(parser.Feed("x_ref,x," + name), Result::kHeader) << name;
    ASSERT_EQ(parser.Feed("1,2,3"), Result::kRow);
    EXPECT_DOUBLE_EQ(parser.time(), 3) << name;
  }
}

TEST(MonitorRowParser, HeaderErrorsNameTheFileTheLineAndTheColumn) {
  ColumnSpec missing;
  missing.reference = {"r"};
  missing.state = {"altitude"};
  EXPECT_EQ(HeaderError(missing, "time,r,alt"),
            "log.csv:1, column 'altitude': no state column 'altitude' in header 'time,r,alt'");
  EXPECT_EQ(HeaderError({}, "x_ref,x"),
            "log.csv:1: no time column in header 'x_ref,x' (name it time, t or timestamp, or name "
            "it in columns.time)");
  EXPECT_EQ(HeaderError({}, "time,a,b"),
            "log.csv:1: cannot tell the columns from header 'time,a,b': give the reference and "
            "state columns or the error columns");
  EXPECT_EQ(HeaderError({}, "time"),
            "log.csv:1: header 'time' has fewer than two columns (delimiter ,)");
  ColumnSpec uneven;
  uneven.reference = {"r1", "r2"};
  uneven.state = {"x1"};
  EXPECT_EQ(HeaderError(uneven, "time,r1,r2,x1"),
            "reference and state need the same number of columns (got 2 and 1)");
  ColumnSpec time;
  time.time = "clock";
  EXPECT_EQ(HeaderError(time, "time,x_ref,x"),
            "log.csv:1, column 'clock': no time column 'clock' in header 'time,x_ref,x'");
}

TEST(MonitorRowParser, ReportsMalformedRowsWithoutFailing) {
  RowParser parser({}, '\0', "log.csv");
  ASSERT_EQ(parser.Feed("time,x_ref,x"), Result::kHeader);
  ASSERT_EQ(parser.Feed("0,1,2"), Result::kRow);
  EXPECT_EQ(parser.Feed("1,2"), Result::kMalformed);
  EXPECT_EQ(parser.error(), "log.csv:3: expected 3 fields, got 2");
  EXPECT_EQ(parser.Feed("1,2,3,4"), Result::kMalformed);
  EXPECT_EQ(parser.error(), "log.csv:4: expected 3 fields, got 4");
  EXPECT_EQ(parser.Feed("1,abc,3"), Result::kMalformed);
  EXPECT_EQ(parser.error(), "log.csv:5: column 'x_ref': value 'abc' is not a finite number");
  EXPECT_EQ(parser.Feed("1,1,nan"), Result::kMalformed);
  EXPECT_EQ(parser.error(), "log.csv:6: column 'x': value 'nan' is not a finite number");
  EXPECT_EQ(parser.Feed("1,inf,1"), Result::kMalformed);
  EXPECT_EQ(parser.Feed("1,1e999,1"), Result::kMalformed);
  EXPECT_EQ(parser.Feed("1,,1"), Result::kMalformed);
  EXPECT_EQ(parser.error(), "log.csv:9: column 'x_ref': value '' is not a finite number");
  EXPECT_EQ(parser.Feed("x,1,1"), Result::kMalformed);
  EXPECT_EQ(parser.error(), "log.csv:10: time value 'x' is not a finite number");
  EXPECT_EQ(parser.Feed("0,1,1"), Result::kMalformed);
  EXPECT_EQ(parser.error(),
            "log.csv:11: time 0 does not increase (previous row had a later or equal time)");
  // The stream goes on.
  ASSERT_EQ(parser.Feed("0.5,1,1"), Result::kRow);
  EXPECT_DOUBLE_EQ(parser.time(), 0.5);
}

TEST(MonitorRowParser, ARestartedStreamRepeatsItsHeaderAndMayGoBackInTime) {
  RowParser parser({}, '\0', "log.csv");
  ASSERT_EQ(parser.Feed("time,x_ref,x"), Result::kHeader);
  ASSERT_EQ(parser.Feed("10,1,2"), Result::kRow);
  parser.Restart();
  // Columns may move; the layout must stay.
  ASSERT_EQ(parser.Feed("x,time,x_ref"), Result::kHeader);
  ASSERT_EQ(parser.Feed("2,0,1"), Result::kRow);
  EXPECT_DOUBLE_EQ(parser.time(), 0);
  EXPECT_EQ(parser.values(), (std::vector<double>{1, 2}));
  // A restart without a header keeps the previous one.
  parser.Restart();
  ASSERT_EQ(parser.Feed("5,9,1"), Result::kRow);
  EXPECT_DOUBLE_EQ(parser.time(), 9);
  // Another layout after a restart is an error.
  parser.Restart();
  try {
    (void)parser.Feed("time,y_ref,y,z_ref,z");
    FAIL() << "no error";
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()),
              "log.csv:6: header 'time,y_ref,y,z_ref,z' after a restart has other columns than the "
              "first one");
  }
}

TEST(MonitorRowParser, ParsesOnlyFiniteNumbers) {
  double v = 0;
  EXPECT_TRUE(ParseFinite("1e-3", &v));
  EXPECT_DOUBLE_EQ(v, 1e-3);
  EXPECT_TRUE(ParseFinite("+2.5", &v));
  EXPECT_DOUBLE_EQ(v, 2.5);
  EXPECT_TRUE(ParseFinite("-0", &v));
  for (const char* bad : {"", "+", "1.2.3", "1,5", "0x10", "nan", "-inf", "1e400", " 1", "1 "}) {
    EXPECT_FALSE(ParseFinite(bad, &v)) << bad;
  }
}

TEST(MonitorRingWindow, KeepsTheNewestRowsUpToItsCapacity) {
  RingWindow window(2, 4);
  for (int i = 0; i < 4; ++i) EXPECT_FALSE(window.Push(i, {1.0 * i, 10.0 * i}));
  EXPECT_TRUE(window.Push(4, {4, 40}));
  EXPECT_TRUE(window.Push(5, {5, 50}));
  ASSERT_EQ(window.size(), 4u);
  EXPECT_DOUBLE_EQ(window.front_time(), 2);
  EXPECT_DOUBLE_EQ(window.back_time(), 5);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(window.time(i), 2.0 + static_cast<double>(i));
    EXPECT_DOUBLE_EQ(window.value(i, 1), 10 * (2.0 + static_cast<double>(i)));
  }
  window.DropBefore(3.5);
  ASSERT_EQ(window.size(), 2u);
  EXPECT_DOUBLE_EQ(window.front_time(), 4);
  window.DropBefore(100);
  EXPECT_TRUE(window.empty());
  EXPECT_FALSE(window.Push(7, {7, 70}));
  EXPECT_DOUBLE_EQ(window.front_time(), 7);
}

TEST(MonitorRingWindow, MemoryStaysBoundedOverALongStream) {
  RingWindow window(1, 1000);
  for (int i = 0; i < 1'000'000; ++i) {
    window.Push(0.01 * i, {1.0});
    window.DropBefore(0.01 * i - 30);
  }
  EXPECT_EQ(window.capacity(), 1000u);
  EXPECT_EQ(window.size(), 1000u);
  EXPECT_NEAR(window.back_time(), 9999.99, 1e-6);
}

TEST(MonitorRingWindow, ConvertsToSeriesInBothModes) {
  RowLayout positions;
  positions.positions = true;
  positions.axes = 1;
  positions.axis_names = {"x"};
  RingWindow window(2, 3);
  window.Push(0, {1, 0.5});
  window.Push(1, {1, 0.75});
  window.Push(2, {2, 1.5});
  window.Push(3, {2, 1.75});
  const RawSeries series = window.ToSeries(positions, "src");
  EXPECT_EQ(series.source, "src");
  EXPECT_EQ(series.axes, std::vector<std::string>{"x"});
  ASSERT_EQ(series.time.size(), 3);
  EXPECT_DOUBLE_EQ(series.time(0), 1);
  EXPECT_DOUBLE_EQ(series.reference(2, 0), 2);
  EXPECT_DOUBLE_EQ(series.state(0, 0), 0.75);
  EXPECT_EQ(series.error.size(), 0);

  RowLayout errors;
  errors.positions = false;
  errors.axes = 1;
  errors.has_rate = true;
  errors.axis_names = {"e"};
  RingWindow error_window(2, 8);
  error_window.Push(0, {0.1, -1});
  const RawSeries e = error_window.ToSeries(errors, "src");
  EXPECT_DOUBLE_EQ(e.error(0, 0), 0.1);
  EXPECT_DOUBLE_EQ(e.error_rate(0, 0), -1);
  EXPECT_EQ(e.reference.size(), 0);
  EXPECT_EQ(e.error_accel.size(), 0);
}

}  // namespace
}  // namespace lyapcert::monitor

namespace lyapcert::monitor {
namespace {

// An altitude that holds one 25 ft level for long stretches: each window
// holds a change or two, the stream holds enough to show the grid.
TEST(MonitorResolutionTracker, FindsTheGridAcrossWindowsAndForgetsItForAnotherSensor) {
  RowLayout layout;
  layout.positions = true;
  layout.axes = 1;
  ResolutionTracker tracker;
  EXPECT_TRUE(tracker.Resolution().empty());
  const std::vector<double> levels = {36000, 36025, 36000, 35975, 36000, 36050, 36025};
  for (int i = 0; i < 140; ++i) {
    tracker.Push(layout, {36000, levels[static_cast<std::size_t>(i / 20)]});
    if (i == 19) EXPECT_EQ(tracker.Resolution(), std::vector<double>{0.0});  // no change yet
    // One change in 30 steps of an otherwise exact level: the grid is at
    // most that change, taken as the step.
    if (i == 30) EXPECT_EQ(tracker.Resolution(), std::vector<double>{25.0});
  }
  EXPECT_EQ(tracker.Resolution(), std::vector<double>{25.0});
  // A rotated file of the same columns: no change counted across the seam.
  tracker.NewStream();
  tracker.Push(layout, {36000, 36010});
  EXPECT_EQ(tracker.Resolution(), std::vector<double>{25.0});
  // Other columns: another sensor.
  layout.axes = 2;
  tracker.Push(layout, {0, 0, 1, 1});
  EXPECT_EQ(tracker.Resolution(), (std::vector<double>{0.0, 0.0}));
}

// Only the last `capacity` changes count: the grid of an old stretch does
// not outlive the sensor's change to a finer one.
TEST(MonitorResolutionTracker, KeepsOnlyTheNewestChanges) {
  RowLayout layout;
  layout.positions = false;
  layout.axes = 1;
  ResolutionTracker tracker(32);
  for (int i = 0; i < 40; ++i) tracker.Push(layout, {(i % 2) * 10.0});
  EXPECT_EQ(tracker.Resolution(), std::vector<double>{10.0});
  for (int i = 0; i < 40; ++i) tracker.Push(layout, {i * 0.37 + 0.01 * (i % 3)});
  EXPECT_EQ(tracker.Resolution(), std::vector<double>{0.0});
}

}  // namespace
}  // namespace lyapcert::monitor
