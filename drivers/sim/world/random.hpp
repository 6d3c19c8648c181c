#pragma once

// The simulator's portable random draws: uniform doubles from the raw 64-bit output of
// std::mt19937_64 (whose sequence the standard fixes) and normals by Box–Muller on them
// (std::normal_distribution differs between standard libraries), so that a seed gives the
// same world, crowd and sensor noise with every standard library. Shared by every part
// of drivers/sim.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>

namespace navgraph::sim {

// SplitMix64 (Steele, Lea, Flood 2014): a stateless 64-bit mix, for seeds and noise that
// are a function of an index (per actor, per building, per LIDAR firing).
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1), 53 bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Uniform in [a, b).
  double Uniform(double a, double b) { return a + (b - a) * Uniform(); }
  // Uniform integer in [a, b].
  int Int(int a, int b) {
    return std::min(b, a + static_cast<int>(Uniform() * static_cast<double>(b - a + 1)));
  }
  bool Chance(double p) { return Uniform() < p; }
  // Standard normal (Box–Muller; the second value of each pair is kept for the next call).
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = Uniform();
    while (u <= 0.0) u = Uniform();
    const double v = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u));
    spare_ = r * std::sin(2.0 * M_PI * v);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * v);
  }
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace navgraph::sim
