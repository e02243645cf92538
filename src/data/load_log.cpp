// LoadLog: one entry point for both log kinds (CSV, PX4 ULog), used by
// certify, verify, report and the Python package alike.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>

#include "data/build.h"
#include "data/ulog_table.h"
#include "lyapcert/dataset.h"
#include "lyapcert/error.h"
#include "lyapcert/ulog.h"

namespace lyapcert {
namespace {

void CheckUlogSpec(const std::string& path, const ColumnSpec& c) {
  if (!c.time.empty()) {
    throw InputError(path, 0, "",
                     "a ULog file is timed by each topic's timestamp field; --time (time column) "
                     "is for CSV files");
  }
  const bool positions = !c.reference.empty() || !c.state.empty();
  if (positions && !c.error.empty()) {
    throw InputError(path, 0, "", "give either reference + state series or error series, not both");
  }
  if (!positions && c.error.empty()) {
    throw InputError(path, 0, "", "no axes: give reference + state series or error series");
  }
  const std::vector<std::string>& axes = positions ? c.state : c.error;
  auto same = [&](const std::vector<std::string>& v, const char* what) {
    if (!v.empty() && v.size() != axes.size()) {
      throw InputError(path, 0, "",
                       std::to_string(v.size()) + " " + what + " series but " +
                           std::to_string(axes.size()) + (positions ? " state" : " error") +
                           " series; give one per axis");
    }
  };
  if (positions && c.reference.size() != c.state.size()) {
    throw InputError(path, 0, "",
                     std::to_string(c.reference.size()) + " reference series but " +
                         std::to_string(c.state.size()) + " state series; give one per axis");
  }
  if (positions && (!c.error_rate.empty() || !c.error_accel.empty())) {
    throw InputError(path, 0, "", "error_rate / error_accel series need error series");
  }
  if (!positions && (!c.reference_rate.empty() || !c.reference_accel.empty())) {
    throw InputError(path, 0, "",
                     "reference_rate / reference_accel series need reference + state series; "
                     "with error series give the reference's motion as input series");
  }
  same(c.error_rate, "error_rate");
  same(c.error_accel, "error_accel");
  same(c.reference_rate, "reference_rate");
  same(c.reference_accel, "reference_accel");
}

Dataset LoadUlog(const std::string& path, const ColumnSpec& c, const LoadOptions& options) {
  data::CheckOptions(options, path);
  CheckUlogSpec(path, c);
  const bool positions = !c.state.empty();
  // The first state (or error) series times the dataset; every other is held.
  std::vector<data::UlogRequest> requests;
  requests.push_back({positions ? c.state[0] : c.error[0], false});
  const std::pair<const std::vector<std::string>*, bool> groups[] = {
      {&c.state, false},           {&c.reference, true},    {&c.error, false},
      {&c.error_rate, false},      {&c.error_accel, false}, {&c.reference_rate, false},
      {&c.reference_accel, false}, {&c.input, false}};
  for (const auto& [names, constant] : groups) {
    for (const auto& name : *names) requests.push_back({name, constant});
  }
  const data::UlogTable table = data::ReadUlogTable(path, requests);
  const auto n = static_cast<Eigen::Index>(table.time.size());
  std::size_t next = 1;
  auto matrix = [&](const std::vector<std::string>& names) {
    Eigen::MatrixXd out(n, static_cast<Eigen::Index>(names.size()));
    for (Eigen::Index k = 0; k < out.cols(); ++k, ++next) {
      if (table.constants[next]) {
        out.col(k).setConstant(*table.constants[next]);
      } else {
        out.col(k) = Eigen::Map<const Eigen::VectorXd>(table.columns[next].data(), n);
      }
    }
    return out;
  };
  RawSeries s;
  s.source = path;
  s.axes = positions ? c.state : c.error;
  s.time = Eigen::Map<const Eigen::VectorXd>(table.time.data(), n);
  if (positions) s.state = matrix(c.state);
  if (positions) s.reference = matrix(c.reference);
  if (!positions) s.error = matrix(c.error);
  if (!c.error_rate.empty()) s.error_rate = matrix(c.error_rate);
  if (!c.error_accel.empty()) s.error_accel = matrix(c.error_accel);
  if (!c.reference_rate.empty()) s.reference_rate = matrix(c.reference_rate);
  if (!c.reference_accel.empty()) s.reference_accel = matrix(c.reference_accel);
  if (!c.input.empty()) {
    s.input = matrix(c.input);
    s.input_names = c.input;
  }
  data::RowCounts counts;
  counts.rows_read = table.base_messages;
  Dataset out = data::BuildDataset(std::move(s), options, counts);
  out.input_sha256 = table.sha256;
  out.samples_before_reference = table.dropped_before;
  return out;
}

bool NamedUlg(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".ulg" || ext == ".ULG";
}

}  // namespace

bool IsUlogFile(const std::string& path) {
  std::error_code ec;
  // Only a regular file is sniffed: reading a pipe's first bytes would take
  // them from the CSV reader.
  if (!std::filesystem::is_regular_file(path, ec)) return NamedUlg(path);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  char magic[7] = {};
  if (f && std::fread(magic, 1, sizeof magic, f.get()) == sizeof magic &&
      std::memcmp(magic, "ULog\x01\x12\x35", sizeof magic) == 0) {
    return true;
  }
  return NamedUlg(path);
}

Dataset LoadLog(const std::string& path, const ColumnSpec& columns, const LoadOptions& options) {
  if (IsUlogFile(path)) return LoadUlog(path, columns, options);
  return LoadCsv(path, columns, options);
}

}  // namespace lyapcert
