// Deskew: a wall scanned from a robot driving an arc comes out straight again.

#include "localization/deskew.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace navgraph::localization {
namespace {

struct Pose2 {
  double x, y, yaw;
};

// Base pose after t seconds of the motion, from the identity (the same arc the
// algorithm assumes, written out independently).
Pose2 BaseAt(const PlanarMotion& m, double t) {
  const double yaw = m.yaw_rate * t;
  if (m.yaw_rate == 0.0) return {m.speed * t, 0.0, 0.0};
  return {m.speed / m.yaw_rate * std::sin(yaw), m.speed / m.yaw_rate * (1 - std::cos(yaw)), yaw};
}

// A revolution of a wall x = wall_x (world = base frame at t = 0), seen from a sensor
// mounted at `mount` on a base moving with `m`: points in the sensor frame at their own
// firing time. Rays sweep azimuths -60..60 degrees over 0.1 s.
std::vector<msgs::Point> ScanWall(const PlanarMotion& m, const DeskewConfig& mount, double wall_x) {
  std::vector<msgs::Point> points;
  const int n = 600;
  for (int i = 0; i < n; ++i) {
    const double t = 0.1 * i / n;
    const Pose2 b = BaseAt(m, t);
    // Sensor pose in the world (only x matters for a wall x = wall_x).
    const double sx = b.x + std::cos(b.yaw) * mount.mount_x - std::sin(b.yaw) * mount.mount_y;
    const double syaw = b.yaw + mount.mount_yaw;
    const double az = (-60.0 + 120.0 * i / n) * M_PI / 180.0;
    const double dx = std::cos(syaw + az);
    const double range = (wall_x - sx) / dx;
    msgs::Point p;
    p.x = static_cast<float>(range * std::cos(az));
    p.y = static_cast<float>(range * std::sin(az));
    p.z = static_cast<float>(0.01 * i);
    p.time = static_cast<float>(t);
    points.push_back(p);
  }
  return points;
}

// Largest distance of the points, moved to the world by `sensor`, from the wall.
double WallError(const std::vector<msgs::Point>& points, const Pose2& sensor, double wall_x) {
  double worst = 0;
  for (const auto& p : points) {
    const double x = sensor.x + std::cos(sensor.yaw) * p.x - std::sin(sensor.yaw) * p.y;
    worst = std::max(worst, std::abs(x - wall_x));
  }
  return worst;
}

TEST(DeskewTest, AWallScannedOnAnArcComesOutStraight) {
  const PlanarMotion motion{2.0, 0.8};  // 2 m/s on a 2.5 m radius
  DeskewConfig config;
  auto points = ScanWall(motion, config, 10.0);
  EXPECT_GT(WallError(points, {0, 0, 0}, 10.0), 0.1);  // smeared by the motion
  const auto before = points;
  const DeskewResult r = Deskew(config, motion, points);
  EXPECT_EQ(r.points, points.size());
  EXPECT_DOUBLE_EQ(r.reference_time, 0.0);
  EXPECT_LT(WallError(points, {0, 0, 0}, 10.0), 2e-4);  // float precision at 10 m
  EXPECT_GT(r.max_correction, 0.1);
  for (size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(points[i].z, before[i].z);
    EXPECT_EQ(points[i].time, before[i].time);
  }
}

TEST(DeskewTest, ReferenceEndExpressesPointsAtTheLastFiring) {
  const PlanarMotion motion{1.5, -0.4};
  DeskewConfig config;
  config.reference = DeskewConfig::Reference::kEnd;
  auto points = ScanWall(motion, config, 8.0);
  const double t_end = points.back().time;
  const DeskewResult r = Deskew(config, motion, points);
  EXPECT_DOUBLE_EQ(r.reference_time, t_end);
  const Pose2 end = BaseAt(motion, t_end);
  EXPECT_LT(WallError(points, end, 8.0), 2e-4);
  EXPECT_FLOAT_EQ(points.back().time, 0.f);
  EXPECT_LT(points.front().time, 0.f);
}

TEST(DeskewTest, ASensorAheadOfTheAxleMovesSidewaysInATurn) {
  const PlanarMotion motion{0.5, 1.2};
  DeskewConfig config;
  config.mount_x = 0.6;
  config.mount_y = -0.1;
  config.mount_yaw = 0.05;
  auto points = ScanWall(motion, config, 6.0);
  Deskew(config, motion, points);
  // The sensor at t = 0 in the world is the mount itself.
  EXPECT_LT(WallError(points, {0.6, -0.1, 0.05}, 6.0), 2e-4);
  // Ignoring the mount leaves an error.
  auto wrong = ScanWall(motion, config, 6.0);
  Deskew(DeskewConfig{}, motion, wrong);
  EXPECT_GT(WallError(wrong, {0.6, -0.1, 0.05}, 6.0), 5e-3);
}

TEST(DeskewTest, StandingStillChangesNothingAndNonFinitePointsAreKept) {
  DeskewConfig config;
  std::vector<msgs::Point> points(3);
  points[0] = {1, 2, 3, 0, 0.05f, 0, 0};
  points[1] = {NAN, 2, 3, 0, 0.05f, 0, 0};
  points[2] = {4, 5, 6, 0, 0.09f, 0, 0};
  auto copy = points;
  const auto r = Deskew(config, {0.0, 0.0}, points);
  EXPECT_EQ(r.max_correction, 0.0);
  EXPECT_EQ(points[0].x, copy[0].x);
  EXPECT_TRUE(std::isnan(points[1].x));
  EXPECT_EQ(points[2].y, copy[2].y);
}

TEST(DeskewTest, WheelSpeedsGiveSpeedAndYawRate) {
  const PlanarMotion m = MotionFromWheels(0.9, 1.1, 0.5);
  EXPECT_DOUBLE_EQ(m.speed, 1.0);
  EXPECT_NEAR(m.yaw_rate, 0.4, 1e-12);
  DeskewConfig bad;
  bad.track_width = 0;
  EXPECT_EQ(Validate(bad), "track_width = 0. Violated constraint: track_width > 0");
  EXPECT_EQ(Validate(DeskewConfig{}), "");
}

}  // namespace
}  // namespace navgraph::localization
