// lyapcert — seeded random streams for the simulator.
//
// One std::mt19937_64 per stream, each seeded from (seed, stream id) through
// the SplitMix64 finaliser, so switching one stream on or off (say sensor
// noise) leaves the draws of the others unchanged. Uniform and normal
// variates are computed here rather than with <random>'s distributions,
// whose algorithms are implementation-defined: the checked-in fixtures then
// come out the same with any standard library (mt19937_64's output is fixed
// by the standard).
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace lyapcert::internal {

enum class Stream : std::uint64_t {
  kSensorNoise = 1,
  kDisturbance = 2,
  kJitter = 3,
  kSampleInterval = 4,  ///< the intervals of sparse sampling
};

/// SplitMix64 finaliser of seed and stream id (Steele, Lea, Flood 2014).
inline std::uint64_t SubSeed(std::uint64_t seed, Stream stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(stream) + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, Stream stream) : engine_(SubSeed(seed, stream)) {}

  /// Uniform on [0, 1), 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Standard normal by Box–Muller; the second variate of a pair is kept.
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1]: log stays finite
    const double u2 = Uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * std::numbers::pi * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace lyapcert::internal
