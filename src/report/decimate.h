// Decimation of long logs for plotting (internal to the report).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace lyapcert::report {

/// Indexes (sorted, unique) of the samples to plot for a group of series
/// sharing one time axis: `time` is cut into `buckets` equal spans and each
/// span keeps its first and last sample and the argmin and argmax of every
/// column of `series` (N x k), so peaks and the envelope survive. Samples with
/// keep[i] set are always kept (keep may be empty). When N ≤ 2·(k + 1)·buckets the
/// log is small enough and every index is returned.
[[nodiscard]] std::vector<Eigen::Index> DecimateMinMax(const Eigen::VectorXd& time,
                                                       const Eigen::MatrixXd& series, int buckets,
                                                       const std::vector<bool>& keep = {});

/// Indexes (sorted, unique) for a scatter of (x_i, y_i): a cells x cells grid
/// over the bounding box; each occupied cell keeps the sample of largest
/// priority[i]. Samples with keep[i] set are always kept. Non-finite points
/// are dropped.
[[nodiscard]] std::vector<Eigen::Index> DecimateGrid(const Eigen::VectorXd& x,
                                                     const Eigen::VectorXd& y,
                                                     const Eigen::VectorXd& priority, int cells,
                                                     const std::vector<bool>& keep = {});

}  // namespace lyapcert::report
