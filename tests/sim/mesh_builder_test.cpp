// Tests of the world mesh (drivers/sim/mesh): the ground classes, kerbs, crossings,
// buildings and props are where the description puts them, as a ray caster sees them.
// Rays are cast with a brute-force Möller–Trumbore intersection (and a 2D bin grid for
// the many vertical rays), independent of the simulator's Embree caster.

#include "sim/mesh/mesh_builder.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <vector>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::sim {
namespace {

using msgs::PointLabel;
using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

constexpr uint16_t Lab(PointLabel l) { return static_cast<uint16_t>(l); }

struct Hit {
  double t = 0.0;
  size_t triangle = 0;
  Vec3 point = Vec3::Zero();
};

// Möller–Trumbore; front and back faces both count.
std::optional<double> Intersect(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b,
                                const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-14) return std::nullopt;
  const double inv = 1.0 / det;
  const Vec3 s = o - a;
  const double u = s.dot(p) * inv;
  if (u < -1e-9 || u > 1 + 1e-9) return std::nullopt;
  const Vec3 q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < -1e-9 || u + v > 1 + 1e-9) return std::nullopt;
  const double t = e2.dot(q) * inv;
  if (t <= 1e-9) return std::nullopt;
  return t;
}

Vec3 V(const WorldMesh& m, size_t tri, int k) {
  return m.vertices[m.triangles[tri][static_cast<size_t>(k)]].cast<double>();
}

Vec3 Normal(const WorldMesh& m, size_t tri) {
  return (V(m, tri, 1) - V(m, tri, 0)).cross(V(m, tri, 2) - V(m, tri, 0)).normalized();
}

std::optional<Hit> CastAll(const WorldMesh& m, const Vec3& o, const Vec3& d,
                           const std::vector<size_t>* candidates = nullptr) {
  std::optional<Hit> best;
  auto test = [&](size_t i) {
    if (auto t = Intersect(o, d, V(m, i, 0), V(m, i, 1), V(m, i, 2)))
      if (!best || *t < best->t) best = Hit{*t, i, o + *t * d};
  };
  if (candidates) {
    for (size_t i : *candidates) test(i);
  } else {
    for (size_t i = 0; i < m.size(); ++i) test(i);
  }
  return best;
}

// Vertical rays through a grid of 2D bins over the triangles' xy boxes.
class DownCaster {
 public:
  DownCaster(const WorldMesh& m, double bin) : m_(m), bin_(bin) {
    lo_ = Vec2(1e30, 1e30);
    Vec2 hi(-1e30, -1e30);
    for (const auto& v : m.vertices) {
      lo_ = lo_.cwiseMin(v.head<2>().cast<double>());
      hi = hi.cwiseMax(v.head<2>().cast<double>());
    }
    nx_ = static_cast<int>((hi.x() - lo_.x()) / bin_) + 1;
    ny_ = static_cast<int>((hi.y() - lo_.y()) / bin_) + 1;
    bins_.resize(static_cast<size_t>(nx_ * ny_));
    for (size_t t = 0; t < m.size(); ++t) {
      Vec2 a(1e30, 1e30), b(-1e30, -1e30);
      for (int k = 0; k < 3; ++k) {
        a = a.cwiseMin(V(m, t, k).head<2>());
        b = b.cwiseMax(V(m, t, k).head<2>());
      }
      if (b.x() - a.x() < 1e-9 || b.y() - a.y() < 1e-9) continue;  // vertical: never hit
      for (int j = Bin(a.y(), lo_.y()); j <= Bin(b.y(), lo_.y()); ++j)
        for (int i = Bin(a.x(), lo_.x()); i <= Bin(b.x(), lo_.x()); ++i)
          bins_[static_cast<size_t>(j * nx_ + i)].push_back(t);
    }
  }
  std::optional<Hit> Down(double x, double y, double from_z = 100.0) const {
    const int i = Bin(x, lo_.x()), j = Bin(y, lo_.y());
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return std::nullopt;
    return CastAll(m_, Vec3(x, y, from_z), Vec3(0, 0, -1),
                   &bins_[static_cast<size_t>(j * nx_ + i)]);
  }

 private:
  int Bin(double v, double lo) const { return static_cast<int>(std::floor((v - lo) / bin_)); }
  const WorldMesh& m_;
  double bin_;
  Vec2 lo_;
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<size_t>> bins_;
};

bool InsideRing(const std::vector<Vec2>& ring, const Vec2& p) {
  bool in = false;
  for (size_t i = 0, n = ring.size(); i < n; ++i) {
    const Vec2& a = ring[i];
    const Vec2& b = ring[(i + 1) % n];
    if ((a.y() <= p.y()) != (b.y() <= p.y()) &&
        p.x() < a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y()))
      in = !in;
  }
  return in;
}

bool InsidePolygon(const Polygon& poly, const Vec2& p) {
  bool in = InsideRing(poly.outer, p);
  for (const auto& h : poly.holes) in = in != InsideRing(h, p);
  return in;
}

std::vector<Vec2> Rect(double x0, double y0, double x1, double y1) {
  return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
}

Road MakeRoad(uint32_t id, std::vector<Vec2> line, double kerb = 0.12) {
  Road r;
  r.id = id;
  r.centerline = std::move(line);
  r.lanes = 2;
  r.lane_width = 3.0;  // carriageway half-width 3 m
  r.sidewalk_width = 2.0;
  r.kerb_height = kerb;
  return r;
}

Prop MakeProp(uint32_t id, PropKind kind, Vec2 at, std::array<double, 3> size,
              double heading = 0.0) {
  Prop p;
  p.id = id;
  p.kind = kind;
  p.position = at;
  p.heading = heading;
  p.base_z = 0.12;
  p.size = size;
  return p;
}

