// lyapcert — internal: the learning coordinates of what the input does not
// explain, on every sample or on the even stride the neural loss reads
// (Certify's path: no N-sized copy of the dataset).
#pragma once

#include <Eigen/Core>

#include "lyapcert/dataset.h"
#include "lyapcert/scaling.h"

namespace lyapcert::internal {

/// Scale(WithoutInput(data, gain)) on the rows r·N/k, r < k = min(N,
/// max_rows) — every row when N ≤ max_rows — bit for bit, without forming
/// the copy or B·w for all N samples. An empty gain: Scale(data) on those rows.
[[nodiscard]] ScaledData ScaleRows(const Dataset& data, const Eigen::MatrixXd& gain,
                                   Eigen::Index max_rows);

}  // namespace lyapcert::internal
