// lyapcert — unit-free learning coordinates (DESIGN.md trap 3).
#include "lyapcert/scaling.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "learn/neural/scaled_rows.h"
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

// Rows gathered per block: B·w of a block costs a few kB, never N rows.
constexpr Eigen::Index kBlockRows = 4096;

}  // namespace

ScaledData internal::ScaleRows(const Dataset& data, const Eigen::MatrixXd& gain,
                               Eigen::Index max_rows) {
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
  // The input changes ξ̇ only: the scales are those of ξ.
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

  // InputRates' condition: a gain for every input column.
  const bool input = gain.cols() > 0 && gain.cols() == data.input.cols();
  const Eigen::Index rows = std::clamp<Eigen::Index>(max_rows, 1, samples);
  const Eigen::RowVectorXd inverse_scale = out.scale.cwiseInverse().transpose();
  out.xi.resize(rows, n);
  out.xi_dot.resize(rows, n);
  Eigen::MatrixXd xd, w;
  for (Eigen::Index begin = 0; begin < rows;) {
    // Every block but a lone small log holds >= kBlockRows rows, so B·w takes
    // the same (GEMM) kernel as the product over all rows: the same numbers.
    const Eigen::Index size = rows - begin < 2 * kBlockRows ? rows - begin : kBlockRows;
    xd.resize(size, n);
    if (input) w.resize(size, data.input.cols());
    for (Eigen::Index r = 0; r < size; ++r) {
      const Eigen::Index i = (begin + r) * samples / rows;  // LossSamples' stride
      out.xi.row(begin + r) = data.xi.row(i).array() * inverse_scale.array();
      xd.row(r) = data.xi_dot.row(i);
      if (input) w.row(r) = data.input.row(i);
    }
    if (input) xd -= w * gain.transpose();
    out.xi_dot.middleRows(begin, size) =
        (xd.array().rowwise() * inverse_scale.array()) / out.rate_scale;
    begin += size;
  }
  if (input && !out.xi_dot.allFinite()) {
    throw InputError(data.source, 0, "", "xi or xi_dot holds NaN or Inf: cannot scale");
  }
  return out;
}

ScaledData Scale(const Dataset& data) { return internal::ScaleRows(data, {}, data.xi.rows()); }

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
