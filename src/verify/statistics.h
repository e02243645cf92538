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

/// ClopperPearsonUpper(failures, trials, confidence) <= limit, decided by one
/// binomial CDF instead of the quantile's root search: the bound is at most
/// `limit` iff P(X <= failures; trials, limit) <= 1 - confidence.
bool ClopperPearsonUpperAtMost(long failures, long trials, double confidence, double limit);

}  // namespace lyapcert

namespace lyapcert {

/// Integrated autocorrelation time τ = 1 + 2 Σ ρ_k of a series made of
/// contiguous runs (pooled mean and autocovariances; Sokal's adaptive window
/// W ≥ 5τ). N samples then carry about N/τ independent ones: τ = 1 for i.i.d.
/// data, (1 + φ)/(1 − φ) for an AR(1) series of coefficient φ. At least 1.
/// Lags beyond `max_lag_cap` are not summed (cost O(N · lags)).
double IntegratedAutocorrelationTime(const std::vector<std::vector<double>>& runs,
                                     std::size_t max_lag_cap = 1000);

}  // namespace lyapcert
