// The monitor's streaming row parser and ring-buffer window.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "lyapcert/dataset.h"
#include "lyapcert/error.h"
#include "monitor/row_parser.h"
#include "monitor/window.h"
#include "support/temp_dir.h"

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
  // The names LoadCsv knows (data::FindTimeColumn), not a prefix: a column
  // like time_us_since_boot is in other units and must be named.
  for (const std::string name : {"Time (s)", "timestamp", "T", "seconds", "Elapsed_s"}) {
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
            "log.csv:1, column 'altitude': no such state column; available columns: 'time', 'r', "
            "'alt'");
  EXPECT_EQ(HeaderError({}, "x_ref,x,time_us_since_boot"),
            "log.csv:1: no time column found (looked for time, t, timestamp, 'Time (s)', time_s, "
            "seconds, ...; name it explicitly); available columns: 'x_ref', 'x', "
            "'time_us_since_boot'");
  // Control bytes in a header never reach the terminal raw.
  EXPECT_EQ(HeaderError({}, "time\x1b[2J"),
            "log.csv:1: header 'time\\x1b[2J' has fewer than two columns (delimiter ,)");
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
            "log.csv:1, column 'clock': no such time column; available columns: 'time', "
            "'x_ref', 'x'");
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
  EXPECT_FALSE(parser.layout_changed());
  // Another layout after a restart is taken, and says so (the monitor then
  // starts a new run).
  parser.Restart();
  ASSERT_EQ(parser.Feed("time,y_ref,y,z_ref,z"), Result::kHeader);
  EXPECT_TRUE(parser.layout_changed());
  EXPECT_EQ(parser.layout().axis_names, (std::vector<std::string>{"y", "z"}));
  ASSERT_EQ(parser.Feed("1,0,1,0,2"), Result::kRow);
  EXPECT_EQ(parser.values(), (std::vector<double>{0, 0, 1, 2}));
}

// The cell rule of LoadCsv (data::ParseCell).
TEST(MonitorRowParser, ParsesOnlyFiniteNumbers) {
  double v = 0;
  EXPECT_TRUE(ParseFinite("1e-3", ',', &v));
  EXPECT_DOUBLE_EQ(v, 1e-3);
  EXPECT_TRUE(ParseFinite("+2.5", ',', &v));
  EXPECT_DOUBLE_EQ(v, 2.5);
  EXPECT_TRUE(ParseFinite("-0", ',', &v));
  EXPECT_TRUE(ParseFinite(" \"1\" ", ',', &v));
  EXPECT_DOUBLE_EQ(v, 1);
  EXPECT_TRUE(ParseFinite("99,9856", ';', &v));  // a decimal comma beside ';'
  EXPECT_DOUBLE_EQ(v, 99.9856);
  for (const char* bad : {"", "+", "1.2.3", "1,5", "0x10", "nan", "-inf", "1e400"}) {
    EXPECT_FALSE(ParseFinite(bad, ',', &v)) << bad;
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

// An error stream e = r − x of a 25 ft altitude whose setpoint steps by
// 2,412.7 ft: the error's grid moves at the step; the grid of the changes
// around it is still found, as MakeDataset finds it.
TEST(MonitorResolutionTracker, AnErrorsGridSurvivesASetpointStepThatMovesIt) {
  RowLayout layout;
  layout.positions = false;
  layout.axes = 1;
  ResolutionTracker tracker;
  // Sparse samples of a capture: slow to start, as a second-order loop is.
  const std::vector<double> altitude = {33000, 33000, 33000, 33025, 33175, 33525, 34100, 34650,
                                        35025, 35250, 35375, 35425, 35425, 35400, 35400, 35425};
  for (std::size_t i = 0; i < altitude.size() + 20; ++i) {  // then 20 samples level
    const double r = i < 3 ? 33000 : 33000 + 2412.7;
    tracker.Push(layout, {r - altitude[std::min(i, altitude.size() - 1)]});
  }
  EXPECT_EQ(tracker.Resolution(), std::vector<double>{25.0});
}

}  // namespace
}  // namespace lyapcert::monitor