// A 120 m × 120 m quarter: an X junction at the origin (road 1 along x, road 2 along y), a
// T junction at (0, 40) (road 3 going east), a crossing over road 1 at x = -30, buildings
// east of road 2, a park and a gravel yard to the west, props.
WorldDescription SmallWorld() {
  WorldDescription w;
  w.name = "small";
  w.min = Vec2(-60, -60);
  w.max = Vec2(60, 60);
  w.roads.push_back(MakeRoad(1, {{-60, 0}, {60, 0}}, 0.12));
  w.roads.push_back(MakeRoad(2, {{0, -60}, {0, 10}, {0, 60}}, 0.15));
  w.roads.push_back(MakeRoad(3, {{0, 40}, {60, 40}}, 0.12));
  Building a;  // given clockwise on purpose: the builder must turn it
  a.id = 100;
  a.footprint.outer = Rect(10, 10, 30, 25);
  std::reverse(a.footprint.outer.begin(), a.footprint.outer.end());
  a.height = 12.0;
  w.buildings.push_back(a);
  Building b;  // a courtyard building
  b.id = 101;
  b.footprint.outer = Rect(10, -35, 40, -10);
  auto hole = Rect(18, -28, 32, -17);
  std::reverse(hole.begin(), hole.end());
  b.footprint.holes.push_back(hole);
  b.height = 7.0;
  w.buildings.push_back(b);
  Area park;
  park.id = 200;
  park.polygon.outer = Rect(-50, 10, -10, 50);
  park.surface = Surface::kGrass;
  w.areas.push_back(park);
  Area yard;
  yard.id = 201;
  yard.polygon.outer = Rect(-50, -50, -10, -10);
  yard.surface = Surface::kGravel;
  w.areas.push_back(yard);
  Crossing x;
  x.id = 300;
  x.center = Vec2(-30, 0);
  x.along = Vec2(0, 1);
  x.length = 6.0;
  x.width = 3.0;
  w.crossings.push_back(x);
  w.props.push_back(MakeProp(400, PropKind::kTree, {20, 4.0}, {6.0, 0.2, 1.5}));
  w.props.push_back(MakeProp(401, PropKind::kPole, {40, 4.0}, {6.0, 0.08, 0}));
  w.props.push_back(MakeProp(402, PropKind::kBollard, {45, -4.0}, {0.9, 0.1, 0}));
  w.props.push_back(MakeProp(403, PropKind::kBench, {50, 4.2}, {1.8, 0.6, 0.85}));
  Prop car = MakeProp(404, PropKind::kParkedCar, {-45, -2.0}, {4.4, 1.8, 1.5});
  car.base_z = 0.0;
  w.props.push_back(car);
  return w;
}

class SmallWorldTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    world_ = new WorldDescription(SmallWorld());
    mesh_ = new WorldMesh(BuildWorldMesh(*world_, config_));
    down_ = new DownCaster(*mesh_, 2.0);
  }
  static void TearDownTestSuite() {
    delete down_;
    delete mesh_;
    delete world_;
  }
  static Hit Down(double x, double y) {
    auto h = down_->Down(x, y);
    EXPECT_TRUE(h.has_value()) << "no hit at (" << x << ", " << y << ")";
    return h.value_or(Hit{});
  }
  static uint16_t LabelOf(const Hit& h) { return mesh_->label[h.triangle]; }
  static inline MeshConfig config_;
  static inline WorldDescription* world_ = nullptr;
  static inline WorldMesh* mesh_ = nullptr;
  static inline DownCaster* down_ = nullptr;
};

TEST_F(SmallWorldTest, RoadCenterlineIsAsphaltAtZero) {
  for (double x = -59.7; x < 60; x += 0.61) {
    if (std::abs(x + 30) < 2) continue;  // the crossing
    const Hit h = Down(x, 0.013);
    EXPECT_EQ(LabelOf(h), Lab(PointLabel::kRoad)) << "x = " << x;
    EXPECT_NEAR(h.point.z(), 0.0, 1e-6);
    EXPECT_EQ(mesh_->material[h.triangle], Material::kAsphalt);
  }
  const Hit h = Down(0.013, -20);
  EXPECT_EQ(LabelOf(h), Lab(PointLabel::kRoad));
  EXPECT_EQ(mesh_->instance[h.triangle], 2u);
}

TEST_F(SmallWorldTest, SidewalkBandIsRaisedByTheKerb) {
  for (double x = -59.7; x < 60; x += 0.61) {
    if (std::abs(x) < 6.5 || std::abs(x + 30) < 2.5) continue;  // junction, dropped kerb
    for (double y : {-4.0, 4.0, 3.3, -4.7}) {
      const Hit h = Down(x, y);
      if (LabelOf(h) == Lab(PointLabel::kBench) || LabelOf(h) == Lab(PointLabel::kVegetation) ||
          LabelOf(h) == Lab(PointLabel::kPole) || LabelOf(h) == Lab(PointLabel::kBollard) ||
          LabelOf(h) == Lab(PointLabel::kTrunk))
        continue;
      EXPECT_EQ(LabelOf(h), Lab(PointLabel::kSidewalk)) << x << ", " << y;
      EXPECT_NEAR(h.point.z(), 0.12, 1e-6) << x << ", " << y;
      EXPECT_EQ(mesh_->material[h.triangle], Material::kPaving);
    }
  }
  // Road 2's kerb is 0.15 m.
  const Hit h = Down(4.0, -50);
  EXPECT_EQ(LabelOf(h), Lab(PointLabel::kSidewalk));
  EXPECT_NEAR(h.point.z(), 0.15, 1e-6);
  // Beyond the band: plain ground at z = 0.
  const Hit g = Down(50, -5.5);
  EXPECT_EQ(LabelOf(g), Lab(PointLabel::kGround));
  EXPECT_NEAR(g.point.z(), 0.0, 1e-6);
}

TEST_F(SmallWorldTest, HorizontalRayAboveTheRoadHitsTheKerbAtTheCarriagewayEdge) {
  const double cell = config_.ground_cell;
  for (double x : {-55.3, -12.1, 8.7, 33.3, 52.9}) {
    for (double dir : {1.0, -1.0}) {
      const auto h = CastAll(*mesh_, Vec3(x, 0, 0.05), Vec3(0, dir, 0));
      ASSERT_TRUE(h.has_value()) << x;
      EXPECT_EQ(mesh_->label[h->triangle], Lab(PointLabel::kCurb)) << x;
      EXPECT_EQ(mesh_->material[h->triangle], Material::kConcrete);
      EXPECT_EQ(mesh_->instance[h->triangle], 1u);
      EXPECT_NEAR(std::abs(h->point.y()), 3.0, cell) << x;
      // The kerb faces the road (the ray comes against its front).
      EXPECT_LT(Normal(*mesh_, h->triangle).dot(Vec3(0, dir, 0)), -0.99);
    }
  }
  // A ray above the kerb passes over it.
  const auto over = CastAll(*mesh_, Vec3(-55.3, 0, 0.2), Vec3(0, 1, 0));
  EXPECT_FALSE(over.has_value() && mesh_->label[over->triangle] == Lab(PointLabel::kCurb));
}

