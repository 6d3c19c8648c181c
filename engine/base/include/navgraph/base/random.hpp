#pragma once

// Portable seeded random numbers: a seed gives the same numbers with every standard
// library. Uniform doubles come from the raw 64-bit output of std::mt19937_64 (whose
// sequence the standard fixes) and normals by Box–Muller on them, never from <random>'s
// distributions, whose algorithms the standard leaves to each library. The simulator's
// worlds, crowds and sensor noise and the SVM's subsamples and folds are drawn here.
//
// The draws are part of every seeded output: changing one changes every simulated world,
// crowd and sensor stream. Two normal generators are kept for that reason (Rng::Normal
// keeps the second value of each Box–Muller pair; Normal(engine, ...) draws one per call).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

namespace navgraph::base {

// SplitMix64 (Steele, Lea, Flood, "Fast splittable pseudorandom number generators", OOPSLA
// 2014): a stateless 64-bit mix, for seeds and noise that are a function of an index (per
// actor, per building, per LIDAR firing).
inline uint64_t SplitMix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// The SplitMix64 generator: the mix of a state advanced by the golden gamma each draw.
class SplitMix64Sequence {
 public:
  explicit SplitMix64Sequence(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    const uint64_t z = SplitMix64(state_);
    state_ += 0x9e3779b97f4a7c15ull;
    return z;
  }
  // Uniform in [0, n) up to a bias of n / 2^64; n > 0.
  std::size_t Below(std::size_t n) { return static_cast<std::size_t>(Next() % n); }

 private:
  uint64_t state_;
};

// Fisher–Yates.
template <typename T>
void Shuffle(std::vector<T>& values, SplitMix64Sequence& random) {
  for (std::size_t i = values.size(); i > 1; --i) std::swap(values[i - 1], values[random.Below(i)]);
}

// In [0, 1), 53 random bits.
inline double Uniform01(std::mt19937_64& engine) {
  return static_cast<double>(engine() >> 11) * 0x1.0p-53;
}
// In [lo, hi).
inline double Uniform(std::mt19937_64& engine, double lo, double hi) {
  return lo + (hi - lo) * Uniform01(engine);
}
inline bool Chance(std::mt19937_64& engine, double p) { return Uniform01(engine) < p; }
// In [0, n); n > 0.
inline std::size_t Index(std::mt19937_64& engine, std::size_t n) {
  return static_cast<std::size_t>(Uniform01(engine) * static_cast<double>(n)) % n;
}
// Box–Muller, one variate per call.
inline double Normal(std::mt19937_64& engine, double mean, double sigma) {
  const double u1 = 1.0 - Uniform01(engine);  // (0, 1]
  const double u2 = Uniform01(engine);
  return mean + sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

// A seeded stream of draws that keeps the spare normal of each Box–Muller pair.
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1), 53 bits.
  double Uniform() { return Uniform01(engine_); }
  // Uniform in [a, b).
  double Uniform(double a, double b) { return base::Uniform(engine_, a, b); }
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
    spare_ = r * std::sin(2.0 * std::numbers::pi * v);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * v);
  }
  double Normal(double mean, double sigma) { return mean + sigma * Normal(); }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace navgraph::base
