// The Gaussian-map azimuth (nodes/localization/gaussian_azimuth.hpp) on scenes whose walls
// are known: a street between two façades, an L-shaped corner, a featureless road.
#include "localization/gaussian_azimuth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace navgraph::localization {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Points on the vertical rectangle from a to b (world x, y), z in [z0, z1], every `step`
// metres, with Gaussian noise σ on the wall's normal; then seen from a sensor at `origin`
// with heading `heading` (the world → sensor rotation by −heading).
void AddWall(std::vector<msgs::Point>& cloud, Eigen::Vector2d a, Eigen::Vector2d b, double z0,
             double z1, double step, double sigma, const Eigen::Vector2d& origin, double heading,
             std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, sigma);
  const Eigen::Vector2d d = (b - a).normalized();
  const Eigen::Vector2d n(-d.y(), d.x());
  const double length = (b - a).norm();
  const double c = std::cos(-heading), s = std::sin(-heading);
  for (double t = 0; t <= length; t += step) {
    for (double z = z0; z <= z1; z += step) {
      const Eigen::Vector2d w = a + t * d + noise(rng) * n - origin;
      msgs::Point p;
      p.x = static_cast<float>(c * w.x() - s * w.y());
      p.y = static_cast<float>(s * w.x() + c * w.y());
      p.z = static_cast<float>(z);
      cloud.push_back(p);
    }
  }
}

// The ground around the sensor, 1.8 m below it.
void AddGround(std::vector<msgs::Point>& cloud, double radius, double step) {
  for (double x = -radius; x <= radius; x += step)
    for (double y = -radius; y <= radius; y += step) {
      msgs::Point p;
      p.x = static_cast<float>(x);
      p.y = static_cast<float>(y);
      p.z = -1.8f;
      cloud.push_back(p);
    }
}

// A street running north between façades at x = ±8 m, a cross street's façade at y = 20.
std::vector<msgs::Point> Street(double heading, uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::vector<msgs::Point> cloud;
  const Eigen::Vector2d origin(0, 0);
  AddWall(cloud, {-8, -25}, {-8, 25}, -1.8, 6, 0.15, 0.02, origin, heading, rng);
  AddWall(cloud, {8, -25}, {8, 12}, -1.8, 6, 0.15, 0.02, origin, heading, rng);
  AddWall(cloud, {8, 20}, {25, 20}, -1.8, 6, 0.15, 0.02, origin, heading, rng);
  return cloud;
}

TEST(GaussianAzimuth, AStreetHasTwoDominantNormalsAtItsWalls) {
  const double heading = 30 * kDeg;
  const GaussianMap g = DominantNormals(Street(heading), {});
  ASSERT_EQ(g.dominant.size(), 2u);
  // In the sensor frame the façades' normals (world 0°) sit at −30° ≡ 150°; the cross
  // street's (world 90°) at 60°.
  EXPECT_NEAR(g.dominant[0].angle, 150 * kDeg, 0.5 * kDeg);
  EXPECT_NEAR(g.dominant[1].angle, 60 * kDeg, 0.5 * kDeg);
  EXPECT_GT(g.dominant[0].rate, g.dominant[1].rate);  // 87 m of façade against 17 m
  EXPECT_NEAR(g.dominant[0].rate + g.dominant[1].rate, 1.0, 0.02);
  EXPECT_LT(std::sqrt(g.dominant[0].variance), 2 * kDeg);
}

TEST(GaussianAzimuth, TheMapCorrectsAWrongHeading) {
  const double truth = 30 * kDeg;
  const GaussianMap g = DominantNormals(Street(truth), {});
  // The map: walls facing east/west (0 mod π) and north/south (π/2).
  const std::vector<std::pair<double, double>> walls = {
      {0.0, 50}, {std::numbers::pi, 37}, {-std::numbers::pi / 2, 17}};
  const auto map = MapDirections(walls, {});
  ASSERT_EQ(map.size(), 2u);
  for (const double error_deg : {-5.0, -1.0, 0.0, 2.5, 6.0}) {
    SCOPED_TRACE(error_deg);
    const AzimuthCorrection c = MatchAzimuth(g, truth + error_deg * kDeg, map, {});
    ASSERT_TRUE(c.valid) << c.reason;
    EXPECT_EQ(c.pairs, 2);
    EXPECT_NEAR(c.correction, -error_deg * kDeg, 0.3 * kDeg);
    EXPECT_GT(c.variance, 0.0);
    EXPECT_LT(std::sqrt(c.variance), 1.0 * kDeg);
  }
  // Beyond the match window the heading is not corrected.
  const AzimuthCorrection far = MatchAzimuth(g, truth + 20 * kDeg, map, {});
  EXPECT_FALSE(far.valid);
  EXPECT_NE(far.reason.find("within 8"), std::string::npos) << far.reason;
}

