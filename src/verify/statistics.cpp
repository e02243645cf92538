#include "verify/statistics.h"

#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>

namespace lyapcert {
namespace {

// Key whose unsigned order is the numeric order of the double (NaN-free).
std::uint64_t OrderKey(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return (bits >> 63) != 0 ? ~bits : bits | (std::uint64_t{1} << 63);
}

}  // namespace

// An LSD radix sort on 16-bit digits of OrderKey: four linear passes
// instead of N log N comparisons.
std::vector<double> SortedDescending(const double* x, std::size_t n) {
  if (n < 4096) {  // below that the 2¹⁶ buckets cost more than comparing
    std::vector<double> sorted(x, x + n);
    std::sort(sorted.begin(), sorted.end(),
              [](double a, double b) { return OrderKey(a) > OrderKey(b); });
    return sorted;
  }
  std::vector<std::uint64_t> keys(n), spare(n);
  for (std::size_t i = 0; i < n; ++i) keys[i] = ~OrderKey(x[i]);
  constexpr int kDigitBits = 16;
  constexpr std::size_t kBuckets = std::size_t{1} << kDigitBits;
  std::vector<std::size_t> count(kBuckets);
  for (int shift = 0; shift < 64; shift += kDigitBits) {
    std::fill(count.begin(), count.end(), 0);
    for (std::uint64_t k : keys) ++count[(k >> shift) & (kBuckets - 1)];
    if (count[(keys.empty() ? 0 : keys[0] >> shift) & (kBuckets - 1)] == n) continue;  // one digit
    std::size_t total = 0;
    for (std::size_t& c : count) total += std::exchange(c, total);
    for (std::uint64_t k : keys) spare[count[(k >> shift) & (kBuckets - 1)]++] = k;
    keys.swap(spare);
  }
  std::vector<double> sorted(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t key = ~keys[i];
    const std::uint64_t bits = (key >> 63) != 0 ? key & ~(std::uint64_t{1} << 63) : ~key;
    std::memcpy(&sorted[i], &bits, sizeof bits);
  }
  return sorted;
}

double Quantile(std::vector<double>& values, double p) {
  if (values.empty()) return 0.0;
  const double pos = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(lo), values.end());
  const double a = values[lo];
  if (lo + 1 >= values.size()) return a;
  const double b =
      *std::min_element(values.begin() + static_cast<std::ptrdiff_t>(lo) + 1, values.end());
  return a + (pos - static_cast<double>(lo)) * (b - a);
}

double ClopperPearsonUpper(long failures, long trials, double confidence) {
  if (trials <= 0) return 1.0;
  if (failures >= trials) return 1.0;
  // The exact one-sided bound: p_u with P(X ≤ k; n, p_u) = 1 − confidence,
  // i.e. the confidence quantile of Beta(k + 1, n − k).
  return boost::math::binomial_distribution<double>::find_upper_bound_on_p(
      static_cast<double>(trials), static_cast<double>(failures), 1.0 - confidence);
}

}  // namespace lyapcert

namespace lyapcert {

double IntegratedAutocorrelationTime(const std::vector<std::vector<double>>& runs,
                                     std::size_t max_lag_cap) {
  // Pooled mean and autocovariances over the runs (each a contiguous series).
  double sum = 0;
  std::size_t count = 0;
  std::size_t longest = 0;
  for (const auto& r : runs) {
    for (double x : r) sum += x;
    count += r.size();
    longest = std::max(longest, r.size());
  }
  if (count < 4) return 1.0;
  const double mean = sum / static_cast<double>(count);
  auto autocov = [&](std::size_t lag) {
    double acc = 0;
    std::size_t pairs = 0;
    for (const auto& r : runs) {
      for (std::size_t i = 0; i + lag < r.size(); ++i) {
        acc += (r[i] - mean) * (r[i + lag] - mean);
        ++pairs;
      }
    }
    return pairs > 0 ? acc / static_cast<double>(count) : 0.0;
  };
  const double c0 = autocov(0);
  if (!(c0 > 0)) return 1.0;
  // Sokal's adaptive window: τ = 1 + 2 Σ_{k≤W} ρ_k with the smallest W ≥ 5τ.
  double tau = 1.0;
  const std::size_t max_lag = std::min({longest - 1, count / 4, max_lag_cap});
  for (std::size_t lag = 1; lag <= max_lag; ++lag) {
    tau += 2.0 * autocov(lag) / c0;
    if (static_cast<double>(lag) >= 5.0 * tau) break;
  }
  return std::clamp(tau, 1.0, static_cast<double>(count));
}

}  // namespace lyapcert
