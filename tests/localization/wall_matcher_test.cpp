// The wall matcher of paper Sec. 3.2 (nodes/localization/wall_matcher.hpp) on maps whose
// answer is known: a rectangle of walls, an L-shaped street, a long corridor, a colonnade
// that repeats itself, a road without walls.
#include "localization/wall_matcher.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "digital_map/walls.hpp"

namespace navgraph::localization {
namespace {

using digital_map::DigitalMap;
using digital_map::MapBuilding;
using digital_map::Ring;

Ring Rectangle(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

DigitalMap MapOf(std::vector<Ring> outlines) {
  DigitalMap map;
  map.source = "test";
  map.min = Eigen::Vector2d::Constant(1e9);
  map.max = Eigen::Vector2d::Constant(-1e9);
  for (Ring& r : outlines) {
    for (const auto& p : r) {
      map.min = map.min.cwiseMin(p);
      map.max = map.max.cwiseMax(p);
    }
    MapBuilding b;
    b.outer = std::move(r);
    map.buildings.push_back(std::move(b));
  }
  return map;
}

// What the LIDAR sees of the walls within 30 m of `position`, every 0.1 m, with range
// noise σ = 2 cm, in the sensor frame of the true pose (position, heading).
std::vector<Eigen::Vector2d> WallPoints(const DigitalMap& map, const Eigen::Vector2d& position,
                                        double heading, uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.02);
  const double c = std::cos(-heading), s = std::sin(-heading);
  std::vector<Eigen::Vector2d> out;
  const digital_map::WallIndex index(map);
  for (const digital_map::WallSegment& w : index.segments()) {
    const double length = (w.b - w.a).norm();
    for (double t = 0; t <= length; t += 0.1) {
      const Eigen::Vector2d p = w.a + (w.b - w.a) * (t / length) + noise(rng) * w.normal;
      const Eigen::Vector2d d = p - position;
      if (d.norm() > 30.0) continue;
      out.emplace_back(c * d.x() - s * d.y(), s * d.x() + c * d.y());
    }
  }
  return out;
}

constexpr double kPixel = 0.238;

TEST(WallMatcher, ARectangleOfWallsGivesThePosition) {
  // A 30 m x 20 m courtyard closed by four buildings; the robot in it.
  const DigitalMap map = MapOf({Rectangle(-25, -20, -15, 20), Rectangle(15, -20, 25, 20),
                                Rectangle(-15, -20, 15, -10), Rectangle(-15, 10, 15, 20)});
  const auto model = digital_map::RasterizeWalls(map);
  const Eigen::Vector2d truth(2.0, 1.0);
  const double heading = 0.3;
  const auto points = WallPoints(map, truth, heading);
  for (const Eigen::Vector2d& error :
       {Eigen::Vector2d(1.2, -0.8), Eigen::Vector2d(-3, 2.5), Eigen::Vector2d(0, 0)}) {
    SCOPED_TRACE(error.transpose());
    const WallMatch m = MatchWalls(points, truth + error, heading, model, {});
    ASSERT_TRUE(m.valid) << m.reason;
    EXPECT_NEAR(m.correction.x(), -error.x(), kPixel);
    EXPECT_NEAR(m.correction.y(), -error.y(), kPixel);
    EXPECT_GT(m.fit, 0.6);
    // Walls on every side: a round, small ellipse.
    EXPECT_LT(std::sqrt(m.covariance(0, 0)), 0.2);
    EXPECT_LT(std::sqrt(m.covariance(1, 1)), 0.2);
  }
}

TEST(WallMatcher, AnLShapedStreetIsMatchedAroundTheCorner) {
  // Buildings on the outside of an L: the street runs east, then turns north.
  const DigitalMap map = MapOf({Rectangle(-40, -20, 10, -6), Rectangle(-40, 6, -6, 40),
                                Rectangle(6, 6, 30, 40), Rectangle(18, -20, 40, 6)});
  const auto model = digital_map::RasterizeWalls(map);
  const Eigen::Vector2d truth(0.0, 0.0);
  const auto points = WallPoints(map, truth, -0.5);
  const WallMatch m = MatchWalls(points, truth + Eigen::Vector2d(-1.5, 1.0), -0.5, model, {});
  ASSERT_TRUE(m.valid) << m.reason;
  EXPECT_NEAR(m.correction.x(), 1.5, kPixel);
  EXPECT_NEAR(m.correction.y(), -1.0, kPixel);
}

TEST(WallMatcher, ACorridorIsSureAcrossAndUnsureAlong) {
  const DigitalMap map = MapOf({Rectangle(-20, -200, -6, 200), Rectangle(6, -200, 20, 200)});
  const auto model = digital_map::RasterizeWalls(map);
  const auto points = WallPoints(map, {0, 0}, 0.0);
  const WallMatch m = MatchWalls(points, {0.9, 1.5}, 0.0, model, {});
  ASSERT_TRUE(m.valid) << m.reason;
  EXPECT_NEAR(m.correction.x(), -0.9, kPixel);
  // Along the corridor nothing but the prediction holds the position.
  EXPECT_NEAR(m.correction.y(), 0.0, kPixel);
  EXPECT_GT(m.covariance(1, 1), 25 * m.covariance(0, 0));
}

TEST(WallMatcher, AColonnadeThatRepeatsItselfIsAmbiguous) {
  // Thin walls across the street every 2.5 m: an offset of 2.5 m fits as well.
  std::vector<Ring> outlines;
  for (int k = -16; k <= 16; ++k) outlines.push_back(Rectangle(-4, 2.5 * k, 4, 2.5 * k + 0.3));
  const DigitalMap map = MapOf(std::move(outlines));
  const auto model = digital_map::RasterizeWalls(map);
  const auto points = WallPoints(map, {0, 0}, 0.0);
  const WallMatch m = MatchWalls(points, {0, 0}, 0.0, model, {});
  EXPECT_FALSE(m.valid);
  EXPECT_NE(m.reason.find("ambiguous"), std::string::npos) << m.reason;
  EXPECT_GT(m.second_score, 0.9 * m.score);
}

TEST(WallMatcher, ARoadWithoutWallsOrWithOtherWallsIsNotMatched) {
  const DigitalMap map = MapOf({Rectangle(-25, -20, -15, 20), Rectangle(15, -20, 25, 20)});
  const auto model = digital_map::RasterizeWalls(map);
  const WallMatch none = MatchWalls({}, {0, 0}, 0.0, model, {});
  EXPECT_FALSE(none.valid);
  EXPECT_EQ(none.reason, "too few wall pixels in range (0 < 40)");
  // Walls the map does not have: a round tower where the map is empty.
  std::vector<Eigen::Vector2d> tower;
  for (int i = 0; i < 400; ++i) {
    const double a = 2 * std::numbers::pi * i / 400;
    tower.emplace_back(3 * std::cos(a), 3 * std::sin(a));
  }
  const WallMatch other = MatchWalls(tower, {0, 0}, 0.0, model, {});
  EXPECT_FALSE(other.valid);
  EXPECT_NE(other.reason.find("do not match"), std::string::npos) << other.reason;
  // NaNs are left out, not counted.
  std::vector<Eigen::Vector2d> nans(100, Eigen::Vector2d(std::nan(""), 0));
  EXPECT_EQ(MatchWalls(nans, {0, 0}, 0.0, model, {}).query_pixels, 0);
  WallMatcherConfig bad;
  bad.search = 0;
  EXPECT_THROW(MatchWalls(tower, {0, 0}, 0.0, model, bad), std::invalid_argument);
}

}  // namespace
}  // namespace navgraph::localization
