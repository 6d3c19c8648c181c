#pragma once

// msgs::Pose <-> Eigen::Isometry3d, for the nodes that do geometry on poses. Header-only;
// the includer links Eigen (the message headers themselves do not need it).

#include <Eigen/Geometry>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::msgs {

// The quaternion is normalised on the way in: a pose that went through a text format or a
// float carries a norm a little off 1.
inline Eigen::Isometry3d ToIsometry(const Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position[0], p.position[1], p.position[2]);
  t.linear() =
      Eigen::Quaterniond(p.orientation[0], p.orientation[1], p.orientation[2], p.orientation[3])
          .normalized()
          .toRotationMatrix();
  return t;
}

inline Pose ToPose(const Eigen::Isometry3d& t) {
  Pose p;
  const Eigen::Quaterniond q(t.rotation());
  p.position = {t.translation().x(), t.translation().y(), t.translation().z()};
  p.orientation = {q.w(), q.x(), q.y(), q.z()};
  return p;
}

}  // namespace navgraph::msgs
