// lyapcert — the path shared by LoadCsv and MakeDataset: validation,
// segmentation, differentiation, noise estimate.
#pragma once

#include <string>

#include "lyapcert/dataset.h"

namespace lyapcert::data {

/// Degree of the local polynomial fits (documented in docs/data.md).
inline constexpr int kFitDegree = 3;

/// Throws InputError (naming `source`) for invalid options.
void CheckOptions(const LoadOptions& options, const std::string& source);

/// Rows already read and dropped by a caller that filters while streaming.
struct RowCounts {
  std::size_t rows_read = 0;  // 0: the series' own length
  std::size_t rows_skipped = 0;
  std::size_t rows_outside_window = 0;
  // The caller has checked every row: finite, inside from/to, strictly
  // increasing time (BuildDataset then skips that pass).
  bool validated = false;
};

/// Validates, windows and segments the series, then estimates the missing
/// derivatives and the noise floor. Rows are named "row k" (1-based) in
/// messages. `earlier` counts rows a streaming caller already dropped.
Dataset BuildDataset(RawSeries series, const LoadOptions& options, const RowCounts& earlier = {});

/// Maps the pages of [data, data + bytes) for writing in one system call
/// (Linux MADV_POPULATE_WRITE) instead of one page fault per page on first
/// touch, which costs ≈ 12 µs per 4 KiB page on virtual machines such as the
/// benchmark machine (docs/data.md). Small or unsupported: does nothing.
void PrefaultForWrite(void* data, std::size_t bytes);

/// Smallest step q such that (almost) every change between consecutive
/// samples is a whole multiple of q; 0 when the series is not quantised.
double QuantisationStep(const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace lyapcert::data
