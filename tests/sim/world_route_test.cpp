// Street routes (drivers/sim/world/route.hpp).

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sim/world/geometry2d.hpp"
#include "sim/world/procedural_city.hpp"
#include "sim/world/route.hpp"

namespace navgraph::sim {
namespace {

using Vec = Eigen::Vector2d;

// The largest curvature of three consecutive points (circumcircle), over the route.
double MaxCurvature(const std::vector<Vec>& r) {
  double k = 0.0;
  for (size_t i = 1; i + 1 < r.size(); ++i) {
    const Vec a = r[i] - r[i - 1], b = r[i + 1] - r[i], c = r[i + 1] - r[i - 1];
    const double denom = a.norm() * b.norm() * c.norm();
    if (denom < 1e-12) continue;
    k = std::max(k, 2.0 * std::abs(geom::Cross(a, b)) / denom);
  }
  return k;
}

double MaxStep(const std::vector<Vec>& r) {
  double s = 0.0;
  for (size_t i = 1; i < r.size(); ++i) s = std::max(s, (r[i] - r[i - 1]).norm());
  return s;
}

// A plus-shaped pair of streets meeting at (0, 0), and a separate street far away.
WorldDescription Cross() {
  WorldDescription w;
  Road a;
  a.id = 1;
  a.centerline = {{-100, 0}, {0, 0}, {100, 0}};
  Road b;
  b.id = 2;
  b.centerline = {{0, -100}, {0, 0.3}, {0, 100}};  // joins a within the tolerance
  Road c;
  c.id = 3;
  c.centerline = {{300, 0}, {400, 0}};
  w.roads = {a, b, c};
  return w;
}

TEST(StreetRouteTest, StraightRouteKeepsRight) {
  const WorldDescription w = Cross();
  const std::vector<Vec> wp{{-80, 5}, {-20, -3}};
  const auto route = StreetRoute(w, wp);
  ASSERT_GE(route.size(), 60u);
  // Two lanes of 3 m: a sixth of a lane right of the centerline (driving +x: y < 0).
  EXPECT_NEAR(route.front().x(), -80.0, 1e-9);
  EXPECT_NEAR(route.front().y(), -0.5, 1e-9);
  EXPECT_NEAR(route.back().x(), -20.0, 1e-9);
  EXPECT_NEAR(geom::PolylineLength(route), 60.0, 1e-6);
  EXPECT_LE(MaxStep(route), 1.0 + 1e-9);
  RouteOptions o;
  o.lateral_offset = 1.5;
  const auto lane = StreetRoute(w, wp, o);
  EXPECT_NEAR(lane.front().y(), -1.5, 1e-9);
}

TEST(StreetRouteTest, TurnsAreRoundedWithTheCornerRadius) {
  const WorldDescription w = Cross();
  // West arm to north arm: a right turn through the junction.
  const std::vector<Vec> wp{{-60, 0}, {0, 60}};
  RouteOptions o;
  o.lateral_offset = 0.0;
  const auto route = StreetRoute(w, wp, o);
  EXPECT_NEAR(MaxCurvature(route), 1.0 / o.corner_radius, 0.02);
  // The arc cuts the corner by r (1 - 1/sqrt(2)) along the diagonal... its length is
  // 60 + 60 - 2 r + r pi / 2 (the join at y = 0.3 shifts it slightly).
  const double r = o.corner_radius;
  EXPECT_NEAR(geom::PolylineLength(route), 120.0 - 2.0 * r + 0.5 * M_PI * r, 0.5);
  EXPECT_NEAR(route.back().x(), 0.0, 1e-6);
  EXPECT_NEAR(route.back().y(), 60.0, 1e-6);
}

TEST(StreetRouteTest, UTurnsStayWithinTheCurvatureLimit) {
  const WorldDescription w = Cross();
  // Out along the east arm to its dead end and back.
  const std::vector<Vec> wp{{20, 0}, {100, 0}, {30, 0}};
  const auto route = StreetRoute(w, wp);
  EXPECT_LE(MaxCurvature(route), 1.0 / 1.5 + 0.05);
  // Before the turn on the right (y < 0), after it on the other side (y > 0).
  EXPECT_NEAR(route.front().y(), -0.5, 1e-9);
  EXPECT_NEAR(route.back().y(), 0.5, 1e-9);
  for (const Vec& p : route) EXPECT_LE(p.x(), 100.0 + 1e-6);
}

TEST(StreetRouteTest, ClearErrors) {
  const WorldDescription w = Cross();
  try {
    const std::vector<Vec> wp{{-50, 0}, {-50, 70}};
    StreetRoute(w, wp);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(
        std::string(e.what()).find("waypoint 1 (-50.0, 70.0) is 50.0 m from the nearest road"),
        std::string::npos)
        << e.what();
  }
  try {
    const std::vector<Vec> wp{{-50, 0}, {350, 0}};
    StreetRoute(w, wp);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no street path from waypoint 0"), std::string::npos)
        << e.what();
  }
  const std::vector<Vec> one{{0, 0}};
  EXPECT_THROW(StreetRoute(w, one), std::invalid_argument);
  EXPECT_THROW(StreetRoute(WorldDescription{}, std::vector<Vec>{{0, 0}, {1, 1}}),
               std::invalid_argument);
  RouteOptions bad;
  bad.spacing = 0.0;
  EXPECT_THROW(StreetRoute(w, std::vector<Vec>{{-50, 0}, {50, 0}}, bad), std::invalid_argument);
  EXPECT_THROW(DefaultCityRoute(w), std::invalid_argument);  // no block circuit
}

TEST(StreetRouteTest, OneWayRoadsCanBeRespected) {
  WorldDescription w;
  Road a;
  a.centerline = {{0, 0}, {100, 0}};
  a.oneway = true;
  w.roads = {a};
  const std::vector<Vec> back{{80, 0}, {20, 0}};
  EXPECT_NO_THROW(StreetRoute(w, back));
  RouteOptions o;
  o.respect_oneway = true;
  EXPECT_THROW(StreetRoute(w, back, o), std::invalid_argument);
}

class DefaultRouteTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    city_ = new WorldDescription(GenerateCity(CityConfig{}));
    route_ = new std::vector<Vec>(DefaultCityRoute(*city_));
  }
  static void TearDownTestSuite() {
    delete city_;
    delete route_;
  }
  static WorldDescription* city_;
  static std::vector<Vec>* route_;
};
WorldDescription* DefaultRouteTest::city_ = nullptr;
std::vector<Vec>* DefaultRouteTest::route_ = nullptr;