TEST(GaussianAzimuth, AnLShapedCornerIsMatchedByBothItsWalls) {
  std::mt19937_64 rng(3);
  std::vector<msgs::Point> cloud;
  const double truth = -100 * kDeg;
  // The sensor at (5, 5) in the corner of an L: walls along x = 0 (y ≥ 0) and y = 0.
  AddWall(cloud, {0, 0}, {0, 25}, -1.8, 5, 0.15, 0.02, {5, 5}, truth, rng);
  AddWall(cloud, {0, 0}, {25, 0}, -1.8, 5, 0.15, 0.02, {5, 5}, truth, rng);
  AddGround(cloud, 25, 0.3);
  const GaussianMap g = DominantNormals(cloud, {});
  ASSERT_EQ(g.dominant.size(), 2u);
  EXPECT_NEAR(g.dominant[0].rate, 0.5, 0.05);
  const std::vector<MapDirection> map = {{0.0, 25}, {std::numbers::pi / 2, 25}};
  const AzimuthCorrection c = MatchAzimuth(g, truth + 3 * kDeg, map, {});
  ASSERT_TRUE(c.valid) << c.reason;
  EXPECT_EQ(c.pairs, 2);
  EXPECT_NEAR(c.correction, -3 * kDeg, 0.3 * kDeg);
}

TEST(GaussianAzimuth, AFeaturelessRoadGivesNoCorrection) {
  std::vector<msgs::Point> cloud;
  AddGround(cloud, 30, 0.2);
  msgs::Point nan;
  nan.x = std::numeric_limits<float>::quiet_NaN();
  cloud.push_back(nan);
  const GaussianMap g = DominantNormals(cloud, {});
  EXPECT_TRUE(g.dominant.empty());
  EXPECT_EQ(g.wall_points, 0u);
  EXPECT_GT(g.points_used, 0u);
  EXPECT_LT(g.points_used, cloud.size() - 1);  // not the NaN, nor the corners beyond 30 m
  const std::vector<MapDirection> map = {{0.0, 40}};
  const AzimuthCorrection c = MatchAzimuth(g, 0.0, map, {});
  EXPECT_FALSE(c.valid);
  EXPECT_EQ(c.reason, "no dominant wall normal in the cloud");
  EXPECT_TRUE(DominantNormals({}, {}).dominant.empty());
}

TEST(GaussianAzimuth, NoWallInTheMapOrWallsThatDisagreeGiveNoCorrection) {
  const GaussianMap g = DominantNormals(Street(0.0), {});
  EXPECT_EQ(MatchAzimuth(g, 0.0, {}, {}).reason, "no wall of the map in range");
  const std::vector<MapDirection> short_walls = {{0.0, 2}};
  EXPECT_EQ(MatchAzimuth(g, 0.0, short_walls, {}).reason, "no wall of the map in range");
  // A map whose second direction is 6° off square: the two pairs ask for 0° and 6°.
  const std::vector<MapDirection> skew = {{0.0, 50}, {96 * kDeg, 20}};
  const AzimuthCorrection c = MatchAzimuth(g, 0.0, skew, {});
  EXPECT_FALSE(c.valid);
  EXPECT_NE(c.reason.find("disagree"), std::string::npos) << c.reason;
}

TEST(GaussianAzimuth, BadConfigsAreRefused) {
  GaussianAzimuthConfig c;
  c.voxel = 0;
  EXPECT_NE(Validate(c).find("voxel = 0"), std::string::npos);
  EXPECT_THROW(DominantNormals({}, c), std::invalid_argument);
  AzimuthMatchConfig m;
  m.match_window_deg = 90;
  EXPECT_NE(Validate(m).find("match_window_deg = 90"), std::string::npos);
  EXPECT_EQ(Validate(GaussianAzimuthConfig{}), "");
  EXPECT_EQ(Validate(AzimuthMatchConfig{}), "");
}

}  // namespace
}  // namespace navgraph::localization
