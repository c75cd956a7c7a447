// Random numbers for the simulator. Every stochastic model owns one Rng, seeded
// from the scenario seed and a stream id, so that adding a fault or a unit never
// shifts the numbers another model draws (a faulted run and a clean run of the
// same seed differ only where the fault acts). The normal deviate is computed
// here, not by std::normal_distribution, whose algorithm is left to the standard
// library: the same seed gives the same files with any libstdc++/libc++.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace ftimu::sim {

// SplitMix64 finaliser: spreads (seed, stream) so that seed 1 / unit 2 and
// seed 2 / unit 1 are unrelated streams, which seed + index alone would not give.
inline std::uint64_t mix_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Stream ids: one range per kind of model, so that streams never collide.
inline constexpr std::uint64_t kStreamImu = 0x100;      // + unit index (0-based)
inline constexpr std::uint64_t kStreamFlight = 0x200;   // wind gusts, attitude jitter
inline constexpr std::uint64_t kStreamClock = 0x300;    // + unit index: stamp jitter
inline constexpr std::uint64_t kStreamFault = 0x10000;  // + fault index

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) : engine_(seed) {}
  void seed(std::uint64_t s) {
    engine_.seed(s);
    has_spare_ = false;
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Standard normal, Marsaglia polar method (exact, two deviates per accepted pair).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace ftimu::sim
