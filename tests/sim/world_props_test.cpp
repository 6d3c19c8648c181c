// Props (drivers/sim/world/props.hpp) on the procedural city and on a hand-made world.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sim/world/geometry2d.hpp"
#include "sim/world/procedural_city.hpp"
#include "sim/world/props.hpp"

namespace navgraph::sim {
namespace {

using geom::Ring;
using Vec = Eigen::Vector2d;

bool InsideSolid(const Ring& f, const Polygon& fp) {
  if (geom::RingRingDistance(f, fp.outer) > 0.0) return false;
  for (const auto& h : fp.holes) {
    bool all = true;
    for (const Vec& p : f) all = all && geom::PointInRing(p, h) && !geom::RingsOverlap(f, h);
    if (all) return false;
  }
  return true;
}

void CheckProps(const WorldDescription& w) {
  // No prop in a building.
  for (const auto& p : w.props) {
    const Ring f = PropFootprint(p);
    for (const auto& b : w.buildings) {
      ASSERT_FALSE(InsideSolid(f, b.footprint)) << "prop " << p.id << " in building " << b.id;
    }
  }
  // No two props overlap.
  std::vector<Ring> fs;
  for (const auto& p : w.props) fs.push_back(PropFootprint(p));
  for (size_t i = 0; i < fs.size(); ++i) {
    for (size_t j = i + 1; j < fs.size(); ++j) {
      if ((w.props[i].position - w.props[j].position).norm() > 6.0) continue;
      ASSERT_FALSE(geom::RingsOverlap(fs[i], fs[j])) << w.props[i].id << " " << w.props[j].id;
    }
  }
  // Unique ids above every other id.
  uint32_t top = 0;
  for (const auto& b : w.buildings) top = std::max(top, b.id);
  for (const auto& r : w.roads) top = std::max(top, r.id);
  for (const auto& a : w.areas) top = std::max(top, a.id);
  for (const auto& x : w.crossings) top = std::max(top, x.id);
  std::vector<uint32_t> ids;
  for (const auto& p : w.props) {
    EXPECT_GT(p.id, top);
    ids.push_back(p.id);
  }
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end());
  // Nothing on a crossing.
  for (const auto& x : w.crossings) {
    const Ring zone = geom::OrientedRect(x.center, x.along, 0.5 * x.length, 0.5 * x.width);
    for (size_t i = 0; i < fs.size(); ++i) {
      if ((w.props[i].position - x.center).norm() > 12.0) continue;
      ASSERT_FALSE(geom::RingsOverlap(fs[i], zone)) << w.props[i].id;
    }
  }
}

// The road whose sidewalk holds q, or nullptr.
const Road* SidewalkOf(const WorldDescription& w, const Vec& q) {
  for (const auto& r : w.roads) {
    const double d = geom::PointPolylineDistance(q, r.centerline);
    if (d > 0.5 * r.carriageway_width() && d < 0.5 * r.carriageway_width() + r.sidewalk_width) {
      return &r;
    }
  }
  return nullptr;
}

class PropsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    city_ = new WorldDescription(GenerateCity(CityConfig{}));
    PlaceProps(*city_, PropConfig{});
  }
  static void TearDownTestSuite() { delete city_; }
  static WorldDescription* city_;
};
WorldDescription* PropsTest::city_ = nullptr;

TEST(PropConfigTest, DefaultIsValidAndErrorsNameTheField) {
  EXPECT_EQ(Validate(PropConfig{}), "");
  PropConfig c;
  c.tree_spacing_max = 5.0;
  EXPECT_EQ(Validate(c),
            "tree_spacing_max = 5. Violated constraint: tree_spacing_max >= tree_spacing_min");
  c = PropConfig{};
  c.parked_car_share = 1.5;
  WorldDescription w;
  EXPECT_THROW(PlaceProps(w, c), std::invalid_argument);
}

TEST_F(PropsTest, EveryKindIsPlaced) {
  int n[5] = {0, 0, 0, 0, 0};
  for (const auto& p : city_->props) ++n[static_cast<int>(p.kind)];
  EXPECT_GT(n[static_cast<int>(PropKind::kTree)], 150);
  EXPECT_GT(n[static_cast<int>(PropKind::kPole)], 100);
  EXPECT_GT(n[static_cast<int>(PropKind::kBollard)], 100);
  EXPECT_GT(n[static_cast<int>(PropKind::kBench)], 5);
  EXPECT_GT(n[static_cast<int>(PropKind::kParkedCar)], 50);
}

TEST_F(PropsTest, NoneInBuildingsOnCrossingsOrOverEachOther) { CheckProps(*city_); }

