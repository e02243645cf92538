// lyapcert — internal: the unit-RMS scale of the learning coordinates
// (scaling.h, DESIGN.md trap 3), one rule for Scale() and for the
// verifier's condition number of Q in those coordinates.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace lyapcert::internal {

/// sqrt(Σ x_i² / N); NaN for an empty column.
[[nodiscard]] inline double Rms(const Eigen::Ref<const Eigen::VectorXd>& column) {
  return std::sqrt(column.squaredNorm() / static_cast<double>(column.size()));
}

/// S of ξ̃ = S⁻¹ξ: the RMS of each column of xi (N x n), and 1 where that
/// is zero or not finite (a constant-zero component carries no unit
/// information; so does a column of no rows).
[[nodiscard]] inline Eigen::VectorXd UnitRmsScale(const Eigen::Ref<const Eigen::MatrixXd>& xi) {
  Eigen::VectorXd scale(xi.cols());
  for (Eigen::Index j = 0; j < xi.cols(); ++j) {
    const double rms = Rms(xi.col(j));
    scale(j) = std::isfinite(rms) && rms > 0 ? rms : 1.0;
  }
  return scale;
}

}  // namespace lyapcert::internal
