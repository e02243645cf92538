// lyapcert — internal: the seeded random streams' building blocks, one
// implementation for the simulator (simulate/random.h) and the network's
// initialisation (learn/neural/mlp.cpp).
//
// Sub-seeds come from (seed, stream id) through the SplitMix64 finaliser, so
// that switching one stream on or off leaves the draws of the others
// unchanged. Uniform and normal variates are computed here rather than with
// <random>'s distributions, whose algorithms are implementation-defined: the
// checked-in fixtures and a seed's certificate then come out the same with
// any standard library (mt19937_64's output is fixed by the standard).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <utility>

namespace lyapcert::internal {

/// SplitMix64 finaliser of seed and stream id (Steele, Lea, Flood 2014).
[[nodiscard]] inline std::uint64_t SubSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// The top 53 bits of one draw, as an integer in [0, 2⁵³).
[[nodiscard]] inline std::uint64_t Bits53(std::mt19937_64& engine) { return engine() >> 11; }

/// 2⁻⁵³: Bits53 · kUnit53 is uniform on [0, 1).
inline constexpr double kUnit53 = 0x1.0p-53;

/// Box–Muller (1958): two independent standard normals from u1 ∈ (0, 1] and
/// u2 ∈ [0, 1), as (r·cos θ, r·sin θ) with r = √(−2 ln u1), θ = 2π·u2.
[[nodiscard]] inline std::pair<double, double> BoxMuller(double u1, double u2) {
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * std::numbers::pi * u2;
  return {radius * std::cos(angle), radius * std::sin(angle)};
}

}  // namespace lyapcert::internal
