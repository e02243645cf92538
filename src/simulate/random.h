// lyapcert — seeded random streams for the simulator: one std::mt19937_64
// per stream, seeded from (seed, stream id) (support/random.h).
#pragma once

#include <cstdint>
#include <random>

#include "support/random.h"

namespace lyapcert::internal {

enum class Stream : std::uint64_t {
  kSensorNoise = 1,
  kDisturbance = 2,
  kJitter = 3,
  kSampleInterval = 4,  ///< the intervals of sparse sampling
};

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, Stream stream)
      : engine_(SubSeed(seed, static_cast<std::uint64_t>(stream))) {}

  /// Uniform on [0, 1), 53 random bits.
  double Uniform() { return static_cast<double>(Bits53(engine_)) * kUnit53; }

  /// Standard normal by Box–Muller; the second variate of a pair is kept.
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1]: log stays finite
    const double u2 = Uniform();
    const auto [first, second] = BoxMuller(u1, u2);
    spare_ = second;
    has_spare_ = true;
    return first;
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace lyapcert::internal
