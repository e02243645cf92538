// Small statistics helpers of the verifier.
#pragma once

#include <cstddef>
#include <vector>

namespace lyapcert {

/// Quantile p ∈ [0, 1] (linear interpolation between order statistics).
/// Reorders `values`.
double Quantile(std::vector<double>& values, double p);

/// x[0..n) sorted in descending order (radix sort, O(n); no NaN; −0 sorts
/// below +0).
std::vector<double> SortedDescending(const double* x, std::size_t n);

/// Clopper–Pearson (exact binomial) upper confidence bound on a failure
/// probability after `failures` out of `trials`, at level `confidence`.
/// Returns 1 when trials == 0.
double ClopperPearsonUpper(long failures, long trials, double confidence);

}  // namespace lyapcert
