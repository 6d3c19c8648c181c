// SkyBlocked: the share of the sky above the elevation mask that buildings hide.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "sim/robot/sensors.hpp"

namespace navgraph::sim {
namespace {

constexpr double kPi = std::numbers::pi;

Building Box(uint32_t id, double x0, double y0, double x1, double y1, double height) {
  Building b;
  b.id = id;
  b.footprint.outer = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  b.height = height;
  return b;
}

// Two infinite walls of height H above the antenna, w apart, the antenna midway: the hidden
// share above the mask m is
//   [2 asin(k cos φ0 / sqrt(1 + k²)) − sin m (π − 2 φ0)] / (π (1 − sin m)),
// k = 2H/w, sin φ0 = tan m / k (the azimuths where the wall tops rise above the mask).
double TwoWalls(double H, double w, double mask_deg) {
  const double k = 2.0 * H / w;
  const double m = mask_deg * kPi / 180.0;
  if (std::tan(m) >= k) return 0.0;
  const double phi0 = std::asin(std::tan(m) / k);
  return (2.0 * std::asin(k * std::cos(phi0) / std::sqrt(1.0 + k * k)) -
          std::sin(m) * (kPi - 2.0 * phi0)) /
         (kPi * (1.0 - std::sin(m)));
}

// A street 20 m wide along x between two 4 km long buildings of the given height.
WorldDescription Street(double height) {
  WorldDescription world;
  world.buildings.push_back(Box(1, -2000, 10, 2000, 30, height));
  world.buildings.push_back(Box(2, -2000, -30, 2000, -10, height));
  return world;
}

TEST(SkyBlocked, ZeroInTheOpen) {
  const WorldDescription empty;
  EXPECT_EQ(SkyBlocked(empty, {0, 0}, 1.5), 0.0);
  WorldDescription low;
  low.buildings.push_back(Box(1, 5, 5, 10, 10, 1.0));  // below the antenna
  EXPECT_EQ(SkyBlocked(low, {0, 0}, 1.5), 0.0);
  WorldDescription shed;
  shed.buildings.push_back(Box(1, 20, -2, 22, 2, 3.0));  // under the 10° mask from here
  EXPECT_EQ(SkyBlocked(shed, {0, 0}, 1.5), 0.0);
}

TEST(SkyBlocked, AStreetCanyonMatchesTwoInfiniteWalls) {
  // Walls 10 m above the antenna, 20 m apart: without a mask exactly one half.
  SkyConfig no_mask;
  no_mask.elevation_mask_deg = 0.0;
  no_mask.max_range = 5000.0;
  EXPECT_NEAR(TwoWalls(10, 20, 0), 0.5, 1e-12);
  EXPECT_NEAR(SkyBlocked(Street(11.5), {0, 0}, 1.5, no_mask), 0.5, 0.005);
  // With the default 10° mask and 150 m range, and for taller walls.
  EXPECT_NEAR(SkyBlocked(Street(11.5), {0, 0}, 1.5), TwoWalls(10, 20, 10), 0.005);
  EXPECT_NEAR(SkyBlocked(Street(31.5), {0, 0}, 1.5), TwoWalls(30, 20, 10), 0.005);
  EXPECT_NEAR(SkyBlocked(Street(31.5), {0, 0}, 1.5, no_mask), 2.0 / kPi * std::atan(3.0), 0.005);
  // Anywhere along the street.
  EXPECT_NEAR(SkyBlocked(Street(11.5), {777, 0}, 1.5), TwoWalls(10, 20, 10), 0.005);
}

TEST(SkyBlocked, ZeroWhenTheBuildingsAreBeyondRange) {
  WorldDescription far;
  far.buildings.push_back(Box(1, 200, -50, 240, 50, 120.0));
  far.buildings.push_back(Box(2, -50, -260, 50, -190, 120.0));
  EXPECT_EQ(SkyBlocked(far, {0, 0}, 1.5), 0.0);
  SkyConfig longer;
  longer.max_range = 300.0;
  EXPECT_GT(SkyBlocked(far, {0, 0}, 1.5, longer), 0.01);
}

// Every ray against every wall, for comparison.
double BruteForce(const WorldDescription& world, const Eigen::Vector2d& p, double antenna,
                  const SkyConfig& c) {
  const double sin_mask = std::sin(c.elevation_mask_deg * kPi / 180.0);
  double sum = 0;
  for (int k = 0; k < c.azimuth_rays; ++k) {
    const double phi = 2.0 * kPi * k / c.azimuth_rays;
    const Eigen::Vector2d dir(std::cos(phi), std::sin(phi));
    double top = sin_mask;
    for (const Building& b : world.buildings) {
      const double h = b.height - antenna;
      if (h <= 0) continue;
      std::vector<const std::vector<Eigen::Vector2d>*> rings = {&b.footprint.outer};
      for (const auto& hole : b.footprint.holes) rings.push_back(&hole);
      for (const auto* ring : rings) {
        for (size_t i = 0; i < ring->size(); ++i) {
          const Eigen::Vector2d a = (*ring)[i] - p;
          const Eigen::Vector2d e = (*ring)[(i + 1) % ring->size()] - (*ring)[i];
          // p + d dir = a + u e
          const double den = dir.x() * e.y() - dir.y() * e.x();
          if (std::abs(den) < 1e-15) continue;
          const double d = (a.x() * e.y() - a.y() * e.x()) / den;
          const double u = (a.x() * dir.y() - a.y() * dir.x()) / den;
          if (d <= 0 || d > c.max_range || u < 0 || u > 1) continue;
          top = std::max(top, h / std::hypot(h, d));
        }
      }
    }
    sum += (top - sin_mask) / (1.0 - sin_mask);
  }
  return sum / c.azimuth_rays;
}

TEST(SkyBlocked, MatchesEveryRayAgainstEveryWallInACity) {
  // 1000 buildings on 1 km², a courtyard building among them.
  WorldDescription city;
  std::mt19937_64 engine(5);
  const auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(engine() >> 11) * 0x1.0p-53;
  };
  for (uint32_t i = 0; i < 1000; ++i) {
    const double x = uniform(-500, 500);
    const double y = uniform(-500, 500);
    city.buildings.push_back(
        Box(i + 1, x, y, x + uniform(5, 30), y + uniform(5, 30), uniform(3, 40)));
  }
  Building courtyard = Box(2000, -40, -40, 40, 40, 25.0);
  courtyard.footprint.holes.push_back({{-20, -20}, {-20, 20}, {20, 20}, {20, -20}});
  city.buildings.push_back(courtyard);
  const SkyConfig config;
  for (const Eigen::Vector2d& p : {Eigen::Vector2d(0.3, 0.7), Eigen::Vector2d(123.4, -56.7),
                                   Eigen::Vector2d(-300.1, 250.2), Eigen::Vector2d(480, 480)}) {
    const double fast = SkyBlocked(city, p, 1.5, config);
    EXPECT_NEAR(fast, BruteForce(city, p, 1.5, config), 1e-9) << p.transpose();
    EXPECT_GE(fast, 0.0);
    EXPECT_LE(fast, 1.0);
  }
  // In the courtyard, 23.5 m walls 20 m away all round hide most of the sky.
  EXPECT_GT(SkyBlocked(city, {0.3, 0.7}, 1.5), 0.6);
}

TEST(SkyBlocked, RejectsABadConfig) {
  SkyConfig bad;
  bad.azimuth_rays = 0;
  EXPECT_EQ(Validate(bad), "azimuth_rays = 0. Violated constraint: 4 <= azimuth_rays <= 100000");
  EXPECT_THROW(SkyBlocked(WorldDescription{}, {0, 0}, 1.5, bad), std::invalid_argument);
  EXPECT_THROW(SkyBlocked(WorldDescription{}, {NAN, 0}, 1.5), std::invalid_argument);
}

}  // namespace
}  // namespace navgraph::sim
