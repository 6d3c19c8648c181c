// The model image and the wall index (nodes/digital_map/model_image.hpp, walls.hpp) on a
// map whose every wall is known: a 20 m x 10 m building with its corner at the origin, and
// a 30 m square block with a 10 m courtyard.
#include "digital_map/model_image.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>

#include "digital_map/walls.hpp"

namespace navgraph::digital_map {
namespace {

constexpr double kPi = std::numbers::pi;

Ring Rectangle(double x0, double y0, double x1, double y1, bool ccw = true) {
  Ring r = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  if (!ccw) std::reverse(r.begin(), r.end());
  return r;
}

DigitalMap TwoBuildings() {
  DigitalMap map;
  map.source = "two_buildings";
  MapBuilding a;
  a.osm_id = 1;
  a.outer = Rectangle(0, 0, 20, 10);
  MapBuilding b;
  b.osm_id = 2;
  b.outer = Rectangle(40, 0, 70, 30);
  b.holes.push_back(Rectangle(50, 10, 60, 20, false));
  map.buildings = {a, b};
  map.min = {0, 0};
  map.max = {70, 30};
  return map;
}

TEST(ModelImage, WallsAreDrawnWhereTheOutlinesRunAndNowhereElse) {
  ModelImageConfig config;
  config.resolution = 0.25;
  config.margin = 5.0;
  const ModelImage image = RasterizeWalls(TwoBuildings(), config);
  EXPECT_EQ(image.width(), 320);  // (70 + 2·5) / 0.25
  EXPECT_EQ(image.height(), 160);
  EXPECT_EQ(image.origin(), Eigen::Vector2d(-5, -5));
  // Every pixel a wall runs through is set; the wall pixels of a rectangle number about
  // its perimeter over the resolution (8-connected lines: one pixel per step).
  const double perimeter = 2 * (20 + 10) + 4 * 30 + 4 * 10;
  EXPECT_NEAR(static_cast<double>(image.wall_pixels()), perimeter / 0.25, 16.0);
  for (const Eigen::Vector2d& on : {Eigen::Vector2d(10, 0.1), Eigen::Vector2d(0.1, 5),
                                    Eigen::Vector2d(55, 10.1), Eigen::Vector2d(70.1, 25)}) {
    const auto p = image.PixelOf(on);
    ASSERT_TRUE(p);
    EXPECT_TRUE(image.IsWall(p->x(), p->y())) << on.transpose();
    EXPECT_EQ(image.DistanceAt(on), 0.0f);
  }
  // Inside the building and in the courtyard, the distance is to the nearest outline.
  EXPECT_NEAR(image.DistanceAt({10, 5}), 5.0, 0.25);
  EXPECT_NEAR(image.DistanceAt({55, 15}), 5.0, 0.25);
  EXPECT_NEAR(image.DistanceAt({30, 5}), 10.0, 0.25);  // the street between them
  EXPECT_NEAR(image.DistanceAt({-4, -4}), 4 * std::sqrt(2.0), 0.3);
  EXPECT_EQ(image.DistanceAt({-6, 0}), std::numeric_limits<float>::infinity());  // off the image
  EXPECT_FALSE(image.PixelOf({75.1, 0}));
}

TEST(ModelImage, TheDefaultIsThePapersResolution) {
  const ModelImage image = RasterizeWalls(TwoBuildings());
  EXPECT_EQ(image.resolution(), 0.238);
  EXPECT_NEAR(image.CenterOf(0, 0).x(), -40 + 0.119, 1e-12);
  EXPECT_NEAR(image.DistanceAt({10, 5}), 5.0, 0.238);
}

TEST(ModelImage, ImagesWithoutWallsAndBadInput) {
  const ModelImage empty(std::vector<uint8_t>(12, 0), 4, 3, 1.0, {0, 0});
  EXPECT_EQ(empty.wall_pixels(), 0u);
  EXPECT_EQ(empty.Distance(1, 1), std::numeric_limits<float>::infinity());
  EXPECT_THROW(ModelImage(std::vector<uint8_t>(11, 0), 4, 3, 1.0, {0, 0}), std::invalid_argument);
  EXPECT_THROW(ModelImage(std::vector<uint8_t>(12, 0), 4, 3, 0.0, {0, 0}), std::invalid_argument);

  ModelImageConfig config;
  config.resolution = -1;
  EXPECT_THROW(RasterizeWalls(TwoBuildings(), config), std::invalid_argument);
  config = {};
  config.max_pixels = 1000;
  try {
    RasterizeWalls(TwoBuildings(), config);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'two_buildings' would be 631 x 463 pixels"),
              std::string::npos)
        << e.what();
  }
}

TEST(WallIndex, NormalsPointOutOfTheBuildings) {
  const WallIndex index(TwoBuildings());
  EXPECT_EQ(index.segments().size(), 12u);
  // The first building's south wall faces south, its east wall east.
  EXPECT_TRUE(index.segments()[0].normal.isApprox(Eigen::Vector2d(0, -1)));
  EXPECT_TRUE(index.segments()[1].normal.isApprox(Eigen::Vector2d(1, 0)));
  // The courtyard's walls face into the courtyard: its south wall (y = 10) faces north.
  bool courtyard_south = false;
  for (const WallSegment& s : index.segments()) {
    if (s.building == 1 && std::abs(s.a.y() - 10) < 1e-9 && std::abs(s.b.y() - 10) < 1e-9 &&
        s.a.x() >= 50 && s.b.x() >= 50) {
      courtyard_south = true;
      EXPECT_TRUE(s.normal.isApprox(Eigen::Vector2d(0, 1)));
    }
  }
  EXPECT_TRUE(courtyard_south);
}

TEST(WallIndex, NearGivesTheLengthOfEachWallInsideTheDisc) {
  const WallIndex index(TwoBuildings(), 7.0);
  // From (10, 15), 5 m north of the first building's north wall, within 8 m: 2·√(8²−5²)
  // of that wall, facing north; nothing else.
  const auto near = index.Near({10, 15}, 8.0);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_NEAR(near[0].length, 2 * std::sqrt(64.0 - 25.0), 1e-9);
  EXPECT_NEAR(near[0].angle, kPi / 2, 1e-12);
  // Within 100 m of the middle: every wall whole, lengths by direction.
  std::map<int, double> by_direction;
  for (const NearWall& w : index.Near({35, 15}, 100.0))
    by_direction[static_cast<int>(std::lround(w.angle / (kPi / 2)))] += w.length;
  EXPECT_NEAR(by_direction[0], 10 + 30 + 10,
              1e-9);  // east-facing: A's, B's, the courtyard's west wall
  EXPECT_NEAR(by_direction[1], 20 + 30 + 10, 1e-9);                     // north
  EXPECT_NEAR(by_direction[-1], 20 + 30 + 10, 1e-9);                    // south
  EXPECT_NEAR(by_direction[2] + by_direction[-2], 10 + 30 + 10, 1e-9);  // west (±π)
  EXPECT_TRUE(index.Near({200, 200}, 10).empty());
  EXPECT_THROW(WallIndex(TwoBuildings(), 0.0), std::invalid_argument);
}

TEST(WallIndex, LengthInDisc) {
  EXPECT_NEAR(LengthInDisc({-10, 0}, {10, 0}, {0, 0}, 5), 10, 1e-12);
  EXPECT_NEAR(LengthInDisc({0, 0}, {10, 0}, {0, 0}, 5), 5, 1e-12);
  EXPECT_NEAR(LengthInDisc({1, 0}, {2, 0}, {0, 0}, 5), 1, 1e-12);
  EXPECT_EQ(LengthInDisc({-10, 6}, {10, 6}, {0, 0}, 5), 0);
  EXPECT_EQ(LengthInDisc({6, 0}, {10, 0}, {0, 0}, 5), 0);
  EXPECT_EQ(LengthInDisc({1, 1}, {1, 1}, {0, 0}, 5), 0);
}

}  // namespace
}  // namespace navgraph::digital_map
