#include "localization/deskew.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "navgraph/base/se2.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::localization {
namespace {

using base::Compose;
using base::Inverse;
using base::Pose2;

// Base pose after dt of constant speed and yaw rate, from the identity: an arc.
Pose2 Arc(const PlanarMotion& m, double dt) {
  const double yaw = m.yaw_rate * dt;
  if (std::abs(yaw) < 1e-9) return {m.speed * dt, 0.0, yaw};
  const double r = m.speed / m.yaw_rate;
  return {r * std::sin(yaw), r * (1.0 - std::cos(yaw)), yaw};
}

}  // namespace

std::string Validate(const DeskewConfig& config) {
  std::ostringstream errors;
  if (!(config.track_width > 0.0))
    base::AddViolation(errors, "track_width", config.track_width, "track_width > 0");
  for (const auto& [name, v] : {std::pair{"mount_x", config.mount_x},
                                {"mount_y", config.mount_y},
                                {"mount_yaw", config.mount_yaw}}) {
    if (!std::isfinite(v)) base::AddViolation(errors, name, v, "finite");
  }
  return errors.str();
}

PlanarMotion MotionFromWheels(double left_speed, double right_speed, double track_width) {
  return {0.5 * (left_speed + right_speed), (right_speed - left_speed) / track_width};
}

DeskewResult Deskew(const DeskewConfig& config, const PlanarMotion& motion,
                    std::span<msgs::Point> points) {
  DeskewResult result;
  result.points = points.size();
  if (points.empty()) return result;
  double t_ref = 0.0;
  if (config.reference == DeskewConfig::Reference::kEnd) {
    for (const auto& p : points) {
      if (std::isfinite(p.time)) t_ref = std::max(t_ref, static_cast<double>(p.time));
    }
  }
  result.reference_time = t_ref;
  const Pose2 mount{config.mount_x, config.mount_y, config.mount_yaw};
  const Pose2 mount_inv = Inverse(mount);
  // One transform per firing group: the HDL-32E's lasers fire 1.152 µs apart, so points
  // within kTimeQuantum of the time the transform was made for reuse it (at 2 m/s and
  // 1 rad/s the error is below 20 µm) instead of a cos, a sin and two compositions each.
  constexpr float kTimeQuantum = 1e-5f;  // [s]
  float last_time = std::nanf("");
  double max_sq = 0.0;
  Pose2 t;  // sensor at the point's time, seen from the sensor at t_ref
  double c = 1.0, s = 0.0;
  for (auto& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || !std::isfinite(p.time))
      continue;
    if (!(std::abs(p.time - last_time) <= kTimeQuantum)) {
      last_time = p.time;
      t = Compose(Compose(mount_inv, Arc(motion, p.time - t_ref)), mount);
      c = std::cos(t.theta);
      s = std::sin(t.theta);
    }
    const double x = t.x + c * p.x - s * p.y;
    const double y = t.y + s * p.x + c * p.y;
    max_sq = std::max(max_sq, (x - p.x) * (x - p.x) + (y - p.y) * (y - p.y));
    p.x = static_cast<float>(x);
    p.y = static_cast<float>(y);
    p.time = static_cast<float>(p.time - t_ref);
  }
  result.max_correction = std::sqrt(max_sq);
  return result;
}

}  // namespace navgraph::localization
