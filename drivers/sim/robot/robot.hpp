#pragma once

// The robot: a kinematic model with the paper's state (x, y, θ, curvature κ, speed v)
// and limits (Sec. 3, trajectory generation: acceleration, curvature, curvature rate),
// driven by a route follower or by a planner's (v, κ) commands (command.hpp).
// docs/simulator.md, "Robot".

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace navgraph::sim {

// The paper's kinematic state (Sec. 3, trajectory generation): pose, curvature and speed.
struct RobotState {
  double t = 0.0;          // [s] since the start of the simulation
  double x = 0.0;          // [m]
  double y = 0.0;          // [m]
  double theta = 0.0;      // [rad], counter-clockwise from +x (east), wrapped to (-π, π]
  double curvature = 0.0;  // [1/m], positive turns left
  double speed = 0.0;      // [m/s], forward (≥ 0)
  double distance = 0.0;   // [m] travelled
};

struct RobotLimits {
  double max_speed = 1.5;           // [m/s] (INFANT's walking pace)
  double max_acceleration = 0.5;    // [m/s^2]
  double max_deceleration = 1.0;    // [m/s^2], a positive number
  double max_curvature = 1.0;       // [1/m] (turning radius 1 m)
  double max_curvature_rate = 1.0;  // [1/(m s)]: |dκ/dt|
};

// "" when valid, else the field, its value and the violated constraint, e.g.
// "max_speed = -1. Violated constraint: max_speed > 0".
std::string Validate(const RobotLimits& limits);

struct Command {
  double speed = 0.0;      // [m/s]
  double curvature = 0.0;  // [1/m]
};

// Integrates the paper's kinematic model (Sec. 3, trajectory generation) exactly. Each
// Step first limits the command: the speed to [0, max_speed], its change to
// max_acceleration·dt (up) or max_deceleration·dt (down); the curvature to
// ±max_curvature and its change to max_curvature_rate·dt. Over the step the curvature is
// held and the speed ramps linearly from the old to the new value, so the robot runs
// along an exact circular arc (or straight segment) of length s = (v0 + v1)/2·dt:
//   θ' = θ + κ s,  x' = x + (sin θ' − sin θ)/κ,  y' = y − (cos θ' − cos θ)/κ
// (x' = x + s cos θ, y' = y + s sin θ as κ → 0). Exact whatever the step, so a drive at
// constant curvature closes its circle. Thread-compatible.
class KinematicRobot {
 public:
  // Throws std::invalid_argument with Validate's message for invalid limits.
  KinematicRobot(const RobotLimits& limits, const RobotState& initial);
  // dt > 0 [s]; a non-finite dt or command throws std::invalid_argument (a programmer
  // bug: ParseCommand never yields one).
  void Step(double dt, const Command& command);
  const RobotState& state() const { return state_; }
  const RobotLimits& limits() const { return limits_; }

 private:
  RobotLimits limits_;
  RobotState state_;
};

struct FollowerConfig {
  double cruise_speed = 1.2;         // [m/s], capped by RobotLimits::max_speed
  double lookahead = 3.0;            // [m] pure-pursuit lookahead, along the route
  double max_lateral_accel = 0.4;    // [m/s^2]: slows in curves, v² κ ≤ this
  double goal_tolerance = 0.5;       // [m]: finished when stopped this close to the end
  double deceleration_share = 0.8;   // (0, 1]: the share of max_deceleration the speed
                                     // profile plans with (a margin for the step lag)
  double profile_resolution = 0.25;  // [m]: the speed profile is sampled this finely
};

// "" when valid, else the field, its value and the violated constraint.
std::string Validate(const FollowerConfig& config);

// Pure pursuit along a polyline route (Coulter 1992), with a speed profile that slows
// into curves and stops at the end.
//
// Route. Consecutive duplicate points are dropped; a route of one point is a goal to
// drive to; an empty route is finished at once. Progress along the route is the
// projection of the robot onto it, searched only ahead of the last projection and no
// further than the distance driven since (plus lookahead), so a route that comes back
// near itself (a loop, a hairpin) is never skipped ahead.
//
// Steering. The carrot is the route point `lookahead` metres of arc past the projection
// (the end point when less remains); κ = 2 y / d² with (x, y) the carrot in the robot's
// frame and d its distance; a carrot behind the robot (x < 0, e.g. past a sharp corner)
// turns at ±max_curvature towards it.
//
// Speed. The route's curvature is estimated at every profile_resolution metres as the
// heading change over a window of one lookahead (what pure pursuit actually drives: a
// polyline corner of angle φ is rounded to κ ≈ φ / lookahead); the profile is
// v ≤ sqrt(max_lateral_accel / κ), limited backwards by braking at
// deceleration_share·max_deceleration and reaching 0 at the end. The command is the
// minimum of the cruise speed, the profile at the projection, the braking speed for the
// straight distance left to the end point, and sqrt(max_lateral_accel / |κ_command|).
// Once the robot is within goal_tolerance of the end (or has passed it) the command is
// a stop, and finished() turns true when it stands still. Thread-compatible.
class RouteFollower {
 public:
  // Throws std::invalid_argument with Validate's message for an invalid config or limits.
  RouteFollower(std::vector<Eigen::Vector2d> route, const FollowerConfig& config,
                const RobotLimits& limits);
  Command Next(const RobotState& state);
  bool finished() const { return finished_; }
  double length() const;                         // [m] of the route
  double progress() const { return progress_; }  // [m] along the route, last Next
  const std::vector<Eigen::Vector2d>& route() const { return route_; }
  // The nearest point of the whole route to `p` and its distance [m] (a cross-track
  // error for tests and scoring).
  double DistanceToRoute(const Eigen::Vector2d& p) const;

 private:
  Eigen::Vector2d PointAt(double s) const;
  double ProfileAt(double s) const;

  std::vector<Eigen::Vector2d> route_;
  std::vector<double> cumulative_;  // arc length at each vertex
  std::vector<double> profile_;     // speed limit every profile_resolution metres
  FollowerConfig config_;
  RobotLimits limits_;
  size_t segment_ = 0;  // the segment of the last projection
  double progress_ = 0.0;
  double last_distance_ = 0.0;  // RobotState::distance at the last Next
  bool started_ = false;
  bool stopping_ = false;
  bool finished_ = false;
};

}  // namespace navgraph::sim
