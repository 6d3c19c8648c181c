#pragma once

// Differential-drive dead reckoning (paper Sec. 3: the pose between map matches comes
// from the wheel encoders, with the gyro for the heading). Plain functions, no engine.
//
// Over an interval dt the robot is taken to move with constant forward speed
// v = (v_left + v_right) / 2 and constant yaw rate w, so it runs along a circular arc:
//   theta' = theta + w dt
//   x' = x + v/w (sin theta' - sin theta),  y' = y - v/w (cos theta' - cos theta)
// and, as w dt -> 0, along a straight line at the mean heading. w is the gyro's yaw
// rate when one is given (wheel slip does not bend it), else the wheels'
// (v_right - v_left) / track_width. Exact for piecewise-constant speeds, so a circle
// closes and a straight line stays straight whatever the step.

#include <cstdint>
#include <optional>

#include "navgraph/base/se2.hpp"

namespace navgraph::localization {

// The dead-reckoned pose; its heading is kept wrapped to (-pi, pi].
using Pose2 = base::Pose2;

// One step; dt >= 0 [s], speeds [m/s], yaw_rate [rad/s], track_width > 0 [m].
Pose2 Propagate(const Pose2& pose, double v_left, double v_right, double track_width, double dt,
                std::optional<double> yaw_rate = std::nullopt);

// Integrates a stream of wheel samples, each carrying the mean speeds over the interval
// that ends at its stamp (as WheelDecoder produces them). Thread-compatible.
class DeadReckoner {
 public:
  explicit DeadReckoner(double track_width, Pose2 start = {})
      : track_width_(track_width), pose_(start) {}
  // The first sample only sets the time origin. A stamp not after the previous one
  // is ignored (returns false).
  bool Add(int64_t stamp_ns, double v_left, double v_right,
           std::optional<double> yaw_rate = std::nullopt);
  const Pose2& pose() const { return pose_; }
  double distance() const { return distance_; }  // path length travelled [m]

 private:
  double track_width_;
  Pose2 pose_;
  std::optional<int64_t> last_stamp_ns_;
  double distance_ = 0;
};

}  // namespace navgraph::localization
