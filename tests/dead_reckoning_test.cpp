// navgraph::localization dead reckoning (paper Sec. 3): a straight line, circles from the
// wheel speeds and from the gyro, and a turn from decoded encoder lines.

#include "localization/dead_reckoning.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "odometry/decoders.hpp"

namespace navgraph::localization {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(DeadReckoningTest, StraightLine) {
  DeadReckoner dr(0.5, Pose2{1.0, 2.0, kPi / 4});
  for (int i = 0; i <= 100; ++i) dr.Add(i * 10'000'000LL, 1.0, 1.0);  // 1 s at 1 m/s
  EXPECT_NEAR(dr.pose().x, 1.0 + std::cos(kPi / 4), 1e-12);
  EXPECT_NEAR(dr.pose().y, 2.0 + std::sin(kPi / 4), 1e-12);
  EXPECT_NEAR(dr.pose().theta, kPi / 4, 1e-12);
  EXPECT_NEAR(dr.distance(), 1.0, 1e-12);
}

TEST(DeadReckoningTest, CircleOfKnownRadiusFromWheelSpeeds) {
  // Radius R = b/2 (vr + vl)/(vr - vl): b = 0.5, vl = 0.9, vr = 1.1 -> R = 2.5 m,
  // v = 1 m/s, w = 0.4 rad/s. A half turn (pi/0.4 s) ends at (0, 2R) heading pi, and a
  // full turn back at the start, whatever the step.
  const double b = 0.5;
  const double radius = b / 2 * (1.1 + 0.9) / (1.1 - 0.9);
  const double period = 2 * kPi * radius / 1.0;
  Pose2 p;
  const int steps = 37;  // deliberately coarse and odd
  for (int i = 0; i < steps; ++i) p = Propagate(p, 0.9, 1.1, b, period / 2 / steps);
  EXPECT_NEAR(p.x, 0.0, 1e-9);
  EXPECT_NEAR(p.y, 2 * radius, 1e-9);
  EXPECT_NEAR(std::abs(p.theta), kPi, 1e-9);
  for (int i = 0; i < steps; ++i) p = Propagate(p, 0.9, 1.1, b, period / 2 / steps);
  EXPECT_NEAR(p.x, 0.0, 1e-9);
  EXPECT_NEAR(p.y, 0.0, 1e-9);
  EXPECT_NEAR(p.theta, 0.0, 1e-9);
}

TEST(DeadReckoningTest, GyroYawRateOverridesTheWheels) {
  // Wheels say straight (slip on one side would say otherwise); the gyro turns the
  // robot right on a circle of radius v/|w| = 2 m: after a quarter turn (pi/2 / 0.5 s)
  // at (2, -2).
  Pose2 p;
  for (int i = 0; i < 10; ++i) p = Propagate(p, 1.0, 1.0, 0.5, kPi / 2 / 0.5 / 10, -0.5);
  EXPECT_NEAR(p.x, 2.0, 1e-9);
  EXPECT_NEAR(p.y, -2.0, 1e-9);
  EXPECT_NEAR(p.theta, -kPi / 2, 1e-9);
}

TEST(DeadReckoningTest, FromDecodedTicks) {
  // Encoder lines of a robot turning on the spot: left back, right forward, equal.
  odometry::WheelConfig c;
  c.ticks_per_revolution = 1000;
  c.wheel_radius_left = c.wheel_radius_right = 0.1;
  c.track_width = 0.4;
  odometry::WheelDecoder d(c);
  std::vector<msgs::WheelOdometry> out;
  for (int i = 0; i <= 5; ++i) {
    const std::string line = "$ODOM," + std::to_string(i * 100000) + "," +
                             std::to_string(-100 * i) + "," + std::to_string(100 * i);
    ASSERT_FALSE(d.Feed(line, i + 1, 0, out));
  }
  DeadReckoner dr(c.track_width);
  for (const auto& o : out) dr.Add(o.header.stamp_ns, o.left_speed, o.right_speed);
  // Each wheel ran 5 * 0.1 rev * 2 pi * 0.1 m = 0.1 pi m; heading = 2 * 0.1 pi / 0.4.
  EXPECT_NEAR(dr.pose().x, 0.0, 1e-12);
  EXPECT_NEAR(dr.pose().y, 0.0, 1e-12);
  EXPECT_NEAR(dr.pose().theta, 2 * 0.1 * kPi / 0.4, 1e-9);  // pi/2
}

}  // namespace
}  // namespace navgraph::localization
