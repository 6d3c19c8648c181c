#include "localization/dead_reckoning.hpp"

#include <cmath>
#include <numbers>

#include "navgraph/base/angle.hpp"

namespace navgraph::localization {
Pose2 Propagate(const Pose2& pose, double v_left, double v_right, double track_width, double dt,
                std::optional<double> yaw_rate) {
  const double v = 0.5 * (v_left + v_right);
  const double w = yaw_rate ? *yaw_rate : (v_right - v_left) / track_width;
  const double dtheta = w * dt;
  Pose2 next;
  if (std::abs(dtheta) < 1e-9) {
    // Straight (the arc formula's limit): along the mean heading.
    const double heading = pose.theta + 0.5 * dtheta;
    next.x = pose.x + v * dt * std::cos(heading);
    next.y = pose.y + v * dt * std::sin(heading);
  } else {
    const double r = v / w;  // signed turning radius
    next.x = pose.x + r * (std::sin(pose.theta + dtheta) - std::sin(pose.theta));
    next.y = pose.y - r * (std::cos(pose.theta + dtheta) - std::cos(pose.theta));
  }
  next.theta = base::WrapAngle(pose.theta + dtheta);
  return next;
}

bool DeadReckoner::Add(int64_t stamp_ns, double v_left, double v_right,
                       std::optional<double> yaw_rate) {
  if (!last_stamp_ns_) {
    last_stamp_ns_ = stamp_ns;
    return true;
  }
  if (stamp_ns <= *last_stamp_ns_) return false;
  const double dt = static_cast<double>(stamp_ns - *last_stamp_ns_) * 1e-9;
  pose_ = Propagate(pose_, v_left, v_right, track_width_, dt, yaw_rate);
  distance_ += std::abs(0.5 * (v_left + v_right)) * dt;
  last_stamp_ns_ = stamp_ns;
  return true;
}

}  // namespace navgraph::localization