TEST_F(SmallWorldTest, AreasHaveTheirSurfaces) {
  for (double x = -48.9; x < -11; x += 3.7) {
    for (double y = 11.3; y < 49; y += 3.7) {
      const Hit h = Down(x, y);
      EXPECT_EQ(LabelOf(h), Lab(PointLabel::kGrass));
      EXPECT_EQ(mesh_->material[h.triangle], Material::kGrass);
      EXPECT_EQ(mesh_->instance[h.triangle], 200u);
      const Hit g = Down(x, -y);
      EXPECT_EQ(LabelOf(g), Lab(PointLabel::kGravel));
      EXPECT_EQ(mesh_->material[g.triangle], Material::kGravel);
    }
  }
}

TEST_F(SmallWorldTest, CrossingAlternatesPaintAndAsphalt) {
  // Stripes start with paint at y = -3 (the crossing's end): stripe k covers
  // [-3 + 0.5k, -2.5 + 0.5k), paint for even k.
  for (int k = 0; k < 12; ++k) {
    const double y = -3.0 + 0.25 + 0.5 * k;
    for (double x : {-31.2, -30.0, -28.8}) {
      const Hit h = Down(x, y);
      EXPECT_NEAR(h.point.z(), 0.0, 1e-6);
      if (k % 2 == 0) {
        EXPECT_EQ(LabelOf(h), Lab(PointLabel::kCrossing)) << k;
        EXPECT_EQ(mesh_->material[h.triangle], Material::kPaint);
        EXPECT_EQ(mesh_->instance[h.triangle], 300u);
      } else {
        EXPECT_EQ(LabelOf(h), Lab(PointLabel::kRoad)) << k;
        EXPECT_EQ(mesh_->material[h.triangle], Material::kAsphalt);
      }
    }
  }
  // Outside the crossing's width the road is plain asphalt.
  EXPECT_EQ(LabelOf(Down(-27.0, -2.75)), Lab(PointLabel::kRoad));
  // The dropped kerb: the sidewalk within the crossing's width is flush with the road, and a
  // low ray walks from the road over it without meeting a kerb.
  for (double y : {3.5, 4.5, -3.5, -4.5}) {
    const Hit h = Down(-30.0, y);
    EXPECT_EQ(LabelOf(h), Lab(PointLabel::kSidewalk));
    EXPECT_NEAR(h.point.z(), 0.0, 1e-6);
  }
  for (double dir : {1.0, -1.0}) {
    const auto h = CastAll(*mesh_, Vec3(-30, 0, 0.05), Vec3(0, dir, 0));
    if (h) {
      EXPECT_GT(std::abs(h->point.y()), 5.0);
    }
  }
}

TEST_F(SmallWorldTest, WallsAreAtTheFootprintWithTheBuildingsInstance) {
  struct Case {
    Vec3 origin, dir;
    double expect;  // the coordinate along dir's axis where the wall is
    uint32_t id;
  };
  const std::vector<Case> cases = {
      {{20, 5, 1.5}, {0, 1, 0}, 10.0, 100},    {{20, 35, 1.5}, {0, -1, 0}, 25.0, 100},
      {{5, 17, 1.5}, {1, 0, 0}, 10.0, 100},    {{45, 17, 1.5}, {-1, 0, 0}, 30.0, 100},
      {{25, -5, 1.5}, {0, -1, 0}, -10.0, 101}, {{25, -22, 1.5}, {0, 1, 0}, -17.0, 101},
      {{25, -22, 1.5}, {1, 0, 0}, 32.0, 101},
  };
  for (const Case& c : cases) {
    const auto h = CastAll(*mesh_, c.origin, c.dir);
    ASSERT_TRUE(h.has_value());
    EXPECT_EQ(mesh_->label[h->triangle], Lab(PointLabel::kBuilding));
    EXPECT_EQ(mesh_->instance[h->triangle], c.id);
    const double along = h->point.dot(c.dir.cwiseAbs());
    EXPECT_NEAR(along, c.expect, 1e-4);
    EXPECT_LT(Normal(*mesh_, h->triangle).dot(c.dir), -0.99) << "the wall faces the ray";
  }
  // A window: 1.7 m is within the band of the ground floor (1.0–2.4); the middle of the
  // 20 m wall of building 100 (7 windows of 1.5 m at a 2.5 m pitch, centred: 9.25–10.75 m) is
  // glass.
  const auto glass = CastAll(*mesh_, Vec3(20, 5, 1.7), Vec3(0, 1, 0));
  ASSERT_TRUE(glass.has_value());
  EXPECT_EQ(mesh_->material[glass->triangle], Material::kGlass);
  const auto facade = CastAll(*mesh_, Vec3(20, 5, 0.5), Vec3(0, 1, 0));
  ASSERT_TRUE(facade.has_value());
  EXPECT_EQ(mesh_->material[facade->triangle], Material::kFacade);
  // The roof.
  const Hit roof = Down(20, 17);
  EXPECT_EQ(LabelOf(roof), Lab(PointLabel::kBuilding));
  EXPECT_NEAR(roof.point.z(), 12.0, 1e-5);
  // The courtyard is open ground.
  const Hit court = Down(25, -22);
  EXPECT_EQ(LabelOf(court), Lab(PointLabel::kGround));
}

TEST_F(SmallWorldTest, WallNormalsPointAwayFromTheFootprint) {
  size_t walls = 0;
  for (size_t t = 0; t < mesh_->size(); ++t) {
    if (mesh_->label[t] != Lab(PointLabel::kBuilding)) continue;
    const Vec3 n = Normal(*mesh_, t);
    if (std::abs(n.z()) > 0.5) continue;  // roofs
    ++walls;
    const Vec3 c = (V(*mesh_, t, 0) + V(*mesh_, t, 1) + V(*mesh_, t, 2)) / 3;
    const Building& b = mesh_->instance[t] == 100u ? world_->buildings[0] : world_->buildings[1];
    EXPECT_FALSE(InsidePolygon(b.footprint, (c + 0.05 * n).head<2>())) << t;
    EXPECT_TRUE(InsidePolygon(b.footprint, (c - 0.05 * n).head<2>())) << t;
  }
  EXPECT_GT(walls, 40u);
}

