#pragma once

// Angles of a ground robot's heading.

#include <cmath>
#include <numbers>

namespace navgraph::base {

// The angle wrapped to (-pi, pi]: std::remainder to [-pi, pi], then -pi to pi, so that a
// heading has one representation.
inline double WrapAngle(double angle) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  const double a = std::remainder(angle, kTwoPi);
  return a <= -std::numbers::pi ? a + kTwoPi : a;
}

}  // namespace navgraph::base