TEST_F(DefaultRouteTest, LengthBetweenOneAndTwoKilometres) {
  const double len = geom::PolylineLength(*route_);
  EXPECT_GT(len, 1000.0);
  EXPECT_LT(len, 2000.0);
  EXPECT_LE(MaxStep(*route_), 1.0 + 1e-9);
  EXPECT_LE(MaxCurvature(*route_), 1.0);
}

TEST_F(DefaultRouteTest, RevisitsAStreetItDrove) {
  const auto& r = *route_;
  std::vector<double> s{0.0};
  for (size_t i = 1; i < r.size(); ++i) s.push_back(s.back() + (r[i] - r[i - 1]).norm());
  // Some point late on the route comes within 2 m of a point driven at least 500 m earlier,
  // over a stretch of at least 30 m.
  int revisits = 0;
  for (size_t j = 0; j < r.size(); ++j) {
    for (size_t i = 0; i < j && s[j] - s[i] > 500.0; ++i) {
      if ((r[j] - r[i]).norm() < 2.0) {
        ++revisits;
        break;
      }
    }
  }
  EXPECT_GT(revisits, 30);
}

TEST_F(DefaultRouteTest, StaysOnTheCarriageways) {
  for (const Vec& p : *route_) {
    bool on = false;
    for (const auto& road : city_->roads) {
      on = on || geom::PointPolylineDistance(p, road.centerline) < 0.5 * road.carriageway_width();
    }
    ASSERT_TRUE(on) << p.transpose();
  }
}

}  // namespace
}  // namespace navgraph::sim
