#include "verify/statistics.h"

#include <algorithm>
#include <array>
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

// The keys live in the storage of the result, read and written through
// memcpy (their bit patterns are never doubles in flight), so the sort needs
// no second N-sized buffer.
std::uint64_t KeyAt(const double* slot) {
  std::uint64_t k;
  std::memcpy(&k, slot, sizeof k);
  return k;
}

void SetKey(double* slot, std::uint64_t k) { std::memcpy(slot, &k, sizeof k); }

// In-place MSD radix sort (American flag sort) of the keys in [a, a + n) on
// their 8-bit digits from `shift` down, ascending.
void RadixSortKeys(double* a, std::size_t n, int shift) {
  constexpr std::size_t kSmall = 64;
  if (n < kSmall) {  // insertion sort: buckets this small are cheaper compared
    for (std::size_t i = 1; i < n; ++i) {
      const std::uint64_t k = KeyAt(a + i);
      std::size_t j = i;
      for (; j > 0 && KeyAt(a + j - 1) > k; --j) SetKey(a + j, KeyAt(a + j - 1));
      SetKey(a + j, k);
    }
    return;
  }
  constexpr std::size_t kBuckets = 256;
  const auto digit = [shift](std::uint64_t k) { return (k >> shift) & (kBuckets - 1); };
  std::array<std::size_t, kBuckets> count{}, next{}, end{};
  for (std::size_t i = 0; i < n; ++i) ++count[digit(KeyAt(a + i))];
  std::size_t total = 0;
  for (std::size_t b = 0; b < kBuckets; ++b) {
    next[b] = total;
    total += count[b];
    end[b] = total;
  }
  const std::array<std::size_t, kBuckets> begin = next;
  // Each key is moved into its bucket by following the cycle it starts.
  for (std::size_t b = 0; b < kBuckets; ++b) {
    while (next[b] < end[b]) {
      std::uint64_t k = KeyAt(a + next[b]);
      for (std::size_t d = digit(k); d != b; d = digit(k)) {
        const std::uint64_t displaced = KeyAt(a + next[d]);
        SetKey(a + next[d]++, k);
        k = displaced;
      }
      SetKey(a + next[b]++, k);
    }
  }
  if (shift == 0) return;
  for (std::size_t b = 0; b < kBuckets; ++b) {
    if (count[b] > 1) RadixSortKeys(a + begin[b], count[b], shift - 8);
  }
}

}  // namespace

// Sorted by OrderKey with an in-place radix sort: linear passes instead of
// N log N comparisons, and no buffer beyond the result (docs/performance.md,
// "Memory at scale").
std::vector<double> SortedDescending(const double* x, std::size_t n) {
  std::vector<double> sorted(n);
  for (std::size_t i = 0; i < n; ++i) SetKey(&sorted[i], ~OrderKey(x[i]));  // ascending keys
  RadixSortKeys(sorted.data(), n, 56);
  for (double& slot : sorted) {
    const std::uint64_t key = ~KeyAt(&slot);
    const std::uint64_t bits = (key >> 63) != 0 ? key & ~(std::uint64_t{1} << 63) : ~key;
    std::memcpy(&slot, &bits, sizeof bits);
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

bool ClopperPearsonUpperAtMost(long failures, long trials, double confidence, double limit) {
  if (trials <= 0 || failures >= trials) return limit >= 1.0;
  if (!(limit < 1.0)) return true;
  if (!(limit > 0.0)) return false;
  const boost::math::binomial_distribution<double> at_limit(static_cast<double>(trials), limit);
  return boost::math::cdf(at_limit, static_cast<double>(failures)) <= 1.0 - confidence;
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
