// lyapcert — the HTML report and the static figures (docs/report.md).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lyapcert/dataset.h"
#include "lyapcert/reverify.h"

namespace lyapcert {

/// What the report shows besides the certificate. Every number about the
/// certificate comes from the certificate JSON; the data only supplies the
/// time series, evaluated with the certificate's Q and λ — except the
/// verdict, when `verification` is given.
struct ReportOptions {
  /// The verifier's verdict on the plotted log (Reverify with the verifier's
  /// thresholds). When given, the page's badge, reason and colour are this
  /// verdict, not the file's; a certificate that does not hold gets a red page
  /// that says so, with the file's claim and the threshold differences beside
  /// it. Empty: the file's verdict is shown, which is right only for a
  /// certificate just issued on this data (CertificateJson of a Certify
  /// result); for a stored certificate, set it (Reverify on the data drawn).
  std::optional<Reverification> verification;
  /// Page title; empty: "lyapcert report — <data.source>".
  std::string title;
  /// Unit of each axis' position/error (e.g. "ft", "rad"), shown beside the
  /// ultimate bounds and on the axes; empty entries (or an empty vector) are
  /// shown without a unit. Size 0 or m.
  std::vector<std::string> units;
  /// Unit of the time stamps (rates are in 1/time_unit).
  std::string time_unit = "s";
  /// Time-series decimation: the log is cut into this many equal time
  /// buckets per chart and each bucket keeps its first, last, smallest and
  /// largest sample of every plotted series (min/max decimation: peaks
  /// survive). Logs with at most ~4 points per bucket are kept whole.
  int time_buckets = 1500;
  /// Phase planes of logs with at most this many samples are drawn whole.
  int phase_max_points = 20000;
  /// Longer logs: a cells x cells grid over (e, ė); each occupied cell keeps
  /// the sample with the largest V̇ + λV (violations are drawn apart).
  int phase_cells = 300;
  /// Most violation samples (V > level and V̇ + λV > ε) plotted individually;
  /// all of them when there are fewer, else the largest excesses.
  int max_violation_points = 50000;
  /// `WritePlots` only: width and height of each figure in CSS pixels.
  int plot_width = 900;
  int plot_height = 420;
  /// `WritePlots` only: the Node.js executable; empty searches PATH for
  /// `node`, then `nodejs`.
  std::string node_executable;
};

/// Writes one self-contained HTML file (no network request when opened from
/// file://): the verdict, the certificate (embedded unchanged as JSON), and
/// interactive charts of the log, the phase planes, V̇ + λV over time, the
/// training losses and Q. The file is written atomically (temporary file +
/// rename). Throws InputError if the certificate JSON is malformed, does not
/// match the data (dimension, axes) or the file cannot be written.
void WriteHtmlReport(const std::string& path, const std::string& certificate_json,
                     const Dataset& data, const ReportOptions& options = {});

/// Writes the report's figures as SVG files into `dir` (created if missing)
/// and returns their paths: the same chart definitions as the HTML page,
/// rendered server-side by ECharts under Node.js. Throws InputError as
/// WriteHtmlReport does, and if Node.js cannot be found or fails.
[[nodiscard]] std::vector<std::string> WritePlots(const std::string& dir,
                                                  const std::string& certificate_json,
                                                  const Dataset& data,
                                                  const ReportOptions& options = {});

}  // namespace lyapcert
