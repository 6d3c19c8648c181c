// The localizer (nodes/localization/localizer.hpp) on a drive through a grid of city
// blocks whose walls are known, with odometry that drifts as real wheels and gyros do:
// the map holds the pose while dead reckoning wanders off.
#include "localization/localizer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "navgraph/base/angle.hpp"

namespace navgraph::localization {
namespace {

using digital_map::DigitalMap;

constexpr double kDeg = std::numbers::pi / 180.0;

// Blocks of 40 m with 16 m streets between them: the street centres at x, y = 28 + 56 k.
DigitalMap Grid(int blocks) {
  DigitalMap map;
  map.source = "grid";
  for (int i = 0; i < blocks; ++i) {
    for (int j = 0; j < blocks; ++j) {
      digital_map::MapBuilding b;
      const double x = 56.0 * i, y = 56.0 * j;
      b.outer = {{x, y}, {x + 40, y}, {x + 40, y + 40}, {x, y + 40}};
      map.buildings.push_back(b);
    }
  }
  map.min = {0, 0};
  map.max = {56.0 * blocks - 16, 56.0 * blocks - 16};
  return map;
}

// The walls within 30 m of the sensor, as a cloud in the sensor frame (every 0.25 m along
// a wall, every 0.5 m up it, 2 cm noise), and the ground.
std::vector<msgs::Point> Cloud(const digital_map::WallIndex& walls, const base::Pose2& sensor,
                               std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<msgs::Point> cloud;
  const double c = std::cos(-sensor.theta), s = std::sin(-sensor.theta);
  auto add = [&](const Eigen::Vector2d& w, double z) {
    const Eigen::Vector2d d = w - Eigen::Vector2d(sensor.x, sensor.y);
    if (d.norm() > 30.0) return;
    msgs::Point p;
    p.x = static_cast<float>(c * d.x() - s * d.y());
    p.y = static_cast<float>(s * d.x() + c * d.y());
    p.z = static_cast<float>(z);
    cloud.push_back(p);
  };
  for (const digital_map::NearWall& w : walls.Near({sensor.x, sensor.y}, 30.0)) {
    const Eigen::Vector2d a = w.segment->a, b = w.segment->b;
    const double length = (b - a).norm();
    for (double t = 0; t <= length; t += 0.25)
      for (double z = -1.5; z <= 6.0; z += 0.5)
        add(a + (b - a) * (t / length) + noise(rng) * w.segment->normal, z);
  }
  for (double x = -20; x <= 20; x += 1.0)
    for (double y = -20; y <= 20; y += 1.0) add(Eigen::Vector2d(sensor.x + x, sensor.y + y), -1.5);
  return cloud;
}

// A drive around the blocks: east along y = 28, north along x = 140, west along y = 140,
// south along x = 28, twice; 1 m steps.
std::vector<base::Pose2> Route() {
  std::vector<base::Pose2> route;
  const Eigen::Vector2d corners[] = {{28, 28}, {140, 28}, {140, 140}, {28, 140}};
  for (int lap = 0; lap < 2; ++lap) {
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d a = corners[k], b = corners[(k + 1) % 4];
      const double heading = std::atan2(b.y() - a.y(), b.x() - a.x());
      const int steps = static_cast<int>((b - a).norm());
      for (int i = 0; i < steps; ++i) {
        const Eigen::Vector2d p = a + (b - a) * (double(i) / steps);
        route.push_back({p.x(), p.y(), heading});
      }
    }
  }
  return route;
}

TEST(Localizer, TheMapHoldsThePoseWhileDeadReckoningDrifts) {
  const DigitalMap map = Grid(3);
  const digital_map::WallIndex walls(map);
  const std::vector<base::Pose2> route = Route();
  LocalizerConfig config;
  config.mount_x = 0.3;
  config.map_sigma = 0.0;  // the test's map is the world itself: no map error to allow for
  config.initial = {route[0].x + 0.8, route[0].y - 0.6, route[0].theta + 1.5 * kDeg};
  Localizer localizer(map, digital_map::RasterizeWalls(map), config);

  // Odometry: 2 % long on distance, the gyro 0.02° off per metre (a bias of 0.03°/s at
  // 1.5 m/s), in its own frame.
  std::mt19937_64 rng(7);
  base::Pose2 odometry{0, 0, 0};
  base::Pose2 dead = config.initial;  // dead reckoning from the same start
  double worst = 0.0, worst_heading = 0.0, sum2 = 0.0;
  int accepted_walls = 0, accepted_azimuth = 0;
  localizer.Predict(0, odometry);
  for (size_t i = 1; i < route.size(); ++i) {
    base::Pose2 step = base::Compose(base::Inverse(route[i - 1]), route[i]);
    step.x *= 1.02;
    step.theta += 0.02 * kDeg * std::hypot(step.x, step.y);
    odometry = base::Compose(odometry, step);
    dead = base::Compose(dead, step);
    const int64_t stamp = static_cast<int64_t>(i) * 500'000'000;
    localizer.Predict(stamp, odometry);
    const base::Pose2 sensor = base::Compose(route[i], {config.mount_x, 0, 0});
    for (const LocalizerUpdate& u : localizer.Correct(stamp, Cloud(walls, sensor, rng))) {
      if (!u.accepted) continue;
      (u.kind == LocalizerUpdate::Kind::kWalls ? accepted_walls : accepted_azimuth)++;
    }
    if (i < 20) continue;  // the start's own error settles first
    const double e = std::hypot(localizer.pose().x - route[i].x, localizer.pose().y - route[i].y);
    worst = std::max(worst, e);
    worst_heading =
        std::max(worst_heading, std::abs(base::WrapAngle(localizer.pose().theta - route[i].theta)));
    sum2 += e * e;
  }
  const double rmse = std::sqrt(sum2 / static_cast<double>(route.size() - 20));
  const double dead_error = std::hypot(dead.x - route.back().x, dead.y - route.back().y);
  const double end_error =
      std::hypot(localizer.pose().x - route.back().x, localizer.pose().y - route.back().y);
  std::printf(
      "position RMSE %.3f m, max %.3f m, heading max %.3f deg; end: %.3f m against %.1f m "
      "of dead reckoning; %d wall and %d azimuth updates\n",
      rmse, worst, worst_heading / kDeg, end_error, dead_error, accepted_walls, accepted_azimuth);
  EXPECT_LT(rmse, 0.3);
  EXPECT_LT(worst, 1.0);
  EXPECT_LT(worst_heading, 1.0 * kDeg);
  EXPECT_GT(dead_error, 10.0);            // 900 m at 2 % and 0.4°/m
  EXPECT_LT(end_error * 10, dead_error);  // the "10x less than dead reckoning"
  EXPECT_GT(accepted_walls, 200);         // one every 3 m
  EXPECT_GT(accepted_azimuth, 600);
  // The covariance stays small and symmetric.
  EXPECT_LT(std::sqrt(localizer.covariance()(0, 0)), 0.5);
  EXPECT_NEAR(localizer.covariance()(0, 1), localizer.covariance()(1, 0), 1e-12);
}

TEST(Localizer, WithoutBuildingsThePoseRunsOnDeadReckoning) {
  DigitalMap map = Grid(1);  // one block, far from the drive below
  LocalizerConfig config;
  config.initial = {500, 500, 0};
  Localizer localizer(map, digital_map::RasterizeWalls(map), config);
  localizer.Predict(0, {0, 0, 0});
  localizer.Predict(1, {10, 0, 0});
  const std::vector<msgs::Point> ground(100);
  const auto updates = localizer.Correct(1, ground);
  ASSERT_EQ(updates.size(), 2u);  // the azimuth, and the first wall match (10 m travelled)
  for (const LocalizerUpdate& u : updates) EXPECT_FALSE(u.accepted);
  EXPECT_EQ(updates[0].reason, "no dominant wall normal in the cloud");
  EXPECT_NEAR(localizer.pose().x, 510, 1e-9);
  // The covariance grew with the 10 m travelled.
  EXPECT_GT(localizer.covariance()(0, 0), 1.0 + 0.3 * 0.3 * 0.9);
}

TEST(Localizer, BadConfigsAreRefused) {
  const DigitalMap map = Grid(1);
  LocalizerConfig config;
  config.match_every = 0;
  config.matcher.search = -1;
  const std::string e = Validate(config);
  EXPECT_NE(e.find("match_every = 0"), std::string::npos) << e;
  EXPECT_NE(e.find("matcher.search = -1"), std::string::npos) << e;
  EXPECT_THROW(Localizer(map, digital_map::RasterizeWalls(map), config), std::invalid_argument);
}

}  // namespace
}  // namespace navgraph::localization
