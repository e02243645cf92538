// lyapcert — the measured input w and how it enters the decrease condition.
//
// With an input, the certificate's condition outside the claimed level v is
//   V̇ ≤ −λ(V − v) + 2ξᵀG w,   G = Q B,
// the input-to-state reading of DESIGN.md (trap 10). B (n x p) is not a free
// parameter of the certificate search: it is identified from the data by
// least squares on the accelerations, ë = A₂ξ + B₂w + c + noise, a criterion
// that knows nothing of V or of the verdict, so it cannot be tuned to
// certify (docs/verdict.md gives the argument). The first m rows of B are
// zero: ė is a state, not driven by w.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "lyapcert/dataset.h"

namespace lyapcert {

/// The identified input model of a dataset.
struct InputModel {
  std::vector<std::string> names;  ///< p input names (Dataset::input_names)
  Eigen::MatrixXd gain;            ///< B, n x p (zero rows for e)
  /// Per input: false when the log holds too little of it to identify its
  /// column of B (it never moved); that column is then 0.
  std::vector<bool> identified;
  /// RMS of the acceleration residual ë − A₂ξ − B₂w − c, and with B = 0.
  double residual_rms = 0;
  double residual_rms_without_input = 0;

  [[nodiscard]] Eigen::Index inputs() const { return gain.cols(); }
};

/// Least-squares identification of B from the data's accelerations. With no
/// input columns, an n x 0 gain.
[[nodiscard]] InputModel IdentifyInputModel(const Dataset& data);

/// B·w at every sample (N x n: the part of ξ̇ the input explains), or an empty
/// matrix when `gain` has no columns or does not match data.input's columns.
/// The one place the input term is formed (learners, verifier, fit).
[[nodiscard]] Eigen::MatrixXd InputRates(const Dataset& data, const Eigen::MatrixXd& gain);

/// The best linear autonomous model of what the input does not explain:
/// ë − B₂w = A₂ξ + c + residual (least squares), A = [0 I; A₂].
struct AutonomousFit {
  Eigen::MatrixXd a;  ///< n x n
  double residual_rms = 0;
  double r_squared = 0;  ///< share of the variance of ë − B₂w the fit explains
  /// Of the eigenvalue of A with the largest real part: Re/|λ| (−1 a real
  /// decay, 0 undamped, > 0 growing). A diagnostic of the verdict's "orbit"
  /// evidence, never a reason to certify (docs/verdict.md).
  double damping_ratio = -1;
  double spectral_abscissa = 0;  ///< largest Re λ(A), 1/(time unit)
};

[[nodiscard]] AutonomousFit IdentifyAutonomous(const Dataset& data, const Eigen::MatrixXd& gain);

/// A copy of `data` with ξ̇ replaced by the part the input does not explain,
/// ξ̇ − B w: what a learner fits a Q to (then V̇ of the copy is V̇ − 2ξᵀGw).
[[nodiscard]] Dataset WithoutInput(const Dataset& data, const Eigen::MatrixXd& gain);

}  // namespace lyapcert

namespace lyapcert {

/// The ISS gain in the user's units: entry (k, j) bounds how far a constant
/// input j of unit size can hold the error on axis k once the claimed set is
/// reached: from V̇ ≤ −λ(V − v) + 2ξᵀQBw ≤ −λ(V − v) + 2√V·‖Q^{1/2}B w‖,
/// √V settles below 2‖Q^{1/2}B e_j‖/λ per unit of w_j (v = 0), and
/// |e_k| ≤ √V·sqrt((Q⁻¹)_kk). m x p; empty without input or for λ = 0.
[[nodiscard]] Eigen::MatrixXd ErrorPerUnitInput(const Eigen::MatrixXd& q,
                                                const Eigen::MatrixXd& gain, double lambda);

}  // namespace lyapcert

namespace lyapcert {

/// A stored gain (columns named `names`) laid out for `data`'s input columns:
/// a column the gain does not name gets 0 (its effect is then unexplained, the
/// conservative reading); a named input the data lacks is 0 there anyway.
[[nodiscard]] Eigen::MatrixXd GainForInputs(const Dataset& data,
                                            const std::vector<std::string>& names,
                                            const Eigen::MatrixXd& gain);

}  // namespace lyapcert
