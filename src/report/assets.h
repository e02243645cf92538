// The report's web assets, embedded at build time (src/report/embed.cmake).
#pragma once

#include <string_view>

namespace lyapcert::report {

/// The bytes of an embedded asset ("echarts.js", "template.html",
/// "report.css", "charts.js", "page.js", "plots.cjs"); empty if unknown.
[[nodiscard]] std::string_view Asset(std::string_view name);

}  // namespace lyapcert::report
