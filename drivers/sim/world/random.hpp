#pragma once

// The simulator's portable random draws: uniform doubles from the raw 64-bit output of
// std::mt19937_64 (whose sequence the standard fixes), so that a seed gives the same world
// with every standard library. Internal to drivers/sim/world.

#include <algorithm>
#include <cstdint>
#include <random>

namespace navgraph::sim {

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

 private:
  std::mt19937_64 engine_;
};

}  // namespace navgraph::sim
