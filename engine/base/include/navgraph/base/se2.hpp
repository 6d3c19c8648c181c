#pragma once

// Poses in the plane, SE(2): the dead reckoning's, the deskew's and the 2D pose graph's.
// (SE(3) poses are Eigen::Isometry3d; navgraph/msgs/eigen.hpp converts the messages'.)

#include <cmath>

namespace navgraph::base {

// A position [m] and a heading [rad], counter-clockwise from x.
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

// a * b: the pose b, given in a's frame, in the frame a is given in. The heading is not
// wrapped.
inline Pose2 Compose(const Pose2& a, const Pose2& b) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, a.theta + b.theta};
}

// a⁻¹, so that Compose(Inverse(a), a) is the identity.
inline Pose2 Inverse(const Pose2& a) {
  const double c = std::cos(a.theta), s = std::sin(a.theta);
  return {-(c * a.x + s * a.y), s * a.x - c * a.y, -a.theta};
}

}  // namespace navgraph::base
