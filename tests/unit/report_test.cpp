// The HTML report: written atomically, self-contained, the certificate
// embedded verbatim, bad certificates rejected with a message; decimation
// keeps peaks and violations; the static figures are SVG.
#include "lyapcert/report.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <regex>
#include <sstream>
#include <string>

#include "lyapcert/certificate.h"
#include "lyapcert/certify.h"
#include "lyapcert/error.h"
#include "lyapcert/reverify.h"
#include "lyapcert/simulate.h"
#include "lyapcert/verify.h"
#include "report/decimate.h"

namespace lyapcert {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A damped oscillator, e = e^{-σt}cos(ωt), in error mode: its Q comes from
// the certificate below, which need not be optimal for the report.
Dataset Oscillator(Eigen::Index n, double duration) {
  RawSeries s;
  s.source = "oscillator.csv";
  s.axes = {"x"};
  s.time = Eigen::VectorXd::LinSpaced(n, 0.0, duration);
  s.error.resize(n, 1);
  for (Eigen::Index i = 0; i < n; ++i)
    s.error(i, 0) = std::exp(-0.3 * s.time(i)) * std::cos(2.0 * s.time(i));
  return MakeDataset(s);
}

std::string CertificateFor(const Dataset& data, double level = 0.05, double lambda = 0.2) {
  json doc;
  doc["schema_version"] = 1;
  doc["version"] = "test";
  doc["verdict"] = "certified";
  doc["certified"] = true;
  doc["reason"] = "test certificate";
  doc["method"] = "convex";
  doc["lambda"] = lambda;
  doc["lambda_max"] = 0.4;
  doc["level"] = level;
  doc["epsilon"] = lambda * level;
  doc["epsilon_max"] = 0.1;
  doc["epsilon_quantiles"] = {{"q50", -0.1}, {"q90", -0.01}, {"q99", 0.01}};
  doc["v_max"] = 1.2;
  doc["dimension"] = data.dimension();
  doc["axes"] = data.axes;
  doc["state"] = {"e_x", "de_x"};
  doc["Q"] = {{1.0, 0.1}, {0.1, 0.3}};
  doc["L"] = {{1.0, 0.0}, {0.1, 0.5385164807134504}};
  doc["samples"] = data.samples();
  doc["ultimate_bound"] = json::array({{{"axis", "x"},
                                        {"bound", 0.2},
                                        {"max_abs_error", 1.0},
                                        {"ratio", 0.2},
                                        {"noise_std", 0.001},
                                        {"signal_to_noise", 1000.0},
                                        {"verdict", "certified"}}});
  doc["input"] = {{"file", data.source}};
  return doc.dump();
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The text of <script type="application/json" id="...">.
std::string ScriptJson(const std::string& html, const std::string& id) {
  const std::string open = "<script type=\"application/json\" id=\"" + id + "\">";
  const std::size_t begin = html.find(open);
  EXPECT_NE(begin, std::string::npos) << id;
  if (begin == std::string::npos) return {};
  const std::size_t end = html.find("</script>", begin);
  return html.substr(begin + open.size(), end - begin - open.size());
}

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("lyapcert_report_test_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ReportTest, WritesOneFileAtomicallyWithTheCertificateVerbatim) {
  const Dataset data = Oscillator(2000, 20.0);
  const std::string cert = CertificateFor(data);
  const fs::path out = dir_ / "report.html";
  {
    std::ofstream old(out);
    old << "previous content";
  }
  WriteHtmlReport(out.string(), cert, data);
  // Only the target remains: the temporary file was renamed onto it.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"report.html"});
  const std::string html = Slurp(out);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(ScriptJson(html, "lyapcert-certificate"), cert);
  EXPECT_NE(html.find("lyapcert report — oscillator.csv"), std::string::npos);
  // The chart library and the page's scripts are inlined.
  EXPECT_NE(html.find("echarts"), std::string::npos);
  EXPECT_NE(html.find("LyapcertCharts"), std::string::npos);
  EXPECT_EQ(html.find("@@"), std::string::npos) << "a template marker was left";
}

TEST_F(ReportTest, LoadsNothingFromOutside) {
  const Dataset data = Oscillator(500, 10.0);
  const fs::path out = dir_ / "r.html";
  WriteHtmlReport(out.string(), CertificateFor(data), data);
  const std::string html = Slurp(out);
  // No src/href/url() with a scheme or a protocol-relative address.
  const std::regex external(R"re((src|href|action)\s*=\s*["']?\s*(https?:|ftp:|//))re",
                            std::regex::icase);
  EXPECT_FALSE(std::regex_search(html, external));
  EXPECT_EQ(html.find("url(http"), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  // A script element with a src attribute would be a request.
  EXPECT_FALSE(std::regex_search(html, std::regex(R"(<script[^>]*\ssrc=)", std::regex::icase)));
  // And the page forbids any fetch itself.
  EXPECT_NE(html.find("default-src 'none'"), std::string::npos);
}

TEST_F(ReportTest, ScriptEndInsideTheCertificateIsEscaped) {
  Dataset data = Oscillator(500, 10.0);
  json doc = json::parse(CertificateFor(data));
  doc["reason"] = "tricky </script><script>alert(1)</script> <!-- text";
  const std::string cert = doc.dump();
  const fs::path out = dir_ / "r.html";
  WriteHtmlReport(out.string(), cert, data);
  const std::string html = Slurp(out);
  EXPECT_EQ(html.find("alert(1)</script>"), std::string::npos);
  const std::string embedded = ScriptJson(html, "lyapcert-certificate");
  EXPECT_NE(embedded.find("\\u003c/script>"), std::string::npos);
  EXPECT_EQ(json::parse(embedded), doc);  // same document, only '<' spelled \u003c
}

TEST_F(ReportTest, RejectsBadCertificatesWithAMessage) {
  const Dataset data = Oscillator(500, 10.0);
  const std::string path = (dir_ / "r.html").string();
  const auto message = [&](const std::string& cert) {
    try {
      WriteHtmlReport(path, cert, data);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("{\"Q\": [1, 2"),
            "<certificate>:1: column 12: not valid JSON: syntax error while parsing array - "
            "unexpected end of input; expected ']'");
  EXPECT_NE(message("{\"Q\": [1e400]}")
                .find("<certificate>:1: column 8: not valid JSON: number "
                      "overflow parsing '1e400'"),
            std::string::npos);
  EXPECT_NE(message("[1, 2]").find("not a JSON object"), std::string::npos);

  json doc = json::parse(CertificateFor(data));
  doc["Q"] = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}};
  EXPECT_NE(message(doc.dump()).find("column 'Q': expected a 2x2 array"), std::string::npos);
  doc["dimension"] = 4;
  doc["axes"] = {"x", "y"};
  doc["Q"] = {
      {1.0, 0.0, 0.0, 0.0}, {0.0, 1.0, 0.0, 0.0}, {0.0, 0.0, 1.0, 0.0}, {0.0, 0.0, 0.0, 1.0}};
  EXPECT_NE(message(doc.dump()).find("4 rows, but the data has dimension 2"), std::string::npos);

  doc = json::parse(CertificateFor(data));
  doc["Q"][1][0] = "x";
  EXPECT_NE(message(doc.dump()).find("entry (1,0) is not a number"), std::string::npos);

  doc = json::parse(CertificateFor(data));
  doc["axes"] = {"altitude"};
  EXPECT_NE(message(doc.dump()).find("certificate axes [altitude] differ from the data's [x]"),
            std::string::npos);

  doc = json::parse(CertificateFor(data));
  doc.erase("lambda");
  const std::string m = message(doc.dump());
  EXPECT_NE(m.find("lambda"), std::string::npos) << m;
  EXPECT_NE(m.find("missing field in certificate"), std::string::npos) << m;
  EXPECT_FALSE(fs::exists(path)) << "nothing is written on bad input";

  ReportOptions two_units;
  two_units.units = {"m", "s"};
  try {
    WriteHtmlReport(path, CertificateFor(data), data, two_units);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2 units given for 1 axes"), std::string::npos)
        << e.what();
  }
}

TEST_F(ReportTest, UnwritableDirectoryIsAnInputError) {
  const Dataset data = Oscillator(500, 10.0);
  EXPECT_THROW(WriteHtmlReport((dir_ / "missing" / "r.html").string(), CertificateFor(data), data),
               InputError);
}

TEST_F(ReportTest, PlottedViolationsAreTheVerifiers) {
  // A log with noise, certified by the convex learner: the plotted
  // violations are exactly the samples the verifier counts.
  SimulationSpec spec = DemoSpec();
  spec.duration = 20;
  RawSeries series = Simulate(spec);
  const Dataset data = MakeDataset(series);
  CertifyOptions options;
  options.method = Method::kConvex;
  options.threads = 1;
  const CertifyResult result = Certify(data, options);
  const std::string cert = CertificateJson(result, data, options);
  const fs::path out = dir_ / "r.html";
  WriteHtmlReport(out.string(), cert, data);
  const json payload = json::parse(ScriptJson(Slurp(out), "lyapcert-data"));
  EXPECT_EQ(payload["violations"]["count"].get<long long>(), result.verification.violations);
  EXPECT_EQ(payload["violations"]["t"].size(),
            static_cast<std::size_t>(result.verification.violations));
  EXPECT_EQ(payload["samples"].get<long long>(), data.samples());
  // Short log: every sample plotted.
  EXPECT_FALSE(payload["decimated"].get<bool>());
  EXPECT_EQ(payload["decrease"]["t"].size(), static_cast<std::size_t>(data.samples()));
  EXPECT_EQ(payload["axes"][0]["error"]["t"].size(), static_cast<std::size_t>(data.samples()));
  EXPECT_EQ(payload["axes"][0]["phase"]["t"].size(), static_cast<std::size_t>(data.samples()));
}

TEST_F(ReportTest, ShowsTheVerifiersVerdictWhenGiven) {
  // `lyapcert report` re-verifies and passes the verdict: the page's data
  // carries it (page.js shows it instead of the file's, red when it fails).
  const Dataset data = Oscillator(2000, 20.0);
  const std::string cert = CertificateFor(data);  // claims "certified"
  const fs::path plain = dir_ / "plain.html";
  WriteHtmlReport(plain.string(), cert, data);
  EXPECT_FALSE(json::parse(ScriptJson(Slurp(plain), "lyapcert-data")).contains("verification"));

  ReportOptions options;
  Reverification r;
  r.verification.verdict = Verdict::kNotCertified;
  r.verification.reason = "growth no input explains";
  r.verification.level = 0.25;
  r.verification.violations = 7;
  r.verification.samples_outside = 9;
  r.verification.axes.push_back({"x", 0.5, 1.0, 0.5, 0.001, 1000.0, Verdict::kNotCertified});
  r.issued_verdict = Verdict::kCertified;
  r.thresholds.max_bound_ratio = 0.001;
  r.threshold_differences = {"max bound ratio: issued with 0.8, judged with 0.001 (stricter here)"};
  options.verification = r;
  const fs::path out = dir_ / "checked.html";
  WriteHtmlReport(out.string(), cert, data, options);
  const std::string html = Slurp(out);
  EXPECT_EQ(ScriptJson(html, "lyapcert-certificate"), cert)
      << "the file is still embedded verbatim";
  const json v = json::parse(ScriptJson(html, "lyapcert-data"))["verification"];
  EXPECT_EQ(v["verdict"], "not_certified");
  EXPECT_EQ(v["holds"], false);
  EXPECT_EQ(v["reason"], "growth no input explains");
  EXPECT_EQ(v["issued_verdict"], "certified");
  EXPECT_EQ(v["level"], 0.25);
  EXPECT_EQ(v["violations"], 7);
  EXPECT_EQ(v["samples_outside"], 9);
  EXPECT_EQ(v["axes"][0]["verdict"], "not_certified");
  EXPECT_EQ(v["thresholds"]["max_bound_ratio"], 0.001);
  EXPECT_EQ(v["thresholds"]["violation_budget"], 0.05);
  ASSERT_EQ(v["threshold_differences"].size(), 1u);
  // The page has the sentence and the red style for it.
  EXPECT_NE(html.find("This certificate does not hold on this log"), std::string::npos);
  EXPECT_NE(html.find("body.does-not-hold"), std::string::npos);
}

TEST_F(ReportTest, MillionSampleLogStaysAFewMegabytes) {
  const Dataset data = Oscillator(1'000'000, 1000.0);
  const fs::path out = dir_ / "big.html";
  WriteHtmlReport(out.string(), CertificateFor(data), data);
  const auto size = fs::file_size(out);
  RecordProperty("bytes", std::to_string(size));
  EXPECT_LT(size, 5u * 1024 * 1024) << size;
  const json payload = json::parse(ScriptJson(Slurp(out), "lyapcert-data"));
  EXPECT_TRUE(payload["decimated"].get<bool>());
  EXPECT_EQ(payload["samples"].get<long long>(), 1'000'000);
  EXPECT_LT(payload["decrease"]["t"].size(), 20'000u);
}

// ---- decimation -------------------------------------------------------------

TEST(Decimate, SmallLogsAreKeptWhole) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(100, 0, 1);
  const Eigen::MatrixXd s = Eigen::MatrixXd::Zero(100, 2);
  const auto idx = report::DecimateMinMax(t, s, 50);
  ASSERT_EQ(idx.size(), 100u);
  for (std::size_t i = 0; i < idx.size(); ++i) EXPECT_EQ(idx[i], static_cast<Eigen::Index>(i));
}

TEST(Decimate, MinMaxKeepsPeaksEndsAndViolations) {
  std::mt19937_64 rng(20240601);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Eigen::Index n = 200'000;
  const int buckets = 100;
  Eigen::VectorXd t(n);
  Eigen::MatrixXd s(n, 2);
  double clock = 0;
  std::uniform_real_distribution<double> step(0.5e-3, 1.5e-3);  // uneven stamps
  for (Eigen::Index i = 0; i < n; ++i) {
    t(i) = clock;
    clock += step(rng);
    s(i, 0) = std::sin(1e-3 * static_cast<double>(i)) + 0.1 * noise(rng);
    s(i, 1) = noise(rng);
  }
  s(123'457, 1) = 50.0;  // a lone spike
  s(98'765, 0) = -40.0;
  std::vector<bool> keep(static_cast<std::size_t>(n), false);
  std::uniform_int_distribution<Eigen::Index> pick(0, n - 1);
  std::vector<Eigen::Index> kept;
  for (int j = 0; j < 1000; ++j) {
    const Eigen::Index i = pick(rng);
    keep[static_cast<std::size_t>(i)] = true;
    kept.push_back(i);
  }
  const auto idx = report::DecimateMinMax(t, s, buckets, keep);
  EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
  EXPECT_EQ(std::adjacent_find(idx.begin(), idx.end()), idx.end());
  EXPECT_LE(idx.size(), static_cast<std::size_t>(buckets) * 6 + 1000 + 6);
  const auto has = [&](Eigen::Index i) { return std::binary_search(idx.begin(), idx.end(), i); };
  for (Eigen::Index i : kept) EXPECT_TRUE(has(i)) << i;
  EXPECT_TRUE(has(0));
  EXPECT_TRUE(has(n - 1));
  EXPECT_TRUE(has(123'457));
  EXPECT_TRUE(has(98'765));
  // Per bucket the envelope survives: the max of each bucket is present.
  const double span = t(n - 1) - t(0);
  for (int b = 0; b < buckets; ++b) {
    Eigen::Index best = -1;
    for (Eigen::Index i = 0; i < n; ++i) {
      const int bi = std::min(buckets - 1, static_cast<int>((t(i) - t(0)) / span * buckets));
      if (bi == b && (best < 0 || s(i, 1) > s(best, 1))) best = i;
    }
    ASSERT_GE(best, 0);
    EXPECT_TRUE(has(best)) << "bucket " << b;
  }
}

TEST(Decimate, GridKeepsTheWorstSamplePerCellAndKeptOnes) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  const Eigen::Index n = 50'000;
  Eigen::VectorXd x(n), y(n), p(n);
  for (Eigen::Index i = 0; i < n; ++i) x(i) = g(rng), y(i) = g(rng), p(i) = g(rng);
  x(10) = std::nan("");  // dropped, not a crash
  const Eigen::Index worst = 4242;
  p(worst) = 100.0;
  std::vector<bool> keep(static_cast<std::size_t>(n), false);
  keep[77] = keep[78] = true;
  const int cells = 20;
  const auto idx = report::DecimateGrid(x, y, p, cells, keep);
  EXPECT_LE(idx.size(), static_cast<std::size_t>(cells * cells) + 2);
  EXPECT_GT(idx.size(), 100u);
  EXPECT_TRUE(std::binary_search(idx.begin(), idx.end(), worst));
  EXPECT_TRUE(std::binary_search(idx.begin(), idx.end(), Eigen::Index{77}));
  EXPECT_TRUE(std::binary_search(idx.begin(), idx.end(), Eigen::Index{78}));
  EXPECT_FALSE(std::binary_search(idx.begin(), idx.end(), Eigen::Index{10}));
}

// ---- static figures ---------------------------------------------------------

TEST_F(ReportTest, PlotsAreSvgFiles) {
  const Dataset data = Oscillator(3000, 30.0);
  const auto files = WritePlots((dir_ / "plots").string(), CertificateFor(data), data);
  std::vector<std::string> names;
  for (const auto& f : files) {
    names.push_back(fs::path(f).filename().string());
    const std::string svg = Slurp(f);
    EXPECT_EQ(svg.rfind("<svg", 0), 0u) << f;
    EXPECT_GT(std::count(svg.begin(), svg.end(), '<'), 50) << f;
    EXPECT_NE(svg.find("<path"), std::string::npos) << f;
  }
  // Error mode: no reference/state figure; no learning runs: no loss figure.
  EXPECT_EQ(names, (std::vector<std::string>{"decrease.svg", "error-0.svg", "phase-0.svg",
                                             "q-matrix.svg"}));
}

TEST_F(ReportTest, PlotsNeedNode) {
  const Dataset data = Oscillator(500, 10.0);
  ReportOptions options;
  options.node_executable = (dir_ / "no-node").string();
  try {
    (void)WritePlots((dir_ / "plots").string(), CertificateFor(data), data, options);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Node.js executable not found"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace lyapcert
