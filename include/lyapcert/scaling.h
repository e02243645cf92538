// lyapcert — unit-free coordinates for learning (trap 3 of DESIGN.md).
#pragma once

#include <Eigen/Core>

#include "lyapcert/dataset.h"

namespace lyapcert {

/// Learning coordinates: ξ̃ = S⁻¹ξ with S = diag(scale) (each component to
/// unit RMS) and time in units of 1/rate_scale, so ξ̃̇ = S⁻¹ξ̇ / rate_scale
/// and λ̃ = λ / rate_scale. Then c̃_i(Q̃) = c_i(Q) / rate_scale with
/// Q = S⁻¹ Q̃ S⁻¹: signs and ratios do not depend on units.
struct ScaledData {
  Eigen::MatrixXd xi;      ///< N x n
  Eigen::MatrixXd xi_dot;  ///< N x n
  Eigen::VectorXd scale;   ///< n, physical units per scaled unit
  double rate_scale = 1;   ///< 1/(time unit): RMS(ė)/RMS(e), averaged over axes
};

[[nodiscard]] ScaledData Scale(const Dataset& data);
/// Q in physical units from Q̃ in learning coordinates, and back.
[[nodiscard]] Eigen::MatrixXd ToPhysical(const ScaledData& scaled, const Eigen::MatrixXd& q_scaled);
[[nodiscard]] Eigen::MatrixXd ToScaled(const ScaledData& scaled, const Eigen::MatrixXd& q_physical);

}  // namespace lyapcert