TEST_F(SmallWorldTest, JunctionsHaveNoSidewalkOnTheCarriagewayAndNoHoles) {
  for (const Vec2& centre : {Vec2(0, 0), Vec2(0, 40)}) {
    for (double dx = -2.9; dx <= 2.9; dx += 0.29) {
      for (double dy = -2.9; dy <= 2.9; dy += 0.29) {
        const Hit h = Down(centre.x() + dx, centre.y() + dy);
        EXPECT_EQ(LabelOf(h), Lab(PointLabel::kRoad))
            << centre.transpose() << " " << dx << " " << dy;
        EXPECT_NEAR(h.point.z(), 0.0, 1e-6);
      }
    }
  }
  // The mouth of the T junction: road 3's carriageway cuts through road 2's east sidewalk.
  EXPECT_EQ(LabelOf(Down(4.0, 40.5)), Lab(PointLabel::kRoad));
  EXPECT_EQ(LabelOf(Down(4.0, 44.0)), Lab(PointLabel::kSidewalk));
  EXPECT_EQ(LabelOf(Down(4.0, 46.0)), Lab(PointLabel::kSidewalk));
  EXPECT_EQ(LabelOf(Down(10.0, 46.0)), Lab(PointLabel::kGround));
  // The corners of the X junction: where two bands meet, the higher kerb (road 2's).
  const Hit corner = Down(4.0, 4.0);
  EXPECT_EQ(LabelOf(corner), Lab(PointLabel::kSidewalk));
  EXPECT_NEAR(corner.point.z(), 0.15, 1e-6);
  EXPECT_EQ(LabelOf(Down(3.5, 1.0)), Lab(PointLabel::kRoad));
  // The west side of road 2 at the T keeps its sidewalk.
  EXPECT_EQ(LabelOf(Down(-4.0, 40.0)), Lab(PointLabel::kSidewalk));
  // Every vertical ray over the whole world hits something.
  size_t misses = 0, rays = 0;
  for (double y = -59.93; y < 60; y += 0.37) {
    for (double x = -59.91; x < 60; x += 0.37) {
      ++rays;
      if (!down_->Down(x, y)) ++misses;
    }
  }
  EXPECT_EQ(misses, 0u) << "of " << rays;
}

TEST_F(SmallWorldTest, PropsAreWhereThePropsAre) {
  // Tree at (20, 4): crown top at 0.12 + 6 m, trunk seen from the side at 1 m.
  const Hit crown = Down(20, 4);
  EXPECT_EQ(LabelOf(crown), Lab(PointLabel::kVegetation));
  EXPECT_EQ(mesh_->instance[crown.triangle], 400u);
  EXPECT_NEAR(crown.point.z(), 6.12, 0.05);
  auto side = [&](const Vec2& at, double z) {
    return CastAll(*mesh_, Vec3(at.x() - 3, at.y(), z), Vec3(1, 0, 0));
  };
  auto trunk = side({20, 4}, 1.0);
  ASSERT_TRUE(trunk.has_value());
  EXPECT_EQ(mesh_->label[trunk->triangle], Lab(PointLabel::kTrunk));
  EXPECT_EQ(mesh_->material[trunk->triangle], Material::kBark);
  EXPECT_NEAR(trunk->point.x(), 20 - 0.2, 0.02);
  auto pole = side({40, 4}, 2.0);
  ASSERT_TRUE(pole.has_value());
  EXPECT_EQ(mesh_->label[pole->triangle], Lab(PointLabel::kPole));
  EXPECT_EQ(mesh_->instance[pole->triangle], 401u);
  EXPECT_NEAR(pole->point.x(), 40 - 0.08, 0.01);
  auto bollard = side({45, -4}, 0.5);
  ASSERT_TRUE(bollard.has_value());
  EXPECT_EQ(mesh_->label[bollard->triangle], Lab(PointLabel::kBollard));
  EXPECT_NEAR(bollard->point.x(), 45 - 0.1, 0.01);
  const auto above = side({45, -4}, 1.2);  // the bollard's top is at 1.02 m
  EXPECT_FALSE(above.has_value() && mesh_->label[above->triangle] == Lab(PointLabel::kBollard));
  const Hit seat = Down(50, 4.3);
  EXPECT_EQ(LabelOf(seat), Lab(PointLabel::kBench));
  EXPECT_EQ(mesh_->material[seat.triangle], Material::kWood);
  EXPECT_NEAR(seat.point.z(), 0.12 + 0.45, 1e-4);
  // The car: body at 0.6 m, glass cabin at 1.2 m, roof at 1.5 m.
  auto body = side({-45, -2}, 0.6);
  ASSERT_TRUE(body.has_value());
  EXPECT_EQ(mesh_->label[body->triangle], Lab(PointLabel::kVehicle));
  EXPECT_EQ(mesh_->material[body->triangle], Material::kCarPaint);
  EXPECT_NEAR(body->point.x(), -45 - 2.2, 1e-3);
  auto cabin = CastAll(*mesh_, Vec3(-45.1, -6, 1.2), Vec3(0, 1, 0));
  ASSERT_TRUE(cabin.has_value());
  EXPECT_EQ(mesh_->label[cabin->triangle], Lab(PointLabel::kVehicle));
  EXPECT_EQ(mesh_->material[cabin->triangle], Material::kGlass);
  const Hit roof = Down(-45.1, -2);
  EXPECT_EQ(LabelOf(roof), Lab(PointLabel::kVehicle));
  EXPECT_NEAR(roof.point.z(), 1.5, 1e-4);
}

