#pragma once

// The robot: a kinematic model with the paper's state (x, y, θ, curvature κ, speed v)
// and limits (Sec. 3: acceleration, curvature, curvature rate), driven by a route
// follower or by a planner's (v, κ) commands. docs/simulator.md, "Robot".

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace navgraph::sim {

struct RobotState {
  double t = 0.0;          // [s] since the start of the simulation
  double x = 0.0;          // [m]
  double y = 0.0;          // [m]
  double theta = 0.0;      // [rad], counter-clockwise from +x (east)
  double curvature = 0.0;  // [1/m]
  double speed = 0.0;      // [m/s]
  double distance = 0.0;   // [m] travelled
};

struct RobotLimits {
  double max_speed = 1.5;           // [m/s] (INFANT's walking pace)
  double max_acceleration = 0.5;    // [m/s^2]
  double max_deceleration = 1.0;    // [m/s^2]
  double max_curvature = 1.0;       // [1/m] (turning radius 1 m)
  double max_curvature_rate = 1.0;  // [1/(m s)]
};

std::string Validate(const RobotLimits& limits);

struct Command {
  double speed = 0.0;      // [m/s]
  double curvature = 0.0;  // [1/m]
};

// Integrates the exact arc of (v, κ) over each step, with the commands clamped to the
// limits (speed by the acceleration limits, curvature by its rate limit).
class KinematicRobot {
 public:
  KinematicRobot(const RobotLimits& limits, const RobotState& initial);
  void Step(double dt, const Command& command);
  const RobotState& state() const { return state_; }

 private:
  RobotLimits limits_;
  RobotState state_;
};

struct FollowerConfig {
  double cruise_speed = 1.2;       // [m/s]
  double lookahead = 3.0;          // [m] pure-pursuit lookahead
  double max_lateral_accel = 0.4;  // [m/s^2]: slows in curves, v² κ ≤ this
  double goal_tolerance = 0.5;     // [m]
};

// Pure pursuit along a polyline route, with a speed profile that slows into curves and
// stops at the end.
class RouteFollower {
 public:
  RouteFollower(std::vector<Eigen::Vector2d> route, const FollowerConfig& config,
                const RobotLimits& limits);
  Command Next(const RobotState& state);
  bool finished() const { return finished_; }
  double length() const;  // [m] of the route

 private:
  std::vector<Eigen::Vector2d> route_;
  std::vector<double> cumulative_;  // arc length at each vertex
  FollowerConfig config_;
  RobotLimits limits_;
  size_t segment_ = 0;  // the segment of the last projection
  bool finished_ = false;
};

}  // namespace navgraph::sim
