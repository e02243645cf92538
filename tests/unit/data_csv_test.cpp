// LoadCsv: formats accepted and every kind of bad input, message asserted.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "data/sha256.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"

namespace lyapcert {
namespace {

std::string TempPath(const std::string& name) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / "lyapcert_data_csv";
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::string Write(const std::string& name, const std::string& bytes) {
  const std::string path = TempPath(name);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

// A well-formed log: time, reference, state, an unused text column.
std::string Rows(int n, const std::string& sep = ",", const std::string& eol = "\n",
                 int first = 0) {
  std::ostringstream out;
  out.precision(17);
  for (int i = first; i < first + n; ++i) {
    const double t = 0.1 * i;
    out << t << sep << 1.0 << sep << 1.0 - std::exp(-t) << sep << "ok" << eol;
  }
  return out.str();
}

const std::string kHeader = "time,ref,x,note\n";

ColumnSpec Positions() {
  ColumnSpec c;
  c.reference = {"ref"};
  c.state = {"x"};
  return c;
}

// Loads and returns the InputError message (fails the test if none).
std::string ErrorOf(const std::string& path, const ColumnSpec& spec, const LoadOptions& o = {}) {
  try {
    (void)LoadCsv(path, spec, o);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << path;
  return "";
}

#define EXPECT_HAS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)

TEST(LoadCsv, ReadsPositionsLog) {
  const std::string path = Write("good.csv", kHeader + Rows(50));
  const Dataset d = LoadCsv(path, Positions());
  EXPECT_EQ(d.samples(), 50);
  EXPECT_EQ(d.axes, std::vector<std::string>{"x"});
  EXPECT_EQ(d.rows_read, 50u);
  EXPECT_EQ(d.rows_skipped, 0u);
  ASSERT_EQ(d.xi.cols(), 2);
  ASSERT_EQ(d.reference.rows(), 50);
  // e = 1 - x = exp(-t), ė = -exp(-t), ë = exp(-t).
  for (Eigen::Index i = 0; i < d.samples(); ++i) {
    const double e = std::exp(-d.time[i]);
    EXPECT_NEAR(d.xi(i, 0), e, 1e-12);
    // Clean data: the narrowest window (0.6 s); edge fits are asymmetric.
    EXPECT_NEAR(d.xi(i, 1), -e, 2e-3);
    EXPECT_EQ(d.xi_dot(i, 0), d.xi(i, 1));
    EXPECT_NEAR(d.xi_dot(i, 1), e, 4e-2);
  }
  EXPECT_EQ(d.input_sha256, Sha256File(path));
  ASSERT_EQ(d.segments.size(), 1u);
  EXPECT_GT(d.smoothing_window, 0.0);
  EXPECT_EQ(d.noise_std.size(), 1);
}

TEST(LoadCsv, EmptyFile) {
  const std::string msg = ErrorOf(Write("empty.csv", ""), Positions());
  EXPECT_HAS(msg, "empty.csv");
  EXPECT_HAS(msg, "empty file");
}

TEST(LoadCsv, HeaderOnly) {
  const std::string msg = ErrorOf(Write("header_only.csv", kHeader), Positions());
  EXPECT_HAS(msg, "header_only.csv:1");
  EXPECT_HAS(msg, "no data rows");
}

TEST(LoadCsv, OneRow) {
  const std::string msg = ErrorOf(Write("one_row.csv", kHeader + Rows(1)), Positions());
  EXPECT_HAS(msg, "one_row.csv");
  EXPECT_HAS(msg, "too few samples: 1 row");
  EXPECT_HAS(msg, "need at least 8");
}

TEST(LoadCsv, UnknownColumnListsAvailable) {
  ColumnSpec spec = Positions();
  spec.state = {"y"};
  const std::string msg = ErrorOf(Write("unknown.csv", kHeader + Rows(20)), spec);
  EXPECT_HAS(msg, "unknown.csv:1, column 'y'");
  EXPECT_HAS(msg, "no such state column");
  EXPECT_HAS(msg, "'time', 'ref', 'x', 'note'");
}

TEST(LoadCsv, NoTimeColumnListsAvailable) {
  const std::string msg =
      ErrorOf(Write("no_time.csv", "clock,ref,x,note\n" + Rows(20)), Positions());
  EXPECT_HAS(msg, "no_time.csv:1");
  EXPECT_HAS(msg, "no time column found");
  EXPECT_HAS(msg, "'clock', 'ref', 'x', 'note'");
}

TEST(LoadCsv, MismatchedListLengths) {
  ColumnSpec spec = Positions();
  spec.state = {"x", "ref"};
  const std::string msg = ErrorOf(Write("mismatch.csv", kHeader + Rows(20)), spec);
  EXPECT_HAS(msg, "1 reference column(s) but 2 state column(s)");
  ColumnSpec mixed = Positions();
  mixed.error = {"x"};
  EXPECT_HAS(ErrorOf(TempPath("mismatch.csv"), mixed), "not both");
}

TEST(LoadCsv, NonNumericCell) {
  const std::string text = kHeader + Rows(15) + "1.5,1,abc,ok\n" + Rows(5, ",", "\n", 16);
  const std::string msg = ErrorOf(Write("log.csv", text), Positions());
  EXPECT_HAS(msg, "log.csv:17, column 'x': not a number: 'abc'");
}

TEST(LoadCsv, NaNCell) {
  const std::string text = kHeader + Rows(3) + "0.3,1,NaN,ok\n" + Rows(10, ",", "\n", 4);
  const std::string msg = ErrorOf(Write("nan.csv", text), Positions());
  EXPECT_HAS(msg, "nan.csv:5, column 'x': NaN value: 'NaN'");
}

TEST(LoadCsv, InfCell) {
  const std::string text = kHeader + Rows(3) + "0.3,-inf,0.5,ok\n" + Rows(10, ",", "\n", 4);
  const std::string msg = ErrorOf(Write("inf.csv", text), Positions());
  EXPECT_HAS(msg, "inf.csv:5, column 'ref': infinite value: '-inf'");
  const std::string overflow = kHeader + Rows(3) + "0.3,1e999,0.5,ok\n" + Rows(10, ",", "\n", 4);
  EXPECT_HAS(ErrorOf(Write("overflow.csv", overflow), Positions()),
             "overflow.csv:5, column 'ref': infinite value: '1e999'");
}

TEST(LoadCsv, EmptyCell) {
  const std::string text = kHeader + Rows(3) + "0.3,,0.5,ok\n" + Rows(10, ",", "\n", 4);
  EXPECT_HAS(ErrorOf(Write("empty_cell.csv", text), Positions()),
             "empty_cell.csv:5, column 'ref': empty cell");
}

TEST(LoadCsv, RaggedRow) {
  const std::string text = kHeader + Rows(6) + "0.6,1\n" + Rows(10, ",", "\n", 7);
  const std::string msg = ErrorOf(Write("ragged.csv", text), Positions());
  EXPECT_HAS(msg, "ragged.csv:8");
  EXPECT_HAS(msg, "ragged row: 2 fields, need at least 3");
  EXPECT_HAS(msg, "'x'");
}

TEST(LoadCsv, UnsortedTime) {
  const std::string text = kHeader + Rows(10) + "0.5,1,0.2,ok\n" + Rows(10, ",", "\n", 11);
  const std::string msg = ErrorOf(Write("unsorted.csv", text), Positions());
  EXPECT_HAS(msg, "unsorted.csv:12, column 'time': time goes backwards: '0.5' after line 11");
}

TEST(LoadCsv, RepeatedTime) {
  const std::string text = kHeader + Rows(10) + "0.9,1,0.2,ok\n" + Rows(10, ",", "\n", 11);
  const std::string msg = ErrorOf(Write("repeated.csv", text), Positions());
  EXPECT_HAS(msg, "repeated.csv:12, column 'time': repeated time stamp: '0.9' after line 11");
}

TEST(LoadCsv, CrlfAndBomAccepted) {
  const std::string text =
      "\xef\xbb\xbf"
      "time,ref,x,note\r\n" +
      Rows(30, ",", "\r\n");
  const Dataset d = LoadCsv(Write("crlf_bom.csv", text), Positions());
  EXPECT_EQ(d.samples(), 30);
  EXPECT_NEAR(d.xi(29, 0), std::exp(-2.9), 1e-12);
  // Line numbers stay physical with CRLF.
  const std::string bad =
      "\xef\xbb\xbf"
      "time,ref,x,note\r\n" +
      Rows(3, ",", "\r\n") + "0.3,1,zz,ok\r\n";
  EXPECT_HAS(ErrorOf(Write("crlf_bad.csv", bad), Positions()),
             "crlf_bad.csv:5, column 'x': not a number: 'zz'");
}

TEST(LoadCsv, SemicolonSniffed) {
  const Dataset d = LoadCsv(Write("semi.csv", "time;ref;x;note\n" + Rows(20, ";")), Positions());
  EXPECT_EQ(d.samples(), 20);
  EXPECT_NEAR(d.state(5, 0), 1 - std::exp(-0.5), 1e-12);
}

TEST(LoadCsv, SemicolonWithDecimalComma) {
  std::string text = "time;ref;x\n";
  for (int i = 0; i < 12; ++i) text += std::to_string(i) + ",5;2;1,25\n";
  const Dataset d = LoadCsv(Write("decimal_comma.csv", text), Positions());
  EXPECT_DOUBLE_EQ(d.time[1], 1.5);
  EXPECT_DOUBLE_EQ(d.xi(0, 0), 0.75);
}

TEST(LoadCsv, TabSniffed) {
  const Dataset d = LoadCsv(Write("tab.tsv", "time\tref\tx\tnote\n" + Rows(20, "\t")), Positions());
  EXPECT_EQ(d.samples(), 20);
}

TEST(LoadCsv, ForcedDelimiter) {
  LoadOptions o;
  o.delimiter = ';';
  // Sniffing would pick the comma; forcing ';' makes one big column.
  const std::string msg = ErrorOf(Write("forced.csv", kHeader + Rows(20)), Positions(), o);
  EXPECT_HAS(msg, "available columns: 'time,ref,x,note'");
}

TEST(LoadCsv, QuotedHeaderAndTimeAutoDetect) {
  std::string text = "\"Time (s)\",\"pitch, deg\",\"pitch cmd\",comment\n";
  for (int i = 0; i < 20; ++i) {
    text +=
        std::to_string(0.5 * i) + "," + std::to_string(0.1 * i) + ",2,\"a, \"\"quoted\"\" note\"\n";
  }
  ColumnSpec spec;
  spec.reference = {"pitch cmd"};
  spec.state = {"pitch, deg"};
  const Dataset d = LoadCsv(Write("quoted.csv", text), spec);
  EXPECT_EQ(d.samples(), 20);
  EXPECT_EQ(d.axes[0], "pitch, deg");
  EXPECT_NEAR(d.xi(4, 0), 2 - 0.4, 1e-12);
  EXPECT_NEAR(d.xi(4, 1), -0.2, 1e-9);  // d/dt of -0.2 t
}

TEST(LoadCsv, ConstantReferenceLiteral) {
  ColumnSpec spec;
  spec.reference = {"1.5"};
  spec.state = {"x"};
  const Dataset d = LoadCsv(Write("literal.csv", kHeader + Rows(20)), spec);
  ASSERT_EQ(d.reference.rows(), 20);
  EXPECT_DOUBLE_EQ(d.reference(7, 0), 1.5);
  EXPECT_NEAR(d.xi(7, 0), 1.5 - (1 - std::exp(-0.7)), 1e-12);
}

TEST(LoadCsv, ErrorModeWithGivenRate) {
  std::string text = "t,err,err_dot\n";
  for (int i = 0; i < 40; ++i) {
    const double t = 0.05 * i;
    text += std::to_string(t) + "," + std::to_string(t * t * t) + "," + std::to_string(3 * t * t) +
            "\n";
  }
  ColumnSpec spec;
  spec.error = {"err"};
  spec.error_rate = {"err_dot"};
  const Dataset d = LoadCsv(Write("error_mode.csv", text), spec);
  EXPECT_TRUE(d.reference.size() == 0);
  for (Eigen::Index i = 0; i < d.samples(); ++i) {
    EXPECT_NEAR(d.xi(i, 1), 3 * d.time[i] * d.time[i], 1e-5);
    EXPECT_NEAR(d.xi_dot(i, 1), 6 * d.time[i], 1e-4);  // derivative of the given ė
  }
}

TEST(LoadCsv, SkipBadRowsCounts) {
  const std::string text =
      kHeader + Rows(5) + "0.5,1,abc,ok\n0.6,nan,1,ok\n0.7,1\n" + Rows(10, ",", "\n", 8);
  LoadOptions o;
  o.skip_bad_rows = true;
  const Dataset d = LoadCsv(Write("skip.csv", text), Positions(), o);
  EXPECT_EQ(d.rows_read, 18u);
  EXPECT_EQ(d.rows_skipped, 3u);
  EXPECT_EQ(d.samples(), 15);
}

TEST(LoadCsv, FromToWindow) {
  LoadOptions o;
  o.from = 1.0;
  o.to = 3.0;
  const Dataset d = LoadCsv(Write("window.csv", kHeader + Rows(50)), Positions(), o);
  EXPECT_EQ(d.rows_read, 50u);
  EXPECT_EQ(d.samples(), 21);  // t = 1.0 ... 3.0
  EXPECT_EQ(d.rows_outside_window, 29u);
  EXPECT_NEAR(d.time[0], 1.0, 1e-12);
  // Bad cells outside the window are not read.
  const std::string bad = kHeader + Rows(3) + "0.3,1,abc,ok\n" + Rows(40, ",", "\n", 4);
  EXPECT_EQ(LoadCsv(Write("window_bad.csv", bad), Positions(), o).samples(), 21);
  o.from = 10.0;
  o.to = 20.0;
  EXPECT_HAS(ErrorOf(TempPath("window.csv"), Positions(), o), "after the from/to window");
}

TEST(LoadCsv, GapSplitsSegmentsAndDropsShortPieces) {
  // 30 rows, a gap, 5 rows (too short: dropped), a gap, 20 rows.
  const std::string text = kHeader + Rows(30) + Rows(5, ",", "\n", 100) + Rows(20, ",", "\n", 200);
  const Dataset d = LoadCsv(Write("gaps.csv", text), Positions());
  ASSERT_EQ(d.segments.size(), 2u);
  EXPECT_EQ(d.segments[0].begin, 0);
  EXPECT_EQ(d.segments[0].end, 30);
  EXPECT_EQ(d.segments[1].begin, 30);
  EXPECT_EQ(d.segments[1].end, 50);
  EXPECT_EQ(d.samples_dropped_short_segments, 5u);
  EXPECT_EQ(d.samples(), 50);
}

TEST(LoadCsv, MissingFile) {
  EXPECT_HAS(ErrorOf(TempPath("does_not_exist.csv"), Positions()), "cannot open file");
}

TEST(LoadCsv, Utf16Rejected) {
  EXPECT_HAS(ErrorOf(Write("utf16.csv", std::string("\xff\xfet\0i\0", 6)), Positions()), "UTF-16");
}

TEST(LoadCsv, PlainAndDecoratedCellsReadAlike) {
  // Plain numbers are parsed while splitting; blanks, quotes, '+' and a
  // trailing CR take the general path. Both give the same values.
  const std::string text =
      "time,e,de,dde\n"
      "0,1.5,-2,3e-1\n"
      "0.1, 2.5,\"-3\",+4\n"
      "0.2,3.5 ,.5,-0.25\r\n"
      "\"0.3\",4.5,1E2,7\n"
      "+0.4,-5.5,0,-.75\n"
      "0.5,6,1,2\n0.6,7,1,2\n0.7,8,1,2\n";
  ColumnSpec c;
  c.error = {"e"};
  c.error_rate = {"de"};
  c.error_accel = {"dde"};
  const Dataset d = LoadCsv(Write("mixed.csv", text), c);
  ASSERT_EQ(d.samples(), 8);
  const double e[] = {1.5, 2.5, 3.5, 4.5, -5.5, 6, 7, 8};
  const double de[] = {-2, -3, 0.5, 100, 0, 1, 1, 1};
  const double dde[] = {0.3, 4, -0.25, 7, -0.75, 2, 2, 2};
  for (Eigen::Index i = 0; i < 8; ++i) {
    EXPECT_DOUBLE_EQ(d.time[i], 0.1 * static_cast<double>(i)) << i;
    EXPECT_EQ(d.xi(i, 0), e[i]) << i;
    EXPECT_EQ(d.xi(i, 1), de[i]) << i;
    EXPECT_EQ(d.xi_dot(i, 1), dde[i]) << i;
  }
  // Number-like prefixes are not numbers: the general path names them.
  EXPECT_HAS(
      ErrorOf(Write("prefix.csv", kHeader + Rows(3) + "0.3,1,0.5x,ok\n" + Rows(9, ",", "\n", 4)),
              Positions()),
      "prefix.csv:5, column 'x': not a number: '0.5x'");
  EXPECT_HAS(
      ErrorOf(Write("negnan.csv", kHeader + Rows(3) + "0.3,1,-nan,ok\n" + Rows(9, ",", "\n", 4)),
              Positions()),
      "negnan.csv:5, column 'x': NaN value: '-nan'");
  EXPECT_HAS(ErrorOf(Write("negover.csv",
                           kHeader + Rows(3) + "0.3,-1e999,0.5,ok\n" + Rows(9, ",", "\n", 4)),
                     Positions()),
             "negover.csv:5, column 'ref': infinite value: '-1e999'");
}

TEST(LoadCsv, LargeFileStreams) {
  // 200k rows, two axes, lines longer than one read block in total.
  const std::string path = TempPath("large.csv");
  {
    std::ofstream out(path, std::ios::binary);
    out << "time,r1,x1,r2,x2,extra1,extra2\n";
    char line[200];
    for (int i = 0; i < 200000; ++i) {
      const double t = 0.001 * i;
      const int len = std::snprintf(line, sizeof(line), "%.3f,0,%.9f,1,%.9f,123456,text\n", t,
                                    std::sin(t), 1 - std::cos(t));
      out.write(line, len);
    }
  }
  ColumnSpec spec;
  spec.reference = {"r1", "r2"};
  spec.state = {"x1", "x2"};
  const Dataset d = LoadCsv(path, spec);
  EXPECT_EQ(d.samples(), 200000);
  EXPECT_EQ(d.dimension(), 4);
  EXPECT_EQ(d.input_sha256, Sha256File(path));
  EXPECT_NEAR(d.xi(100000, 2), -std::cos(100.0), 1e-6);      // ė_1 = -cos t
  EXPECT_NEAR(d.xi_dot(100000, 3), -std::cos(100.0), 1e-3);  // ë_2 = -cos t
}

// Silent misreads (issue 12): a decimal comma in a comma-delimited file made
// a row of more fields than the header, read as 99 with 9856 dropped.
TEST(LoadCsv, MoreFieldsThanTheHeaderIsAnError) {
  const std::string path = Write(
      "decimal_comma.csv", kHeader + Rows(20) + "2.0,1,99,9856,ok\n" + Rows(20, ",", "\n", 21));
  EXPECT_EQ(ErrorOf(path, Positions()),
            path +
                ":22: 5 fields but the header has 4 (a decimal comma, like 99,9856, in a "
                "comma-delimited file?); allow_extra_fields ignores "
                "extra fields");
  // Quoted delimiters are one field.
  const std::string quoted = Write(
      "quoted_extra.csv", kHeader + Rows(20) + "2.0,1,0.5,\"a,b\"\n" + Rows(20, ",", "\n", 21));
  EXPECT_EQ(LoadCsv(quoted, Positions()).samples(), 41);
  LoadOptions allow;
  allow.allow_extra_fields = true;
  EXPECT_EQ(LoadCsv(path, Positions(), allow).samples(), 41);
}

// A last line without a line break that is short of the header's fields, or
// whose last cell ends in '.', was cut off: never data.
TEST(LoadCsv, PartialLastRowIsNotData) {
  for (const std::string& tail : {"3.0,1,0.", "3.0,1", "3.0,1,0.95,"}) {
    const std::string path = Write("partial.csv", kHeader + Rows(30) + tail);
    const Dataset d = LoadCsv(path, Positions());
    EXPECT_EQ(d.samples(), 30) << tail;
    EXPECT_EQ(d.rows_skipped, 1u) << tail;
  }
  // A complete last row without a line break is data.
  const std::string whole = kHeader + Rows(30) + "3.0,1,0.95,ok";
  EXPECT_EQ(LoadCsv(Write("whole_last.csv", whole), Positions()).samples(), 31);
  // A short row with its line break is still an error (ragged).
  const std::string ragged = Write("ragged_last.csv", kHeader + Rows(30) + "3.0,1\n");
  EXPECT_HAS(ErrorOf(ragged, Positions()), ":32: ragged row");
}

}  // namespace
}  // namespace lyapcert