TEST(GroundElevation, AtKerbHeightTheSidewalksBackEdgeIsFlush) {
  // Kerb faces along road 1's back edges (|y| = 5) that span x = 8.
  auto back_kerbs = [](const WorldMesh& m) {
    size_t n = 0;
    for (size_t t = 0; t < m.size(); ++t) {
      double lo = 1e9, hi = -1e9, y = 0;
      for (int k = 0; k < 3; ++k) {
        lo = std::min(lo, V(m, t, k).x());
        hi = std::max(hi, V(m, t, k).x());
        y += V(m, t, k).y() / 3;
      }
      if (m.label[t] == Lab(PointLabel::kCurb) && std::abs(std::abs(y) - 5.0) < 0.2 && lo <= 8 &&
          hi >= 8)
        ++n;
    }
    return n;
  };
  const WorldDescription w = SmallWorld();
  MeshConfig raised;
  raised.ground_elevation = 0.12;
  const WorldMesh flat = BuildWorldMesh(w), level = BuildWorldMesh(w, raised);
  EXPECT_GT(back_kerbs(flat), 0u);
  EXPECT_EQ(back_kerbs(level), 0u);
  const DownCaster down(level, 2.0);
  EXPECT_NEAR(down.Down(50, -5.5)->point.z(), 0.12, 1e-6);
  // The front kerb is still there.
  const auto h = CastAll(level, Vec3(8.7, 0, 0.05), Vec3(0, 1, 0));
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(level.label[h->triangle], Lab(PointLabel::kCurb));
  EXPECT_NEAR(h->point.y(), 3.0, 0.2);
}

// Edges of a mesh by exact vertex positions: closed iff every directed edge has its reverse.
bool Closed(const WorldMesh& m) {
  std::map<std::array<float, 6>, int> edges;
  for (size_t t = 0; t < m.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const auto& a = m.vertices[m.triangles[t][static_cast<size_t>(k)]];
      const auto& b = m.vertices[m.triangles[t][static_cast<size_t>((k + 1) % 3)]];
      ++edges[{a.x(), a.y(), a.z(), b.x(), b.y(), b.z()}];
    }
  }
  for (const auto& [e, n] : edges) {
    if (n != 1) return false;
    if (!edges.count({e[3], e[4], e[5], e[0], e[1], e[2]})) return false;
  }
  return true;
}

double Volume(const WorldMesh& m) {
  double v = 0.0;
  for (size_t t = 0; t < m.size(); ++t) v += V(m, t, 0).dot(V(m, t, 1).cross(V(m, t, 2))) / 6;
  return v;
}

