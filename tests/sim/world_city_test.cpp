// The procedural city (drivers/sim/world/procedural_city.hpp): deterministic, valid
// footprints, buildings clear of the road bands and of each other, a connected network.

#include <gtest/gtest.h>

#include <cstdio>
#include <numeric>
#include <string>

#include "sim/world/geometry2d.hpp"
#include "sim/world/procedural_city.hpp"

namespace navgraph::sim {
namespace {

using geom::Ring;
using Vec = Eigen::Vector2d;

// Every number of a description, for comparisons.
std::string Dump(const WorldDescription& w) {
  std::string s;
  char buf[64];
  auto num = [&](double v) {
    std::snprintf(buf, sizeof(buf), "%.17g ", v);
    s += buf;
  };
  auto ring = [&](const Ring& r) {
    for (const Vec& p : r) num(p.x()), num(p.y());
    s += "| ";
  };
  s += w.name + w.georeference.projection + w.georeference.attribution;
  num(w.min.x()), num(w.min.y()), num(w.max.x()), num(w.max.y());
  for (const auto& b : w.buildings) {
    num(b.id), num(b.height), ring(b.footprint.outer);
    for (const auto& h : b.footprint.holes) ring(h);
  }
  for (const auto& r : w.roads) {
    num(r.id), num(static_cast<int>(r.kind)), num(r.lanes), num(r.lane_width),
        num(r.sidewalk_width), num(r.kerb_height), ring(r.centerline);
  }
  for (const auto& a : w.areas) num(a.id), num(static_cast<int>(a.surface)), ring(a.polygon.outer);
  for (const auto& x : w.crossings) {
    num(x.id), num(x.center.x()), num(x.center.y()), num(x.along.x()), num(x.length), num(x.width);
  }
  return s;
}

struct Bbox {
  Vec lo, hi;
};
Bbox BoxOf(const Ring& r) {
  Bbox b{r[0], r[0]};
  for (const Vec& p : r) b.lo = b.lo.cwiseMin(p), b.hi = b.hi.cwiseMax(p);
  return b;
}
bool BoxesMeet(const Bbox& a, const Bbox& b, double grow) {
  return a.lo.x() - grow <= b.hi.x() && b.lo.x() - grow <= a.hi.x() &&
         a.lo.y() - grow <= b.hi.y() && b.lo.y() - grow <= a.hi.y();
}

class CityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { city_ = new WorldDescription(GenerateCity(CityConfig{})); }
  static void TearDownTestSuite() { delete city_; }
  static const WorldDescription& city() { return *city_; }
  static WorldDescription* city_;
};
WorldDescription* CityTest::city_ = nullptr;

TEST(CityConfigTest, DefaultIsValidAndErrorsNameTheField) {
  EXPECT_EQ(Validate(CityConfig{}), "");
  CityConfig c;
  c.blocks_x = 1;
  EXPECT_EQ(Validate(c), "blocks_x = 1. Violated constraint: blocks_x >= 2");
  c = CityConfig{};
  c.kerb_max = 0.05;
  EXPECT_NE(Validate(c).find("kerb_max = 0.05"), std::string::npos) << Validate(c);
  c = CityConfig{};
  c.squares = 3;
  try {
    GenerateCity(c);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("squares = 3"), std::string::npos) << e.what();
  }
}

TEST(CityConfigTest, SameSeedSameCityOtherSeedOtherCity) {
  CityConfig c;
  const std::string a = Dump(GenerateCity(c));
  EXPECT_EQ(a, Dump(GenerateCity(c)));
  c.seed = 2;
  const std::string b = Dump(GenerateCity(c));
  EXPECT_NE(a, b);
  EXPECT_EQ(b, Dump(GenerateCity(c)));
}

TEST_F(CityTest, HasTheExpectedParts) {
  const auto& w = city();
  EXPECT_GT(w.buildings.size(), 100u);
  // 6 north–south and 5 east–west lines, one split by the park.
  EXPECT_EQ(w.roads.size(), 12u);
  int avenues = 0, grass = 0, gravel = 0, paving = 0, holes = 0, complex = 0, towers = 0;
  for (const auto& r : w.roads) {
    if (r.kind == RoadKind::kPrimary || r.kind == RoadKind::kSecondary) {
      ++avenues;
      EXPECT_EQ(r.lanes, 4);
    } else {
      EXPECT_EQ(r.kind, RoadKind::kResidential);
      EXPECT_EQ(r.lanes, 2);
    }
    EXPECT_GE(r.sidewalk_width, 2.0);
    EXPECT_LE(r.sidewalk_width, 4.0);
    EXPECT_GE(r.kerb_height, 0.10);
    EXPECT_LE(r.kerb_height, 0.15);
  }
  EXPECT_EQ(avenues, 2);
  for (const auto& a : w.areas) {
    grass += a.surface == Surface::kGrass;
    gravel += a.surface == Surface::kGravel;
    paving += a.surface == Surface::kPaving;
  }
  EXPECT_EQ(grass, 4);
  EXPECT_EQ(gravel, 1);
  EXPECT_EQ(paving, 2);
  for (const auto& b : w.buildings) {
    holes += !b.footprint.holes.empty();
    complex += b.footprint.outer.size() > 4;
    towers += b.height > 40.0;
    EXPECT_GE(b.height, 6.0);
    EXPECT_LE(b.height, 90.0);
  }
  EXPECT_GE(holes, 1);
  EXPECT_GE(complex, 10);
  EXPECT_GE(towers, 1);
  EXPECT_GT(w.crossings.size(), 50u);
  EXPECT_NEAR(w.georeference.latitude, 35.6812, 1e-12);
  EXPECT_NE(w.georeference.projection.find("+proj=tmerc"), std::string::npos);
}

