// lyapcert — unit-free learning coordinates (DESIGN.md trap 3).
#include "lyapcert/scaling.h"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "lyapcert/error.h"
#include "support/unit_rms.h"

namespace lyapcert {
namespace {

using internal::Rms;

bool UsableScale(double s) { return std::isfinite(s) && s > 0; }

void CheckShapes(const ScaledData& scaled, const Eigen::MatrixXd& q, const char* what) {
  const Eigen::Index n = scaled.scale.size();
  if (q.rows() != n || q.cols() != n) {
    throw InputError(std::string(what) + ": Q is " + std::to_string(q.rows()) + " x " +
                     std::to_string(q.cols()) + ", the scaling is for n = " + std::to_string(n));
  }
}

}  // namespace

ScaledData Scale(const Dataset& data) {
  const Eigen::Index samples = data.xi.rows();
  const Eigen::Index n = data.xi.cols();
  if (samples == 0 || n == 0) {
    throw InputError(data.source, 0, "",
                     "cannot scale an empty dataset (" + std::to_string(samples) +
                         " samples, n = " + std::to_string(n) + ")");
  }
  if (n % 2 != 0 || data.xi_dot.rows() != samples || data.xi_dot.cols() != n) {
    throw InputError(data.source, 0, "",
                     "xi is " + std::to_string(samples) + " x " + std::to_string(n) +
                         " and xi_dot " + std::to_string(data.xi_dot.rows()) + " x " +
                         std::to_string(data.xi_dot.cols()) +
                         ": they must be N x n with n = 2 x axes");
  }
  if (!data.xi.allFinite() || !data.xi_dot.allFinite()) {
    throw InputError(data.source, 0, "", "xi or xi_dot holds NaN or Inf: cannot scale");
  }
  const Eigen::Index m = n / 2;

  ScaledData out;
  out.scale = internal::UnitRmsScale(data.xi);

  // Time unit: the loop's own rate RMS(ė)/RMS(e), averaged over the axes
  // where both are non-zero; 1 when no axis moves.
  double rate_sum = 0;
  int rate_count = 0;
  for (Eigen::Index k = 0; k < m; ++k) {
    const double e_rms = Rms(data.xi.col(k));
    const double rate_rms = Rms(data.xi.col(m + k));
    if (UsableScale(e_rms) && UsableScale(rate_rms) && UsableScale(rate_rms / e_rms)) {
      rate_sum += rate_rms / e_rms;
      ++rate_count;
    }
  }
  out.rate_scale = rate_count > 0 ? rate_sum / rate_count : 1.0;
  if (!UsableScale(out.rate_scale)) out.rate_scale = 1.0;

  const Eigen::RowVectorXd inverse_scale = out.scale.cwiseInverse().transpose();
  out.xi = data.xi.array().rowwise() * inverse_scale.array();
  out.xi_dot = (data.xi_dot.array().rowwise() * inverse_scale.array()) / out.rate_scale;
  return out;
}

Eigen::MatrixXd ToPhysical(const ScaledData& scaled, const Eigen::MatrixXd& q_scaled) {
  CheckShapes(scaled, q_scaled, "ToPhysical");
  const Eigen::VectorXd inverse_scale = scaled.scale.cwiseInverse();
  // Q = S⁻¹ Q̃ S⁻¹.
  return inverse_scale.asDiagonal() * q_scaled * inverse_scale.asDiagonal();
}

Eigen::MatrixXd ToScaled(const ScaledData& scaled, const Eigen::MatrixXd& q_physical) {
  CheckShapes(scaled, q_physical, "ToScaled");
  // Q̃ = S Q S.
  return scaled.scale.asDiagonal() * q_physical * scaled.scale.asDiagonal();
}

}  // namespace lyapcert