TEST(UnitShapes, ClosedOutwardAndOfTheRightExtents) {
  const ShapeTransform t = PlaceShape({1, 2, 3}, 0.0f, {2, 3, 4});
  for (int shape = 0; shape < 3; ++shape) {
    WorldMesh m;
    if (shape == 0) AddBox(m, t, 7, 9, Material::kMetal);
    if (shape == 1) AddCylinder(m, t, 7, 9, Material::kMetal, 12);
    if (shape == 2) AddSphere(m, t, 7, 9, Material::kMetal, 2);
    EXPECT_EQ(m.size(), shape == 0 ? 12u : shape == 1 ? 48u : 320u);
    EXPECT_TRUE(Closed(m)) << shape;
    Eigen::Vector3f lo = m.vertices[0], hi = m.vertices[0];
    for (const auto& v : m.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    EXPECT_NEAR(lo.z(), 1.0, 1e-5);
    EXPECT_NEAR(hi.z(), 5.0, 1e-5);
    EXPECT_NEAR(lo.x(), 0.0, shape == 2 ? 0.02 : 1e-5);
    EXPECT_NEAR(hi.x(), 2.0, 1e-5);
    EXPECT_NEAR(hi.y(), 3.5, shape == 0 ? 1e-5 : 0.05);
    // Outward faces: a positive enclosed volume close to the solid's.
    const double expect = shape == 0   ? 24.0
                          : shape == 1 ? std::numbers::pi * 1.0 * 1.5 * 4
                                       : 4.0 / 3 * std::numbers::pi * 3;
    EXPECT_NEAR(Volume(m), expect, 0.06 * expect) << shape;
    for (size_t f = 0; f < m.size(); ++f) {
      const Vec3 c = (V(m, f, 0) + V(m, f, 1) + V(m, f, 2)) / 3;
      EXPECT_GT(Normal(m, f).dot(c - Vec3(1, 2, 3)), 0.0) << shape << " " << f;
    }
    EXPECT_TRUE(std::all_of(m.label.begin(), m.label.end(), [](uint16_t l) { return l == 7; }));
    EXPECT_TRUE(
        std::all_of(m.instance.begin(), m.instance.end(), [](uint32_t i) { return i == 9; }));
  }
  // A mirroring transform keeps the faces outward.
  ShapeTransform mirror = t;
  mirror.col(0) *= -1.f;
  WorldMesh m;
  AddBox(m, mirror, 7, 9, Material::kMetal);
  EXPECT_NEAR(Volume(m), 24.0, 1e-3);
  // Turned by the heading: a 4 × 1 box turned by 90° spans 1 in x and 4 in y.
  WorldMesh turned;
  AddBox(turned, PlaceShape({0, 0, 0}, static_cast<float>(std::numbers::pi / 2), {4, 1, 1}), 1, 1,
         Material::kMetal);
  float max_x = 0, max_y = 0;
  for (const auto& v : turned.vertices) {
    max_x = std::max(max_x, v.x());
    max_y = std::max(max_y, v.y());
  }
  EXPECT_NEAR(max_x, 0.5, 1e-5);
  EXPECT_NEAR(max_y, 2.0, 1e-5);
}

TEST(Props, EveryKindIsClosedPartsWithItsLabels) {
  for (PropKind kind : {PropKind::kTree, PropKind::kPole, PropKind::kBollard, PropKind::kBench,
                        PropKind::kParkedCar}) {
    WorldMesh m;
    Prop p = MakeProp(77, kind, {3, 4}, {0, 0, 0}, 0.3);  // typical sizes
    AddProp(m, p);
    ASSERT_GT(m.size(), 0u);
    EXPECT_GT(Volume(m), 0.0);
    for (size_t t = 0; t < m.size(); ++t) {
      EXPECT_EQ(m.instance[t], 77u);
      const auto& v = m.vertices[m.triangles[t][0]];
      EXPECT_LT((v.head<2>().cast<double>() - Vec2(3, 4)).norm(), 3.0);
      EXPECT_GE(v.z(), 0.12f - 1e-5f);
    }
    std::map<uint16_t, int> labels;
    for (uint16_t l : m.label) ++labels[l];
    switch (kind) {
      case PropKind::kTree:
        EXPECT_GT(labels[Lab(PointLabel::kTrunk)], 0);
        EXPECT_GT(labels[Lab(PointLabel::kVegetation)], 0);
        EXPECT_EQ(labels.size(), 2u);
        break;
      case PropKind::kPole:
        EXPECT_EQ(labels.size(), 1u);
        EXPECT_GT(labels[Lab(PointLabel::kPole)], 0);
        break;
      case PropKind::kBollard:
        EXPECT_EQ(labels.size(), 1u);
        EXPECT_GT(labels[Lab(PointLabel::kBollard)], 0);
        break;
      case PropKind::kBench:
        EXPECT_EQ(labels.size(), 1u);
        EXPECT_GT(labels[Lab(PointLabel::kBench)], 0);
        break;
      case PropKind::kParkedCar:
        EXPECT_EQ(labels.size(), 1u);
        EXPECT_GT(labels[Lab(PointLabel::kVehicle)], 0);
        EXPECT_TRUE(std::count(m.material.begin(), m.material.end(), Material::kGlass) > 0);
        break;
    }
  }
}

// OpenStreetMap-like input: a diagonal road, the same way twice, a way reversed, one with
// repeated points, a one-point way, a way leaving the world, a bow-tie building and an
// area overlapping the roads.
WorldDescription MessyWorld() {
  WorldDescription w;
  w.min = Vec2(0, 0);
  w.max = Vec2(80, 70);
  const double a = 0.5236;  // 30°
  const Vec2 d(std::cos(a), std::sin(a));
  w.roads.push_back(MakeRoad(1, {Vec2(5, 5), Vec2(5, 5) + 80 * d}));
  w.roads.push_back(MakeRoad(2, {Vec2(5, 5), Vec2(5, 5) + 80 * d}));          // duplicate
  w.roads.push_back(MakeRoad(3, {Vec2(5, 5) + 80 * d, Vec2(5, 5)}, 0.15));    // reversed
  w.roads.push_back(MakeRoad(4, {{40, -10}, {40, 30}, {40, 30}, {41, 80}}));  // repeated point
  w.roads.push_back(MakeRoad(5, {{60, 10}}));                                 // one point
  w.roads.push_back(MakeRoad(6, {{-20, 60}, {100, 60}}));                     // leaves the world
  Road footway = MakeRoad(7, {{10, 40}, {30, 45}});
  footway.kind = RoadKind::kPedestrian;
  footway.lanes = 1;
  footway.lane_width = 2.0;
  footway.sidewalk_width = 0.0;
  w.roads.push_back(footway);
  Building bow;
  bow.id = 50;
  bow.footprint.outer = {{60, 20}, {70, 30}, {70, 20}, {60, 30}};  // self-crossing
  bow.height = 9;
  w.buildings.push_back(bow);
  Building ell;  // concave, turned by 30°: triangulated
  ell.id = 52;
  for (const Vec2& q : std::vector<Vec2>{{0, 0}, {12, 0}, {12, 4}, {4, 4}, {4, 10}, {0, 10}})
    ell.footprint.outer.push_back(Vec2(55, 40) + Eigen::Rotation2Dd(a).toRotationMatrix() * q);
  ell.height = 15;
  w.buildings.push_back(ell);
  Building sliver;
  sliver.id = 51;
  sliver.footprint.outer = {{20, 20}, {20, 20}, {25, 20.01}};  // degenerate
  w.buildings.push_back(sliver);
  Area park;
  park.id = 60;
  park.polygon.outer = Rect(30, 0, 55, 25);  // over road 4 and the diagonal
  park.surface = Surface::kGrass;
  w.areas.push_back(park);
  Crossing x;
  x.id = 70;
  x.center = Vec2(5, 5) + 30 * d;
  x.along = Vec2(-d.y(), d.x());
  x.length = 6;
  x.width = 3;
  w.crossings.push_back(x);
  Crossing zero;  // degenerate: no direction
  zero.id = 71;
  zero.along = Vec2::Zero();
  w.crossings.push_back(zero);
  return w;
}

TEST(MessyWorld, OverlappingWaysStayConsistent) {
  const WorldDescription w = MessyWorld();
  WorldMesh m;
  ASSERT_NO_THROW(m = BuildWorldMesh(w));
  ASSERT_GT(m.size(), 0u);
  EXPECT_EQ(m.label.size(), m.size());
  EXPECT_EQ(m.instance.size(), m.size());
  EXPECT_EQ(m.material.size(), m.size());
  for (const auto& t : m.triangles)
    for (uint32_t i : t) ASSERT_LT(i, m.vertices.size());
  for (const auto& v : m.vertices) ASSERT_TRUE(v.allFinite());
  const DownCaster down(m, 2.0);
  size_t misses = 0;
  for (double y = 0.11; y < 70; y += 0.31)
    for (double x = 0.07; x < 80; x += 0.31)
      if (!down.Down(x, y)) ++misses;
  EXPECT_EQ(misses, 0u);
  // On every carriageway (away from its edge by a cell) the ground is road or paint at 0.
  const double cell = MeshConfig{}.ground_cell;
  std::mt19937_64 rng(7);
  auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
  };
  int checked = 0;
  for (int k = 0; k < 4000; ++k) {
    const Vec2 p(uniform(0, 80), uniform(0, 70));
    bool on_road = false, near_edge = false;
    for (const Road& r : w.roads) {
      if (r.kind == RoadKind::kPedestrian) continue;
      for (size_t s = 0; s + 1 < r.centerline.size(); ++s) {
        const Vec2 a = r.centerline[s], b = r.centerline[s + 1];
        const double t =
            std::clamp((p - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-12), 0.0, 1.0);
        const double dist = (a + t * (b - a) - p).norm();
        if (dist <= 3.0 - cell) on_road = true;
        if (std::abs(dist - 3.0) < cell) near_edge = true;
      }
    }
    if (!on_road || near_edge) continue;
    if (std::abs(p.x() - 60) < 5.5 && std::abs(p.y() - 10) < 5.5) continue;  // the point road
    const auto h = down.Down(p.x(), p.y());
    ASSERT_TRUE(h.has_value());
    const uint16_t l = m.label[h->triangle];
    EXPECT_TRUE(l == Lab(PointLabel::kRoad) || l == Lab(PointLabel::kCrossing))
        << p.transpose() << " label " << l;
    EXPECT_NEAR(h->point.z(), 0.0, 1e-6);
    ++checked;
  }
  EXPECT_GT(checked, 500);
  // The duplicated and reversed diagonal: the band's kerb is the highest of the copies
  // (0.15 m), the carriageway belongs to the first way (id 1).
  const double a = 0.5236;
  const Vec2 d(std::cos(a), std::sin(a)), n(-d.y(), d.x());
  const Vec2 on_band = Vec2(5, 5) + 15 * d + 4.0 * n;
  const auto band = down.Down(on_band.x(), on_band.y());
  ASSERT_TRUE(band.has_value());
  EXPECT_EQ(m.label[band->triangle], Lab(PointLabel::kSidewalk));
  EXPECT_NEAR(band->point.z(), 0.15, 1e-6);
  const Vec2 centre = Vec2(5, 5) + 15 * d;
  EXPECT_EQ(m.instance[down.Down(centre.x(), centre.y())->triangle], 1u);
  // The diagonal's kerb is a staircase: a low ray across the road meets it within a cell
  // (of the diagonal) of the carriageway edge.
  const Vec3 o(centre.x(), centre.y(), 0.05);
  const auto kerb = CastAll(m, o, Vec3(n.x(), n.y(), 0));
  ASSERT_TRUE(kerb.has_value());
  EXPECT_EQ(m.label[kerb->triangle], Lab(PointLabel::kCurb));
  EXPECT_NEAR(kerb->t, 3.0, cell * std::sqrt(2.0));
  // Roofs: the bow-tie's from the raster (its two lobes), the L's triangulated (4 triangles,
  // none over its notch).
  const auto lobe = down.Down(61.5, 25);
  ASSERT_TRUE(lobe.has_value());
  EXPECT_EQ(m.label[lobe->triangle], Lab(PointLabel::kBuilding));
  EXPECT_NEAR(lobe->point.z(), 9.0, 1e-5);
  const auto between = down.Down(65, 21);
  ASSERT_TRUE(between.has_value());
  EXPECT_NEAR(between->point.z(), 0.0, 1e-6);
  const Eigen::Matrix2d rot = Eigen::Rotation2Dd(a).toRotationMatrix();
  const Vec2 in_ell = Vec2(55, 40) + rot * Vec2(2, 8), notch = Vec2(55, 40) + rot * Vec2(8, 8);
  const auto ell_roof = down.Down(in_ell.x(), in_ell.y());
  ASSERT_TRUE(ell_roof.has_value());
  EXPECT_EQ(m.instance[ell_roof->triangle], 52u);
  EXPECT_NEAR(ell_roof->point.z(), 15.0, 1e-5);
  const auto in_notch = down.Down(notch.x(), notch.y());
  ASSERT_TRUE(in_notch.has_value());
  EXPECT_NE(m.instance[in_notch->triangle], 52u);
  size_t ell_roof_triangles = 0;
  for (size_t t = 0; t < m.size(); ++t)
    if (m.instance[t] == 52u && Normal(m, t).z() > 0.99) ++ell_roof_triangles;
  EXPECT_EQ(ell_roof_triangles, 4u);
  // The footway is paved and flush.
  const auto path = down.Down(20, 42.5);
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(m.label[path->triangle], Lab(PointLabel::kSidewalk));
  EXPECT_NEAR(path->point.z(), 0.0, 1e-6);
  // Deterministic: the same input, the same mesh.
  const WorldMesh again = BuildWorldMesh(w);
  EXPECT_EQ(again.vertices, m.vertices);
  EXPECT_EQ(again.label, m.label);
  EXPECT_EQ(again.instance, m.instance);
}

