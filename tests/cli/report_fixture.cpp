// Writes the reports the browser test opens: a certified one-axis log (the
// demo loop, neural learner) and a three-axis log with one growing axis
// (convex learner, not certified), each as certificate JSON + HTML report,
// the latter once more with convex witness spans (witness.*), the demo's
// certificate re-verified on a log where it fails (rejected.*); with --plots
// also the SVG figures of the first.
//   report_fixture OUT_DIR [--plots]
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "lyapcert/certificate.h"
#include "lyapcert/certify.h"
#include "lyapcert/report.h"
#include "lyapcert/reverify.h"
#include "lyapcert/simulate.h"

namespace {

void Write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string Report(const std::string& dir, const std::string& name,
                   const lyapcert::SimulationSpec& spec, lyapcert::CertifyOptions options,
                   const std::vector<std::string>& units) {
  lyapcert::RawSeries series = lyapcert::Simulate(spec);
  series.source = name + ".csv";
  const lyapcert::Dataset data = lyapcert::MakeDataset(series);
  const lyapcert::CertifyResult result = lyapcert::Certify(data, options);
  const std::string json = lyapcert::CertificateJson(result, data, options);
  Write(dir + "/" + name + ".json", json);
  lyapcert::ReportOptions report;
  report.units = units;
  lyapcert::WriteHtmlReport(dir + "/" + name + ".html", json, data, report);
  std::printf("%s: %s\n", name.c_str(), std::string(lyapcert::to_string(result.verdict)).c_str());
  return json;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: report_fixture OUT_DIR [--plots]\n");
    return 2;
  }
  const std::string dir = argv[1];
  const bool plots = argc > 2 && std::strcmp(argv[2], "--plots") == 0;
  try {
    std::filesystem::create_directories(dir);
    lyapcert::CertifyOptions neural;
    neural.threads = 1;
    const lyapcert::SimulationSpec demo = lyapcert::DemoSpec();
    Report(dir, "demo", demo, neural, {"m"});

    lyapcert::CertifyOptions convex;
    convex.method = lyapcert::Method::kConvex;
    convex.threads = 1;
    for (const auto& c : lyapcert::LabelledSuite()) {
      if (c.spec.name != "one_unstable_axis") continue;
      const std::string json = Report(dir, "multi", c.spec, convex, {});
      // The same log with witness spans on the growing axis' last 40 s, in
      // case the certificate carries none of its own: the page must mark them.
      nlohmann::json doc = nlohmann::json::parse(json);
      if (!doc.contains("convex") || !doc["convex"].contains("witness") ||
          doc["convex"]["witness"].empty()) {
        doc["convex"] = {{"status", "infeasible"},
                         {"message", "fixture: witness spans added by report_fixture"},
                         {"witness",
                          {{{"begin", 60.0}, {"end", 75.5}, {"weight", 0.4}},
                           {{"begin", 82.0}, {"end", 99.0}, {"weight", 0.6}}}}};
      }
      lyapcert::RawSeries series = lyapcert::Simulate(c.spec);
      series.source = "multi.csv";
      const lyapcert::Dataset data = lyapcert::MakeDataset(series);
      Write(dir + "/witness.json", doc.dump());
      lyapcert::WriteHtmlReport(dir + "/witness.html", doc.dump(), data);
    }
    {
      // The demo's certificate re-verified on a log where the loop loses its
      // damping at t = 30 s (as `lyapcert report` does): the verifier rejects
      // it there, so the page must be red whatever the file claims.
      const lyapcert::StoredCertificate cert = lyapcert::ReadCertificate(dir + "/demo.json");
      lyapcert::SimulationSpec failing = demo;
      failing.change_time = 30;
      failing.damping_after = Eigen::MatrixXd::Constant(1, 1, -0.4);
      lyapcert::RawSeries series = lyapcert::Simulate(failing);
      series.source = "rejected.csv";
      const lyapcert::Dataset data = lyapcert::MakeDataset(series);
      lyapcert::ReportOptions report;
      report.units = {"m"};
      report.verification = lyapcert::Reverify(cert, data);
      if (report.verification->holds()) {
        std::fprintf(stderr, "report_fixture: the demo certificate holds on the failing log\n");
        return 1;
      }
      Write(dir + "/rejected.json", cert.json);
      lyapcert::WriteHtmlReport(dir + "/rejected.html", cert.json, data, report);
      std::printf(
          "rejected: the file claims %s, the verifier finds %s\n",
          std::string(lyapcert::to_string(report.verification->issued_verdict)).c_str(),
          std::string(lyapcert::to_string(report.verification->verification.verdict)).c_str());
    }
    if (plots) {
      lyapcert::RawSeries series = lyapcert::Simulate(demo);
      series.source = "demo.csv";
      const lyapcert::Dataset data = lyapcert::MakeDataset(series);
      std::ifstream in(dir + "/demo.json");
      const std::string json((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
      lyapcert::ReportOptions report;
      report.units = {"m"};
      for (const auto& f : lyapcert::WritePlots(dir + "/plots", json, data, report))
        std::printf("%s\n", f.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "report_fixture: %s\n", e.what());
    return 1;
  }
  return 0;
}