TEST_F(CityTest, FootprintsAreValid) {
  for (const auto& b : city().buildings) {
    const auto& fp = b.footprint;
    ASSERT_GE(fp.outer.size(), 3u) << b.id;
    EXPECT_GT(geom::SignedArea(fp.outer), 20.0) << b.id;  // counter-clockwise, not tiny
    double hole_area = 0.0;
    for (const auto& h : fp.holes) {
      ASSERT_GE(h.size(), 3u);
      EXPECT_LT(geom::SignedArea(h), 0.0) << b.id;  // clockwise
      hole_area -= geom::SignedArea(h);
      for (const Vec& p : h) {
        EXPECT_TRUE(geom::PointInRing(p, fp.outer)) << b.id;
        EXPECT_GT(geom::PointRingBoundaryDistance(p, fp.outer), 1.0) << b.id;
      }
    }
    EXPECT_GT(geom::SignedArea(fp.outer) - hole_area, 20.0);
  }
}

TEST_F(CityTest, BuildingsAndAreasClearOfRoadBands) {
  const auto& w = city();
  auto check = [&](const Ring& ring, const std::string& what) {
    for (const auto& r : w.roads) {
      const double band = 0.5 * r.carriageway_width() + r.sidewalk_width;
      for (size_t i = 0; i + 1 < r.centerline.size(); ++i) {
        EXPECT_GE(geom::SegmentRingDistance(r.centerline[i], r.centerline[i + 1], ring), band)
            << what << " road " << r.id;
      }
    }
  };
  for (const auto& b : w.buildings) check(b.footprint.outer, "building " + std::to_string(b.id));
  for (const auto& a : w.areas) check(a.polygon.outer, "area " + std::to_string(a.id));
}

TEST_F(CityTest, BuildingsDoNotOverlap) {
  const auto& bs = city().buildings;
  std::vector<Bbox> boxes;
  for (const auto& b : bs) boxes.push_back(BoxOf(b.footprint.outer));
  for (size_t i = 0; i < bs.size(); ++i) {
    for (size_t j = i + 1; j < bs.size(); ++j) {
      if (!BoxesMeet(boxes[i], boxes[j], 0.5)) continue;
      EXPECT_GE(geom::RingRingDistance(bs[i].footprint.outer, bs[j].footprint.outer), 0.5)
          << bs[i].id << " " << bs[j].id;
    }
  }
}

TEST_F(CityTest, RoadNetworkIsConnectedAtSharedVertices) {
  const auto& roads = city().roads;
  std::vector<size_t> parent(roads.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](size_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (size_t a = 0; a < roads.size(); ++a) {
    EXPECT_GE(roads[a].centerline.size(), 2u);
    for (size_t b = a + 1; b < roads.size(); ++b) {
      for (const Vec& p : roads[a].centerline) {
        for (const Vec& q : roads[b].centerline) {
          if ((p - q).norm() < 0.5) parent[find(a)] = find(b);
        }
      }
    }
  }
  for (size_t a = 0; a < roads.size(); ++a) EXPECT_EQ(find(a), find(0)) << roads[a].id;
}

TEST_F(CityTest, CrossingsLieAcrossCarriagewaysAndIdsAreUnique) {
  const auto& w = city();
  for (const auto& x : w.crossings) {
    double best = 1e9;
    for (const auto& r : w.roads) {
      const double d = geom::PointPolylineDistance(x.center, r.centerline);
      if (d < best) best = d;
      if (d < 0.01) {
        EXPECT_NEAR(x.length, r.carriageway_width(), 1e-9);
      }
    }
    EXPECT_LT(best, 0.01);
    EXPECT_NEAR(x.along.norm(), 1.0, 1e-9);
  }
  std::vector<uint32_t> ids;
  for (const auto& b : w.buildings) ids.push_back(b.id);
  for (const auto& r : w.roads) ids.push_back(r.id);
  for (const auto& a : w.areas) ids.push_back(a.id);
  for (const auto& x : w.crossings) ids.push_back(x.id);
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(std::adjacent_find(ids.begin(), ids.end()), ids.end());
  EXPECT_GT(ids.front(), 0u);
}

TEST_F(CityTest, BoundsContainEverything) {
  const auto& w = city();
  auto inside = [&](const Vec& p) {
    return p.x() > w.min.x() && p.y() > w.min.y() && p.x() < w.max.x() && p.y() < w.max.y();
  };
  for (const auto& b : w.buildings) {
    for (const Vec& p : b.footprint.outer) EXPECT_TRUE(inside(p));
  }
  for (const auto& r : w.roads) {
    for (const Vec& p : r.centerline) EXPECT_TRUE(inside(p));
  }
}

TEST(CityConfigTest, SmallAndLargeGridsAreValidToo) {
  for (auto [bx, by] : {std::pair{2, 2}, std::pair{3, 2}, std::pair{8, 6}}) {
    CityConfig c;
    c.blocks_x = bx, c.blocks_y = by, c.seed = 7;
    const WorldDescription w = GenerateCity(c);
    EXPECT_FALSE(w.buildings.empty());
    for (const auto& b : w.buildings) {
      for (const auto& r : w.roads) {
        const double band = 0.5 * r.carriageway_width() + r.sidewalk_width;
        for (size_t i = 0; i + 1 < r.centerline.size(); ++i) {
          ASSERT_GE(
              geom::SegmentRingDistance(r.centerline[i], r.centerline[i + 1], b.footprint.outer),
              band);
        }
      }
    }
  }
}

}  // namespace
}  // namespace navgraph::sim