TEST(Config, DefaultIsValidAndBadValuesNameTheirField) {
  EXPECT_EQ(Validate(MeshConfig{}), "");
  MeshConfig c;
  c.ground_cell = -1;
  EXPECT_EQ(Validate(c), "ground_cell = -1. Violated constraint: 0 < ground_cell <= 2");
  c = MeshConfig{};
  c.window_top = 3.5;
  EXPECT_NE(Validate(c).find("window_top"), std::string::npos);
  c = MeshConfig{};
  c.cylinder_sides = 2;
  EXPECT_NE(Validate(c).find("cylinder_sides"), std::string::npos);
  c = MeshConfig{};
  c.tile_cells = 4;
  EXPECT_NE(Validate(c).find("tile_cells"), std::string::npos);
  c.tile_cells = 16;
  EXPECT_EQ(Validate(c), "");
  c.ground_cell = std::nan("");
  try {
    BuildWorldMesh(SmallWorld(), c);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ground_cell"), std::string::npos);
  }
}

TEST(Config, BadDescriptionsAreErrorsNotCrashes) {
  WorldDescription w = SmallWorld();
  w.max = w.min;
  EXPECT_THROW(BuildWorldMesh(w), std::invalid_argument);
  w = SmallWorld();
  w.roads[1].centerline[1].x() = std::nan("");
  try {
    BuildWorldMesh(w);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("roads[1]"), std::string::npos) << e.what();
  }
  w = SmallWorld();
  w.min = Vec2(-1e6, -1e6);
  w.max = Vec2(1e6, 1e6);
  EXPECT_THROW(BuildWorldMesh(w), std::invalid_argument);  // too many cells
}

TEST(Config, TileSizeDoesNotChangeWhatTheGroundIs) {
  const WorldDescription w = SmallWorld();
  MeshConfig small;
  small.tile_cells = 37;  // tiles that do not divide the world
  const WorldMesh a = BuildWorldMesh(w), b = BuildWorldMesh(w, small);
  EXPECT_GT(b.size(), a.size());  // rectangles are cut at tile edges
  const DownCaster da(a, 2.0), db(b, 2.0);
  for (double y = -59.5; y < 60; y += 1.13) {
    for (double x = -59.5; x < 60; x += 1.13) {
      const auto ha = da.Down(x, y), hb = db.Down(x, y);
      ASSERT_TRUE(ha && hb);
      EXPECT_EQ(a.label[ha->triangle], b.label[hb->triangle]) << x << ", " << y;
      EXPECT_NEAR(ha->point.z(), hb->point.z(), 1e-5);
    }
  }
  // Kerbs are continuous over tile edges: a low ray along the kerb line just outside the
  // sidewalk sees one long kerb, and across it always finds one.
  for (double x = -55.05; x < -10; x += 0.5) {
    if (std::abs(x + 30) < 2) continue;  // the dropped kerb
    const auto h = CastAll(b, Vec3(x, 0, 0.05), Vec3(0, 1, 0));
    ASSERT_TRUE(h.has_value());
    EXPECT_EQ(b.label[h->triangle], Lab(PointLabel::kCurb)) << x;
  }
}

