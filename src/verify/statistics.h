// Small statistics helpers of the verifier.
#pragma once

#include <vector>

namespace lyapcert {

/// Quantile p ∈ [0, 1] (linear interpolation between order statistics).
/// Reorders `values`.
double Quantile(std::vector<double>& values, double p);

/// Clopper–Pearson (exact binomial) upper confidence bound on a failure
/// probability after `failures` out of `trials`, at level `confidence`.
/// Returns 1 when trials == 0.
double ClopperPearsonUpper(long failures, long trials, double confidence);

}  // namespace lyapcert
