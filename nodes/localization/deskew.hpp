#pragma once

// Motion compensation ("deskew") of one LIDAR revolution. The HDL-32E takes 0.1 s for a
// revolution while the robot moves: each firing sees the world from a different pose,
// so a straight wall comes out bent and a pole doubled at the seam. Given the robot's
// planar motion over the revolution — speed from the wheel encoders and yaw rate from
// the gyro (or the wheels), as in the paper's dead reckoning (Sec. 3.1) — every point
// is moved into the sensor frame at one reference time.
//
// The motion is taken as constant over the revolution (a constant twist: an arc of a
// circle), which is exact for the kinematic model at constant speed and curvature and
// within millimetres for the speed changes of a 0.1 s revolution of a slow robot.

#include <cstddef>
#include <span>
#include <string>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::localization {

struct DeskewConfig {
  // The time the points are expressed at: the first firing (the cloud's stamp, whose
  // point times are offsets from it) or the last one (the stamp moves there and point
  // times become offsets <= 0).
  enum class Reference { kStart, kEnd };
  Reference reference = Reference::kStart;
  // Distance between the wheels [m]: the yaw rate from wheel speeds when there is no
  // gyro, (right - left) / track_width.
  double track_width = 0.5;
  // Sensor pose in the robot (base) frame: x forward, y left [m], yaw [rad]. The
  // robot turns about its base origin, so a sensor ahead of the axle also moves sideways.
  double mount_x = 0.0;
  double mount_y = 0.0;
  double mount_yaw = 0.0;
};

// Returns "" when usable, else one line per violated constraint.
std::string Validate(const DeskewConfig& config);

// The robot's planar motion during a revolution, in its base frame.
struct PlanarMotion {
  double speed = 0.0;     // forward [m/s]
  double yaw_rate = 0.0;  // [rad/s], counter-clockwise
};

// Planar motion from wheel speeds, with an optional gyro yaw rate that wins over the
// wheels' (wheels slip in turns; the gyro does not).
PlanarMotion MotionFromWheels(double left_speed, double right_speed, double track_width);

struct DeskewResult {
  double reference_time = 0.0;  // [s] offset of the reference from the input stamp
  std::size_t points = 0;
  double max_correction = 0.0;  // largest point displacement [m]
};

// Moves every point (x, y, z, time) in place into the sensor frame at the reference
// time. Point times are offsets [s] from the cloud's stamp; `reference` kEnd uses the
// largest one. Non-finite points are left as they are.
DeskewResult Deskew(const DeskewConfig& config, const PlanarMotion& motion,
                    std::span<msgs::Point> points);

}  // namespace navgraph::localization
