// lyapcert benchmarks — a fast generator of large positions logs for the
// memory-at-scale figures (docs/performance.md, "Memory at scale"): a stable
// damped second-order tracking loop per axis, x'' = ω²(r − x) − 2ζω ẋ, at
// 100 Hz, its reference a sequence of smoothed steps (quintic blends of
// 0.5 s between random levels held 2–6 s), white measurement noise on x.
// Linear in the rows (the library's Simulate is not), deterministic.
//
//   make_tracking_log ROWS AXES OUT.csv   (columns time,x_ref,x[,y_ref,y...])
#include <array>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace {

constexpr double kRate = 100.0;        // samples per second
constexpr int kSubsteps = 4;           // RK4 steps per sample
constexpr double kBlendSeconds = 0.5;  // duration of one smoothed step
constexpr double kNoise = 1e-3;        // measurement noise on x
constexpr std::uint64_t kSeed = 20261218;

// The reference of one axis: levels held 2–6 s, joined by quintic blends
// s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (zero rate and acceleration at both ends).
class Reference {
 public:
  explicit Reference(std::uint64_t seed) : rng_(seed) { Next(0); }

  // r, ṙ, r̈ at time t (t never decreases between calls).
  std::array<double, 3> At(double t) {
    while (t >= end_) Next(end_);
    const double tau = (t - start_) / kBlendSeconds;
    if (tau >= 1) return {to_, 0, 0};
    const double d = to_ - from_;
    const double s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
    const double ds = 30 * tau * tau * (1 - tau) * (1 - tau) / kBlendSeconds;
    const double dds = 60 * tau * (1 - tau) * (1 - 2 * tau) / (kBlendSeconds * kBlendSeconds);
    return {from_ + d * s, d * ds, d * dds};
  }

 private:
  void Next(double start) {
    from_ = to_;
    to_ = std::uniform_real_distribution<double>(-1, 1)(rng_);
    start_ = start;
    end_ = start + kBlendSeconds + std::uniform_real_distribution<double>(2, 6)(rng_);
  }

  std::mt19937_64 rng_;
  double from_ = 0, to_ = 0, start_ = 0, end_ = 0;
};

struct Axis {
  double omega, zeta;
  Reference reference;
  double x = 0, v = 0;  // position and rate

  // One RK4 step of x'' = ω²(r − x) − 2ζω ẋ over [t, t + h].
  void Step(double t, double h) {
    auto accel = [&](double tt, double xx, double vv) {
      return omega * omega * (reference.At(tt)[0] - xx) - 2 * zeta * omega * vv;
    };
    const double k1x = v, k1v = accel(t, x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = accel(t + 0.5 * h, x + 0.5 * h * k1x, k2x);
    const double k3x = v + 0.5 * h * k2v, k3v = accel(t + 0.5 * h, x + 0.5 * h * k2x, k3x);
    const double k4x = v + h * k3v, k4v = accel(t + h, x + h * k3x, k4x);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
};

void Append(std::string* line, double value, bool shortest) {
  char buffer[64];
  const auto result = shortest ? std::to_chars(buffer, buffer + sizeof buffer, value)
                               : std::to_chars(buffer, buffer + sizeof buffer, value,
                                               std::chars_format::general, 9);
  line->append(buffer, result.ptr);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s ROWS AXES OUT.csv\n", argv[0]);
    return 2;
  }
  const long rows = std::atol(argv[1]);
  const int axes = std::atoi(argv[2]);
  if (rows < 1 || axes < 1 || axes > 6) {
    std::fprintf(stderr, "ROWS must be >= 1 and AXES in [1, 6]\n");
    return 2;
  }
  std::FILE* out = std::fopen(argv[3], "wb");
  if (out == nullptr) {
    std::perror(argv[3]);
    return 2;
  }
  const char* names[] = {"x", "y", "z", "u", "v", "w"};
  std::vector<Axis> loop;
  std::string header = "time";
  for (int k = 0; k < axes; ++k) {
    // ω from 0.8 Hz up, ζ from 0.4 up: every axis stable, lightly to well damped.
    loop.push_back({2 * 3.141592653589793 * (0.8 + 0.4 * k), 0.4 + 0.1 * k,
                    Reference(kSeed + 1 + static_cast<std::uint64_t>(k))});
    header += std::string(",") + names[k] + "_ref," + names[k];
  }
  std::fputs((header + "\n").c_str(), out);
  std::mt19937_64 noise_rng(kSeed);
  std::normal_distribution<double> noise(0, kNoise);
  const double h = 1 / (kRate * kSubsteps);
  std::string line;
  for (long i = 0; i < rows; ++i) {
    const double t = static_cast<double>(i) / kRate;
    line.clear();
    Append(&line, t, true);
    for (Axis& a : loop) {
      line += ',';
      Append(&line, a.reference.At(t)[0], false);
      line += ',';
      Append(&line, a.x + noise(noise_rng), false);
    }
    line += '\n';
    std::fwrite(line.data(), 1, line.size(), out);
    for (Axis& a : loop) {
      for (int s = 0; s < kSubsteps; ++s) a.Step(t + s * h, h);
    }
  }
  return std::fclose(out) == 0 ? 0 : 1;
}