TEST_F(PropsTest, TreesAndPolesOnSidewalksAtKerbHeightOrOnLawns) {
  const auto& w = *city_;
  for (const auto& p : w.props) {
    if (p.kind != PropKind::kTree && p.kind != PropKind::kPole) continue;
    // On a sidewalk (where two meet at a corner, on either) at its kerb height.
    const Road* r = SidewalkOf(w, p.position);
    if (r != nullptr) {
      bool kerb = false;
      for (const auto& road : w.roads) {
        const double d = geom::PointPolylineDistance(p.position, road.centerline);
        const double cw = 0.5 * road.carriageway_width();
        kerb = kerb || (d > cw && d < cw + road.sidewalk_width && p.base_z == road.kerb_height);
      }
      EXPECT_TRUE(kerb) << p.id;
      continue;
    }
    ASSERT_EQ(p.kind, PropKind::kTree) << "pole " << p.id << " off the sidewalks";
    bool lawn = false;
    for (const auto& a : w.areas) {
      if (a.surface == Surface::kGrass && geom::PointInRing(p.position, a.polygon.outer)) {
        lawn = true;
        EXPECT_NEAR(p.base_z, a.elevation, 1e-12);
      }
    }
    EXPECT_TRUE(lawn) << "tree " << p.id;
    // Crowns clear of walls.
    for (const auto& b : w.buildings) {
      EXPECT_GE(geom::PointRingDistance(p.position, b.footprint.outer), p.size[2]) << p.id;
    }
  }
}

TEST_F(PropsTest, ParkedCarsAtTheKerbOfResidentialStreets) {
  const auto& w = *city_;
  for (const auto& p : w.props) {
    if (p.kind != PropKind::kParkedCar) continue;
    EXPECT_EQ(p.base_z, 0.0);
    const Ring f = PropFootprint(p);
    const Road* on = nullptr;
    for (const auto& r : w.roads) {
      bool all = true;
      for (const Vec& v : f) {
        all = all && geom::PointPolylineDistance(v, r.centerline) <= 0.5 * r.carriageway_width();
      }
      if (all) on = &r;
    }
    ASSERT_NE(on, nullptr) << p.id;
    EXPECT_EQ(on->kind, RoadKind::kResidential);
    // Along the road: the heading is parallel to the nearest segment.
    double best = 1e9;
    Vec dir = Vec::UnitX();
    for (size_t i = 0; i + 1 < on->centerline.size(); ++i) {
      const double d =
          geom::PointSegmentDistance(p.position, on->centerline[i], on->centerline[i + 1]);
      if (d < best) best = d, dir = (on->centerline[i + 1] - on->centerline[i]).normalized();
    }
    EXPECT_LT(std::abs(geom::Cross(dir, Vec(std::cos(p.heading), std::sin(p.heading)))), 1e-9);
    // Near the kerb: its outer side within 0.3 m of the carriageway edge.
    EXPECT_NEAR(best + 0.5 * p.size[1], 0.5 * on->carriageway_width() - 0.2, 0.1) << p.id;
  }
}

TEST(PropsHandMadeTest, WorksOnAnyDescriptionAndIsDeterministic) {
  WorldDescription w;
  w.min = Vec(-100, -60), w.max = Vec(100, 60);
  Road r;
  r.id = 7;
  r.centerline = {{-100, 0}, {0, 0}, {100, 10}};
  r.sidewalk_width = 3.0;
  r.kerb_height = 0.14;
  w.roads.push_back(r);
  Building b;
  b.id = 3;
  b.footprint.outer = {{-20, 7.5}, {20, 7.5}, {20, 30}, {-20, 30}};  // 1 m behind the sidewalk
  w.buildings.push_back(b);
  Area lawn;
  lawn.id = 9;
  lawn.polygon.outer = {{-90, -50}, {-10, -50}, {-10, -12}, {-90, -12}};
  lawn.elevation = 0.3;
  w.areas.push_back(lawn);

  WorldDescription a = w, c = w;
  PlaceProps(a, PropConfig{});
  PlaceProps(c, PropConfig{});
  ASSERT_EQ(a.props.size(), c.props.size());
  for (size_t i = 0; i < a.props.size(); ++i) {
    EXPECT_EQ(a.props[i].position, c.props[i].position);
    EXPECT_EQ(a.props[i].id, c.props[i].id);
  }
  CheckProps(a);
  int street_trees = 0, lawn_trees = 0, cars = 0;
  for (const auto& p : a.props) {
    EXPECT_GT(p.id, 9u);
    if (p.kind == PropKind::kTree && p.base_z == 0.14) ++street_trees;
    if (p.kind == PropKind::kTree && p.base_z == 0.3) ++lawn_trees;
    cars += p.kind == PropKind::kParkedCar;
  }
  EXPECT_GT(street_trees, 5);
  EXPECT_GT(lawn_trees, 3);
  EXPECT_GT(cars, 5);
  PropConfig other;
  other.seed = 2;
  PlaceProps(c = w, other);
  EXPECT_NE(c.props.size() == a.props.size() && c.props[0].position == a.props[0].position, true);
}

}  // namespace
}  // namespace navgraph::sim
