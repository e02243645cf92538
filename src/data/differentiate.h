// lyapcert — local polynomial (Savitzky–Golay-type) fits on uneven time
// stamps, shared by LoadCsv and MakeDataset.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "lyapcert/dataset.h"

namespace lyapcert::data {

/// Result of fitting every column of `values` (N x k) locally around each
/// sample: value, first and second derivative of the local polynomial at the
/// sample, and the leverage h_ii (weight of the sample itself in its own fit).
struct LocalFit {
  Eigen::MatrixXd value;     // N x k
  Eigen::MatrixXd first;     // N x k
  Eigen::MatrixXd second;    // N x k
  Eigen::VectorXd leverage;  // N
};

/// Where a fit writes its results: column k of each output at
/// [k·stride, (k + 1)·stride), row by row; a null output is not computed.
/// `residual` is the leverage-corrected residual (y_i − ŷ_i)/sqrt(1 − h_ii)
/// of docs/data.md ("Noise floor"), the input of RobustStd.
struct FitOutput {
  Eigen::Index stride = 0;
  double* value = nullptr;
  double* first = nullptr;
  double* second = nullptr;
  double* leverage = nullptr;
  double* residual = nullptr;
};

/// Fewest samples in one local fit: 2·degree + 1.
int MinFitSamples(int degree);
/// Shortest segment that is kept: 2·degree + 2 samples.
Eigen::Index MinSegmentSamples(int degree);

/// Fits all columns at every sample: row i of the result is sample i. With
/// `centres` (sorted sample indices), only there: row j is centres[j] (rows of
/// centres outside every segment stay zero). Throws InputError for an invalid
/// window, degree or segment list.
LocalFit FitLocalPolynomial(const Eigen::VectorXd& time,
                            const Eigen::Ref<const Eigen::MatrixXd>& values,
                            const std::vector<Segment>& segments, double window, int degree,
                            const std::vector<Eigen::Index>* centres = nullptr);

/// FitLocalPolynomial writing into caller-owned storage, so a dataset's
/// columns are filled in place (no N x k result matrices). Rows that no
/// segment covers are not written.
void FitLocalPolynomialInto(const Eigen::VectorXd& time,
                            const Eigen::Ref<const Eigen::MatrixXd>& values,
                            const std::vector<Segment>& segments, double window, int degree,
                            const FitOutput& out,
                            const std::vector<Eigen::Index>* centres = nullptr);

/// At most about `max_centres` sample indices, evenly strided over the
/// samples inside `segments` (all of them when there are fewer).
std::vector<Eigen::Index> StridedCentres(const std::vector<Segment>& segments,
                                         Eigen::Index max_centres);

/// 1.4826 · median |r_j − median r|: the standard deviation of normal data,
/// robust to outliers; 0 for an empty vector.
double RobustStd(std::vector<double> r);
/// RobustStd of [first, last), reordering it.
double RobustStdInPlace(double* first, double* last);

/// Per column of `values`, the noise standard deviation estimated from one
/// local fit at `window`: RobustStd of the leverage-corrected residuals
/// r_i = (y_i − ŷ_i)/sqrt(1 − h_ii) at StridedCentres(segments, max_centres).
/// For white noise of std σ, E[(y_i − ŷ_i)²] = σ²(1 − h_ii) (docs/data.md).
Eigen::VectorXd ResidualNoiseStd(const Eigen::VectorXd& time,
                                 const Eigen::Ref<const Eigen::MatrixXd>& values,
                                 const std::vector<Segment>& segments, double window, int degree,
                                 Eigen::Index max_centres);

/// Default window (time units) for `values`: the widest window on a
/// geometric ladder from 2·degree·median_dt whose leverage-corrected residual
/// RMS stays within kResidualGrowth of the narrowest one on every axis that
/// carries noise (see docs/data.md).
double SelectWindow(const Eigen::VectorXd& time, const Eigen::Ref<const Eigen::MatrixXd>& values,
                    const std::vector<Segment>& segments, int degree, double median_dt);

/// Per column of `values`, the window SelectWindow would choose for that
/// column alone: each axis as wide as its own signal allows (a slow axis
/// beside a fast one is not held to the fast one's window). SelectWindow is
/// the narrowest of these over the columns that carry noise.
Eigen::VectorXd SelectWindows(const Eigen::VectorXd& time,
                              const Eigen::Ref<const Eigen::MatrixXd>& values,
                              const std::vector<Segment>& segments, int degree, double median_dt);

}  // namespace lyapcert::data
