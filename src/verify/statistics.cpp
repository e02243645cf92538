#include "verify/statistics.h"

#include <algorithm>
#include <cmath>

namespace lyapcert {

double Quantile(std::vector<double>& values, double p) {
  if (values.empty()) return 0.0;
  const double pos = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(lo), values.end());
  const double a = values[lo];
  if (lo + 1 >= values.size()) return a;
  const double b = *std::min_element(values.begin() + static_cast<std::ptrdiff_t>(lo) + 1, values.end());
  return a + (pos - static_cast<double>(lo)) * (b - a);
}

namespace {

// P(X ≤ k) for X ~ Binomial(n, p), summed in log space.
double BinomialCdf(long k, long n, double p) {
  if (p <= 0) return 1.0;
  if (p >= 1) return k >= n ? 1.0 : 0.0;
  const double lp = std::log(p);
  const double lq = std::log1p(-p);
  const double lgn = std::lgamma(static_cast<double>(n) + 1);
  double sum = 0;
  for (long i = 0; i <= k; ++i) {
    const double lt = lgn - std::lgamma(static_cast<double>(i) + 1) -
                      std::lgamma(static_cast<double>(n - i) + 1) + static_cast<double>(i) * lp +
                      static_cast<double>(n - i) * lq;
    sum += std::exp(lt);
  }
  return std::min(1.0, sum);
}

}  // namespace

double ClopperPearsonUpper(long failures, long trials, double confidence) {
  if (trials <= 0) return 1.0;
  if (failures >= trials) return 1.0;
  const double alpha = 1.0 - confidence;
  // Upper bound p_u solves P(X ≤ k; n, p_u) = α; the CDF falls in p.
  double lo = static_cast<double>(failures) / static_cast<double>(trials);
  double hi = 1.0;
  for (int it = 0; it < 100 && hi - lo > 1e-12; ++it) {
    const double mid = 0.5 * (lo + hi);
    (BinomialCdf(failures, trials, mid) > alpha ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace lyapcert
