#pragma once

// Portable random numbers for the crowd: uniform and normal variates computed from the raw
// std::mt19937_64 output (the standard library's distributions differ between
// implementations), so a seed gives the same crowd on every platform.

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "sim/world/random.hpp"

namespace navgraph::sim::crowd_internal {

// Decorrelated per-actor seeds from one config seed.
using sim::SplitMix64;

// In [0, 1), 53 random bits.
inline double Uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}
inline double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * Uniform01(rng);
}
inline bool Chance(std::mt19937_64& rng, double p) { return Uniform01(rng) < p; }
// In [0, n); n > 0.
inline size_t Index(std::mt19937_64& rng, size_t n) {
  return static_cast<size_t>(Uniform01(rng) * static_cast<double>(n)) % n;
}
// Box–Muller, one variate per call.
inline double Normal(std::mt19937_64& rng, double mean, double sigma) {
  const double u1 = 1.0 - Uniform01(rng);  // (0, 1]
  const double u2 = Uniform01(rng);
  return mean + sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace navgraph::sim::crowd_internal