namespace lyapcert::monitor {
namespace {

// One CSV rule: `certify` (LoadCsv) and `monitor` (RowParser) read every
// file of this corpus — delimiters, decimal commas, quotes, blanks, a BOM,
// CRLF, case and blanks in names, unused columns — to the same numbers.
struct Dialect {
  const char* name;
  std::string header;
  // Formats one row from (t, r, x).
  std::string (*row)(double t, double r, double x);
};

std::string Format(const char* pattern, double t, double r, double x) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, pattern, t, r, x);
  return buffer;
}

std::string DecimalComma(std::string text) {
  for (char& c : text) {
    if (c == '.') c = ',';
  }
  return text;
}

const std::vector<Dialect>& Corpus() {
  static const std::vector<Dialect> corpus = {
      {"plain", "time,x_ref,x",
       [](double t, double r, double x) { return Format("%.17g,%.17g,%.17g", t, r, x); }},
      {"semicolon_decimal_comma", "Time (s);X_Ref;x",
       [](double t, double r, double x) {
         return DecimalComma(Format("%.6f;%.6f;%.6f", t, r, x));
       }},
      {"tab_quoted_bom_crlf", "\xEF\xBB\xBF\"t\"\t\"x_ref\"\t\"x\"\r",
       [](double t, double r, double x) { return Format("\"%.9g\"\t%.9g\t\"%.9g\"\r", t, r, x); }},
      {"blanks_plus_unused", " seconds , note , x_ref , x , other ",
       [](double t, double r, double x) {
         return Format(" %.12g , 7 , +%.12g , %.12g , 1e300", t, r + 2, x);
       }},
      {"quoted_delimiter_in_unused", "time,comment,x_ref,x",
       [](double t, double r, double x) { return Format("%.10g,\"a, b\",%.10g,%.10g", t, r, x); }},
  };
  return corpus;
}

TEST(MonitorRowParser, ReadsACorpusToTheNumbersLoadCsvReads) {
  lyapcert::testing::TempDir dir("monitor_parser_corpus");
  ColumnSpec columns;
  columns.reference = {"x_ref"};
  columns.state = {"x"};
  for (const Dialect& d : Corpus()) {
    std::ostringstream text;
    text << d.header << "\n";
    for (int i = 0; i < 40; ++i) {
      const double t = 0.05 * i;
      text << d.row(t, 0.25 * (i / 10), 1.0 / (1 + i)) << "\n";
    }
    const std::string path = dir.File(std::string(d.name) + ".csv");
    std::ofstream(path, std::ios::binary) << text.str();
    const Dataset loaded = LoadCsv(path, columns);

    RowParser parser(columns, '\0', path);
    std::istringstream lines(text.str());
    std::string line;
    std::vector<double> times, refs, states;
    while (std::getline(lines, line)) {
      const RowParser::Result r = parser.Feed(line);
      ASSERT_NE(r, RowParser::Result::kMalformed) << d.name << ": " << parser.error();
      if (r != RowParser::Result::kRow) continue;
      times.push_back(parser.time());
      refs.push_back(parser.values()[0]);
      states.push_back(parser.values()[1]);
    }
    ASSERT_EQ(static_cast<Eigen::Index>(times.size()), loaded.samples()) << d.name;
    for (std::size_t i = 0; i < times.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      EXPECT_EQ(times[i], loaded.time[k]) << d.name << " row " << i;
      EXPECT_EQ(refs[i], loaded.reference(k, 0)) << d.name << " row " << i;
      EXPECT_EQ(states[i], loaded.state(k, 0)) << d.name << " row " << i;
    }
  }
}

}  // namespace
}  // namespace lyapcert::monitor
