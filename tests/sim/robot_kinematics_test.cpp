// The robot's kinematic model (limits, exact arcs) and the pure-pursuit route follower.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "navgraph/base/angle.hpp"
#include "sim/robot/robot.hpp"

namespace navgraph::sim {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(RobotLimits, DefaultsAreValidAndBadOnesAreNamed) {
  EXPECT_EQ(Validate(RobotLimits{}), "");
  EXPECT_EQ(Validate(FollowerConfig{}), "");
  RobotLimits bad;
  bad.max_speed = -1;
  EXPECT_EQ(Validate(bad), "max_speed = -1. Violated constraint: 0 < max_speed < inf");
  bad = RobotLimits{};
  bad.max_curvature_rate = 0;
  EXPECT_NE(Validate(bad).find("max_curvature_rate = 0"), std::string::npos);
  EXPECT_THROW(KinematicRobot(bad, RobotState{}), std::invalid_argument);
  FollowerConfig follower;
  follower.deceleration_share = 1.5;
  EXPECT_NE(Validate(follower).find("deceleration_share"), std::string::npos);
  KinematicRobot robot(RobotLimits{}, RobotState{});
  EXPECT_THROW(robot.Step(0.0, Command{1, 0}), std::invalid_argument);
  EXPECT_THROW(robot.Step(0.1, Command{NAN, 0}), std::invalid_argument);
}

TEST(KinematicRobot, RespectsEveryLimitOnStepCommands) {
  const RobotLimits limits;
  KinematicRobot robot(limits, RobotState{});
  const double dt = 0.02;
  // Far beyond every limit, then a hard stop with the opposite curvature.
  const std::vector<Command> commands = {{10.0, 5.0}, {0.0, -5.0}, {-3.0, 0.0}};
  bool reached_speed = false;
  bool reached_curvature = false;
  for (const Command& command : commands) {
    for (int i = 0; i < 400; ++i) {
      const RobotState before = robot.state();
      robot.Step(dt, command);
      const RobotState& after = robot.state();
      const double eps = 1e-12;
      EXPECT_LE(after.speed, limits.max_speed + eps);
      EXPECT_GE(after.speed, 0.0);
      EXPECT_LE(after.speed - before.speed, limits.max_acceleration * dt + eps);
      EXPECT_LE(before.speed - after.speed, limits.max_deceleration * dt + eps);
      EXPECT_LE(std::abs(after.curvature), limits.max_curvature + eps);
      EXPECT_LE(std::abs(after.curvature - before.curvature), limits.max_curvature_rate * dt + eps);
      // The step runs along an arc: its chord is no longer than its length.
      const double s = after.distance - before.distance;
      EXPECT_NEAR(s, 0.5 * (before.speed + after.speed) * dt, 1e-12);
      EXPECT_LE(std::hypot(after.x - before.x, after.y - before.y), s + 1e-12);
      EXPECT_NEAR(after.t - before.t, dt, 1e-12);
      reached_speed |= after.speed == limits.max_speed;
      reached_curvature |= after.curvature == limits.max_curvature;
    }
  }
  EXPECT_TRUE(reached_speed);
  EXPECT_TRUE(reached_curvature);
  EXPECT_EQ(robot.state().speed, 0.0);  // the reverse command stops it, never reverses
  EXPECT_EQ(robot.state().curvature, 0.0);
}

TEST(KinematicRobot, ConstantCurvatureClosesTheCircle) {
  const double kappa = 0.5;  // radius 2 m, around (1, 3) from (1, 1) heading east
  RobotState start;
  start.x = 1.0;
  start.y = 1.0;
  start.curvature = kappa;
  start.speed = 1.0;
  for (const int steps : {7, 37, 1000}) {
    KinematicRobot robot(RobotLimits{}, start);
    const double dt = 2.0 * kPi / kappa / steps;
    for (int i = 0; i < steps; ++i) {
      robot.Step(dt, Command{1.0, kappa});
      EXPECT_NEAR(std::hypot(robot.state().x - 1.0, robot.state().y - 3.0), 2.0, 1e-9);
    }
    EXPECT_NEAR(robot.state().x, 1.0, 1e-9) << steps;
    EXPECT_NEAR(robot.state().y, 1.0, 1e-9) << steps;
    EXPECT_NEAR(base::WrapAngle(robot.state().theta), 0.0, 1e-9) << steps;
    EXPECT_NEAR(robot.state().distance, 4.0 * kPi, 1e-9);
  }
  // A straight line stays straight, whatever the step.
  KinematicRobot line(RobotLimits{}, RobotState{});
  for (int i = 0; i < 100; ++i) line.Step(0.1 + 0.01 * (i % 7), Command{1.0, 0.0});
  EXPECT_EQ(line.state().y, 0.0);
  EXPECT_NEAR(line.state().x, line.state().distance, 1e-12);
}

struct Drive {
  double max_cross_track = 0;
  double max_lateral_accel = 0;
  bool finished = false;
  RobotState end;
};

Drive Follow(const std::vector<Eigen::Vector2d>& route, const FollowerConfig& config,
             const RobotState& start, double max_time = 600.0) {
  const RobotLimits limits;
  KinematicRobot robot(limits, start);
  RouteFollower follower(route, config, limits);
  Drive out;
  const double dt = 0.05;
  for (double t = 0; t < max_time && !follower.finished(); t += dt) {
    robot.Step(dt, follower.Next(robot.state()));
    const RobotState& s = robot.state();
    out.max_cross_track =
        std::max(out.max_cross_track, follower.DistanceToRoute(Eigen::Vector2d(s.x, s.y)));
    out.max_lateral_accel =
        std::max(out.max_lateral_accel, s.speed * s.speed * std::abs(s.curvature));
  }
  out.finished = follower.finished();
  out.end = robot.state();
  return out;
}

// A closed square of side 20 m with corners rounded to radius 4 m, counter-clockwise from
// the middle of its bottom side back to it, sampled every 0.5 m.
std::vector<Eigen::Vector2d> RoundedSquare() {
  const double half = 10.0;
  const double r = 4.0;
  std::vector<Eigen::Vector2d> route;
  const Eigen::Vector2d centers[4] = {
      {half - r, -half + r}, {half - r, half - r}, {-half + r, half - r}, {-half + r, -half + r}};
  route.emplace_back(0.0, -half);
  for (int c = 0; c < 4; ++c) {
    const double a0 = -kPi / 2 + c * kPi / 2;
    for (int k = 0; k <= 12; ++k) {
      const double a = a0 + (kPi / 2) * k / 12.0;
      route.push_back(centers[c] + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
  }
  route.emplace_back(0.0, -half);
  return route;
}

TEST(RouteFollower, TracksARoundedSquareAndStopsAtItsEnd) {
  const std::vector<Eigen::Vector2d> route = RoundedSquare();
  RobotState start;
  start.y = -10.0;
  const FollowerConfig config;
  const Drive d = Follow(route, config, start);
  ASSERT_TRUE(d.finished);
  EXPECT_LT(d.max_cross_track, 0.35);  // 0.24 m measured: the lookahead cuts the 4 m corners
  // It went all the way round (the start is the end: not finished at once) and stopped.
  RouteFollower probe(route, config, RobotLimits{});
  EXPECT_GT(d.end.distance, probe.length() - 1.0);
  EXPECT_LT(std::hypot(d.end.x, d.end.y + 10.0), config.goal_tolerance);
  EXPECT_EQ(d.end.speed, 0.0);
  // The speed profile keeps v² κ near the limit (the curvature rate adds a little).
  EXPECT_LT(d.max_lateral_accel, 1.25 * config.max_lateral_accel);
}

TEST(RouteFollower, TracksAnLRouteWithASharpCorner) {
  const std::vector<Eigen::Vector2d> route = {{0, 0}, {30, 0}, {30, 20}};
  const FollowerConfig config;
  const Drive d = Follow(route, config, RobotState{});
  ASSERT_TRUE(d.finished);
  EXPECT_LT(d.max_cross_track, 0.8);  // 0.64 m measured: pure pursuit cuts the corner
  EXPECT_LT(std::hypot(d.end.x - 30.0, d.end.y - 20.0), config.goal_tolerance);
  EXPECT_EQ(d.end.speed, 0.0);
  EXPECT_LT(d.max_lateral_accel, 1.5 * config.max_lateral_accel);
}

TEST(RouteFollower, CopesWithDegenerateRoutes) {
  const FollowerConfig config;
  struct Case {
    const char* name;
    std::vector<Eigen::Vector2d> route;
  };
  const std::vector<Case> cases = {
      {"duplicates", {{0, 0}, {0, 0}, {5, 0}, {5, 0}, {5, 0}, {5, 5}, {5, 5}}},
      {"very short", {{0, 0}, {0.2, 0}}},
      {"one point ahead", {{4, 1}}},
      {"one point behind", {{-4, 0}}},
      {"all the same point", {{6, 0}, {6, 0}, {6, 0}}},
      {"hairpin tighter than the turning radius", {{0, 0}, {10, 0}, {10, 0.5}, {0, 0.5}}},
      {"reversal", {{0, 0}, {8, 0}, {2, 0}}},
      {"zig-zag", {{0, 0}, {2, 2}, {4, 0}, {6, 2}, {8, 0}}},
  };
  for (const Case& c : cases) {
    const Drive d = Follow(c.route, config, RobotState{}, 300.0);
    EXPECT_TRUE(d.finished) << c.name;
    EXPECT_LT(std::hypot(d.end.x - c.route.back().x(), d.end.y - c.route.back().y()),
              config.goal_tolerance + 1e-9)
        << c.name;
    EXPECT_EQ(d.end.speed, 0.0) << c.name;
  }
  RouteFollower empty({}, config, RobotLimits{});
  EXPECT_TRUE(empty.finished());
  EXPECT_EQ(empty.length(), 0.0);
  const Command stop = empty.Next(RobotState{});
  EXPECT_EQ(stop.speed, 0.0);
  EXPECT_THROW(RouteFollower({{0, 0}, {NAN, 1}}, config, RobotLimits{}), std::invalid_argument);
}

TEST(RouteFollower, DoesNotSkipAheadOnARouteThatComesBackNearItself) {
  // Out 20 m and back 2 m to the side: the return leg is within the lookahead of the
  // outward one, but progress only follows the distance driven.
  const std::vector<Eigen::Vector2d> route = {{0, 0}, {20, 0}, {20, 2}, {0, 2}};
  const FollowerConfig config;
  const Drive d = Follow(route, config, RobotState{});
  ASSERT_TRUE(d.finished);
  EXPECT_GT(d.end.distance, 40.0);
  EXPECT_LT(std::hypot(d.end.x, d.end.y - 2.0), config.goal_tolerance);
}

}  // namespace
}  // namespace navgraph::sim