// A 600 m × 600 m city block grid, for the triangle budget and the build time (printed,
// not asserted): roads every 100 m both ways, one diagonal avenue, box buildings, a park,
// a gravel yard, crossings at every junction, trees, poles and parked cars.
WorldDescription GridCity() {
  WorldDescription w;
  w.name = "grid600";
  w.min = Vec2(0, 0);
  w.max = Vec2(600, 600);
  std::mt19937_64 rng(42);
  auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
  };
  uint32_t id = 1;
  for (int k = 0; k <= 6; ++k) {
    Road h = MakeRoad(id++, {{0, 100.0 * k}, {600, 100.0 * k}});
    h.lane_width = 3.25;
    h.sidewalk_width = 2.5;
    w.roads.push_back(h);
    Road v = MakeRoad(id++, {{100.0 * k, 0}, {100.0 * k, 600}});
    v.lane_width = 3.25;
    v.sidewalk_width = 2.5;
    w.roads.push_back(v);
  }
  w.roads.push_back(MakeRoad(id++, {{100, 100}, {300, 250}, {500, 500}}));  // diagonal avenue
  for (int bx = 0; bx < 6; ++bx) {
    for (int by = 0; by < 6; ++by) {
      const double x0 = 100.0 * bx + 6.0, y0 = 100.0 * by + 6.0;  // inside the sidewalks
      if (bx == 2 && by == 3) {
        Area park;
        park.id = id++;
        park.polygon.outer = Rect(x0, y0, x0 + 88, y0 + 88);
        w.areas.push_back(park);
        continue;
      }
      if (bx == 4 && by == 1) {
        Area yard;
        yard.id = id++;
        yard.polygon.outer = Rect(x0, y0, x0 + 88, y0 + 88);
        yard.surface = Surface::kGravel;
        w.areas.push_back(yard);
        continue;
      }
      for (int q = 0; q < 4; ++q) {
        const double qx = x0 + 44.0 * (q % 2) + 2, qy = y0 + 44.0 * (q / 2) + 2;
        Building b;
        b.id = id++;
        b.footprint.outer = Rect(qx, qy, qx + uniform(25, 40), qy + uniform(25, 40));
        b.height = uniform(9, 30);
        w.buildings.push_back(b);
      }
    }
  }
  for (int i = 1; i < 6; ++i) {
    for (int j = 1; j < 6; ++j) {
      const Vec2 c(100.0 * i, 100.0 * j);
      for (const Vec2& dir : {Vec2(1, 0), Vec2(-1, 0), Vec2(0, 1), Vec2(0, -1)}) {
        Crossing x;
        x.id = id++;
        x.center = c + 10.0 * dir;
        x.along = Vec2(-dir.y(), dir.x());
        x.length = 6.5;
        x.width = 3.0;
        w.crossings.push_back(x);
      }
    }
  }
  for (int k = 0; k <= 6; ++k) {
    for (double s = 15; s < 600; s += 15) {
      if (std::fmod(s, 100.0) < 15 || std::fmod(s, 100.0) > 85) continue;
      const double side = 100.0 * k + 3.25 + 2.0;
      w.props.push_back(MakeProp(id++, PropKind::kTree, {s, side}, {7, 0.2, 2.0}));
      if (std::fmod(s, 30.0) < 1)
        w.props.push_back(MakeProp(id++, PropKind::kPole, {side, s}, {6, 0.08, 0}));
      Prop car = MakeProp(id++, PropKind::kParkedCar, {s, 100.0 * k - 2.0}, {4.4, 1.8, 1.5});
      car.base_z = 0;
      w.props.push_back(car);
    }
  }
  return w;
}

TEST(GridCity, TriangleBudgetAndNoHoles) {
  const WorldDescription w = GridCity();
  const auto start = std::chrono::steady_clock::now();
  const WorldMesh m = BuildWorldMesh(w);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::map<uint16_t, size_t> by_label;
  for (uint16_t l : m.label) ++by_label[l];
  std::printf(
      "grid city 600 m x 600 m: %zu buildings, %zu roads, %zu props -> %zu triangles, "
      "%zu vertices in %.2f s\n",
      w.buildings.size(), w.roads.size(), w.props.size(), m.size(), m.vertices.size(), seconds);
  for (const auto& [l, n] : by_label) std::printf("  label %2u: %zu\n", l, n);
  EXPECT_GT(by_label[Lab(PointLabel::kCurb)], 0u);
  EXPECT_GT(by_label[Lab(PointLabel::kCrossing)], 0u);
  EXPECT_GT(by_label[Lab(PointLabel::kGrass)], 0u);
  const DownCaster down(m, 4.0);
  size_t misses = 0, rays = 0, sidewalk_on_road = 0;
  for (double y = 0.13; y < 600; y += 1.71) {
    for (double x = 0.07; x < 600; x += 1.71) {
      ++rays;
      const auto h = down.Down(x, y);
      if (!h) {
        ++misses;
        continue;
      }
      // Within the carriageway of a grid road (less a cell), never a sidewalk.
      const double dx = std::abs(x - 100.0 * std::round(x / 100)),
                   dy = std::abs(y - 100.0 * std::round(y / 100));
      if (std::min(dx, dy) < 3.25 - 0.2 && m.label[h->triangle] == Lab(PointLabel::kSidewalk))
        ++sidewalk_on_road;
    }
  }
  EXPECT_EQ(misses, 0u) << "of " << rays;
  EXPECT_EQ(sidewalk_on_road, 0u);
}

}  // namespace
}  // namespace navgraph::sim
