// The crowd on a hand-made world: a cross of two roads with sidewalks, two buildings, a
// tree, a pole, a crossing and a plaza.

#include "sim/crowd/crowd.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::sim {
namespace {

using Eigen::Vector2d;

constexpr double kHalfCarriageway = 3.5;  // 2 lanes of 3.5 m
constexpr double kSidewalk = 2.5;
constexpr double kKerb = 0.12;

double SegmentDistance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

double RingDistance(const Vector2d& p, const std::vector<Vector2d>& ring) {
  double d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < ring.size(); ++i) {
    d = std::min(d, SegmentDistance(p, ring[i], ring[(i + 1) % ring.size()]));
  }
  return d;
}

bool InsideBox(const Vector2d& p, const std::vector<Vector2d>& ring) {  // axis-aligned rings
  Vector2d lo = ring[0], hi = ring[0];
  for (const auto& q : ring) {
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  return p.x() > lo.x() && p.x() < hi.x() && p.y() > lo.y() && p.y() < hi.y();
}

Road MakeRoad(uint32_t id, Vector2d a, Vector2d b) {
  Road r;
  r.id = id;
  r.centerline = {a, b};
  r.lanes = 2;
  r.lane_width = 3.5;
  r.sidewalk_width = kSidewalk;
  r.kerb_height = kKerb;
  return r;
}

Building MakeBuilding(uint32_t id, Vector2d lo, Vector2d hi) {
  Building b;
  b.id = id;
  b.footprint.outer = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  b.height = 12.0;
  return b;
}

WorldDescription CrossWorld() {
  WorldDescription w;
  w.name = "cross";
  w.min = {-60, -60};
  w.max = {60, 60};
  w.roads.push_back(MakeRoad(1, {-60, 0}, {60, 0}));
  w.roads.push_back(MakeRoad(2, {0, -60}, {0, 60}));
  w.buildings.push_back(MakeBuilding(10, {8, 6.5}, {30, 25}));
  w.buildings.push_back(MakeBuilding(11, {-40, -30}, {-10, -6.5}));
  Area plaza;
  plaza.id = 20;
  plaza.polygon.outer = {{10, -40}, {40, -40}, {40, -12}, {10, -12}};
  plaza.surface = Surface::kPaving;
  w.areas.push_back(plaza);
  Crossing crossing;
  crossing.id = 30;
  crossing.center = {25, 0};
  crossing.along = {0, 1};
  crossing.length = 7.0;
  crossing.width = 3.0;
  w.crossings.push_back(crossing);
  Prop tree;
  tree.id = 40;
  tree.kind = PropKind::kTree;
  tree.position = {15, -5.2};
  tree.base_z = kKerb;
  tree.size = {6.0, 0.2, 2.0};
  w.props.push_back(tree);
  Prop pole;
  pole.id = 41;
  pole.kind = PropKind::kPole;
  pole.position = {-20, 4.0};
  pole.base_z = kKerb;
  pole.size = {5.0, 0.08, 0.0};
  w.props.push_back(pole);
  return w;
}

const std::vector<Vector2d> kRoute = {{-50, 5}, {5, 5}, {5, 50}};

double RouteDistance(const Vector2d& p) {
  double d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < kRoute.size(); ++i) {
    d = std::min(d, SegmentDistance(p, kRoute[i], kRoute[i + 1]));
  }
  return d;
}

CrowdConfig TestConfig(uint64_t seed = 7) {
  CrowdConfig c;
  c.seed = seed;
  c.pedestrians = 40;
  c.moving_cars = 4;
  return c;
}

std::vector<ActorState> StatesAt(Crowd& crowd, double t) {
  crowd.AdvanceTo(t);
  std::vector<ActorState> s;
  crowd.States(s);
  return s;
}

std::vector<BodyPart> PartsOf(const Crowd& crowd) {
  std::vector<BodyPart> p;
  crowd.Parts(p);
  return p;
}

bool SameParts(const std::vector<BodyPart>& a, const std::vector<BodyPart>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].shape != b[i].shape || a[i].label != b[i].label || a[i].instance != b[i].instance ||
        a[i].material != b[i].material ||
        std::memcmp(a[i].transform.data(), b[i].transform.data(), sizeof(float) * 12) != 0) {
      return false;
    }
  }
  return true;
}

bool SameStates(const std::vector<ActorState>& a, const std::vector<ActorState>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].instance != b[i].instance || a[i].activity != b[i].activity ||
        a[i].position != b[i].position || a[i].base_z != b[i].base_z ||
        a[i].heading != b[i].heading || a[i].velocity != b[i].velocity) {
      return false;
    }
  }
  return true;
}

// Half the vertical extent of a part (exact for each unit shape).
double HalfHeight(const BodyPart& p) {
  const auto r = p.transform.row(2);
  switch (p.shape) {
    case Shape::kBox:
      return 0.5 * (std::abs(r(0)) + std::abs(r(1)) + std::abs(r(2)));
    case Shape::kCylinder:
      return 0.5 * std::hypot(r(0), r(1)) + 0.5 * std::abs(r(2));
    case Shape::kSphere:
      return 0.5 * std::sqrt(r(0) * r(0) + r(1) * r(1) + r(2) * r(2));
  }
  return 0.0;
}

// Points on the surface of a part, in the world.
std::vector<Eigen::Vector3f> SurfaceSamples(const BodyPart& p) {
  std::vector<Eigen::Vector3f> unit;
  for (int i = 0; i < 16; ++i) {
    const float a = static_cast<float>(i) * 0.3927f;
    const float c = 0.5f * std::cos(a), s = 0.5f * std::sin(a);
    if (p.shape == Shape::kSphere) {
      unit.emplace_back(c, s, 0.f);
      unit.emplace_back(c, 0.f, s);
      unit.emplace_back(0.f, c, s);
    } else {
      unit.emplace_back(c, s, 0.5f);
      unit.emplace_back(c, s, -0.5f);
    }
  }
  if (p.shape == Shape::kBox) {
    unit.clear();
    for (int i = 0; i < 8; ++i) {
      unit.emplace_back(i & 1 ? 0.5f : -0.5f, i & 2 ? 0.5f : -0.5f, i & 4 ? 0.5f : -0.5f);
    }
  }
  std::vector<Eigen::Vector3f> out;
  for (const auto& u : unit) out.push_back(p.transform.leftCols<3>() * u + p.transform.col(3));
  return out;
}

std::map<uint32_t, std::vector<BodyPart>> ByInstance(const std::vector<BodyPart>& parts) {
  std::map<uint32_t, std::vector<BodyPart>> m;
  for (const auto& p : parts) m[p.instance].push_back(p);
  return m;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(CrowdConfigTest, DefaultsAreValid) { EXPECT_EQ(Validate(CrowdConfig{}), ""); }

TEST(CrowdConfigTest, MessagesNameTheField) {
  CrowdConfig c;
  c.time_step = -1;
  EXPECT_NE(Validate(c).find("time_step = -1"), std::string::npos) << Validate(c);
  c = CrowdConfig{};
  c.pedestrians = -3;
  EXPECT_NE(Validate(c).find("pedestrians"), std::string::npos);
  c = CrowdConfig{};
  c.group_share = 0.6;
  c.standing_share = 0.6;
  EXPECT_NE(Validate(c).find("sum <= 1"), std::string::npos) << Validate(c);
  c = CrowdConfig{};
  c.near_route = 0;
  EXPECT_NE(Validate(c).find("near_route"), std::string::npos);
  const WorldDescription world = CrossWorld();
  c = CrowdConfig{};
  c.moving_cars = -1;
  EXPECT_THROW(Crowd(world, kRoute, c), std::invalid_argument);
}

TEST(CrowdTest, CountsKindsAndLabels) {
  const WorldDescription world = CrossWorld();
  Crowd crowd(world, kRoute, TestConfig());
  ASSERT_EQ(crowd.size(), 44u);
  std::vector<ActorState> states = StatesAt(crowd, 0.0);
  int peds = 0, cars = 0, groups = 0;
  std::map<Activity, int> activities;
  for (size_t i = 0; i < states.size(); ++i) {
    EXPECT_EQ(states[i].instance, kDynamicInstanceBase + i);
    (states[i].kind == ActorKind::kCar ? cars : peds)++;
    activities[states[i].activity]++;
    groups = std::max(groups, states[i].group + 1);
  }
  EXPECT_EQ(peds, 40);
  EXPECT_EQ(cars, 4);
  EXPECT_EQ(activities[Activity::kNextToWall], 6);  // 0.15 × 40
  EXPECT_EQ(activities[Activity::kStanding], 8);    // 0.2 × 40
  EXPECT_EQ(activities[Activity::kCrossing], 6);
  EXPECT_GE(groups, 3);
  const std::vector<BodyPart> parts = PartsOf(crowd);
  EXPECT_EQ(parts.size(), 40u * 14 + 4u * 2);
  for (const auto& p : parts) {
    const ActorState& s = states[p.instance - kDynamicInstanceBase];
    EXPECT_EQ(p.label,
              static_cast<uint16_t>(s.kind == ActorKind::kCar ? msgs::PointLabel::kVehicle
                                                              : msgs::PointLabel::kPedestrian));
  }
}

TEST(CrowdTest, SameSeedSameCrowdWhateverTheSteps) {
  const WorldDescription world = CrossWorld();
  Crowd once(world, kRoute, TestConfig());
  Crowd again(world, kRoute, TestConfig());
  Crowd stepped(world, kRoute, TestConfig());
  const double t = 7.3;
  once.AdvanceTo(t);
  again.AdvanceTo(t);
  for (int i = 1; i < 100; ++i) stepped.AdvanceTo(t * i / 100);
  stepped.AdvanceTo(t);
  EXPECT_TRUE(SameParts(PartsOf(once), PartsOf(again)));
  EXPECT_TRUE(SameParts(PartsOf(once), PartsOf(stepped)));
  std::vector<ActorState> a, b;
  once.States(a);
  stepped.States(b);
  EXPECT_TRUE(SameStates(a, b));
  // Between steps, too.
  once.AdvanceTo(12.345);
  stepped.AdvanceTo(12.3449);
  stepped.AdvanceTo(12.345);
  EXPECT_TRUE(SameParts(PartsOf(once), PartsOf(stepped)));
  EXPECT_THROW(once.AdvanceTo(1.0), std::invalid_argument);
}

TEST(CrowdTest, DifferentSeedsDiffer) {
  const WorldDescription world = CrossWorld();
  Crowd a(world, kRoute, TestConfig(1));
  Crowd b(world, kRoute, TestConfig(2));
  EXPECT_FALSE(SameParts(PartsOf(a), PartsOf(b)));
}

TEST(CrowdTest, BodiesSpanTheirHeightAroundTheirPosition) {
  const WorldDescription world = CrossWorld();
  Crowd crowd(world, kRoute, TestConfig());
  for (const double t : {0.0, 1.3, 4.05, 9.7}) {
    const std::vector<ActorState> states = StatesAt(crowd, t);
    const auto parts = ByInstance(PartsOf(crowd));
    for (const auto& s : states) {
      if (s.kind == ActorKind::kCar) continue;
      EXPECT_GE(s.height, 1.50);
      EXPECT_LE(s.height, 1.95);
      EXPECT_GE(s.width, 0.38);
      EXPECT_LE(s.width, 0.55);
      const auto& body = parts.at(s.instance);
      ASSERT_EQ(body.size(), 14u);
      double lo = 1e9, hi = -1e9;
      for (const auto& p : body) {
        const double z = p.transform(2, 3), hh = HalfHeight(p);
        lo = std::min(lo, z - hh);
        hi = std::max(hi, z + hh);
        for (const auto& q : SurfaceSamples(p)) {
          EXPECT_LE((q.head<2>().cast<double>() - s.position).norm(), 0.6)
              << "actor " << s.instance - kDynamicInstanceBase << " t " << t;
        }
      }
      EXPECT_GE(lo, s.base_z - 0.01) << "t " << t;
      EXPECT_LE(lo, s.base_z + 0.03);  // on its feet
      EXPECT_LE(hi, s.base_z + s.height + 0.01);
      EXPECT_GE(hi, s.base_z + 0.95 * s.height);
    }
  }
}

// The tilt of a part's axis from the vertical [rad].
double Tilt(const BodyPart& p) {
  const Eigen::Vector3f axis = p.transform.col(2).normalized();
  return std::acos(std::clamp(std::abs(axis.z()), 0.f, 1.f));
}

TEST(CrowdTest, WalkersSwingTheirLegsStandingPeopleBarelyMove) {
  const WorldDescription world = CrossWorld();
  Crowd crowd(world, kRoute, TestConfig());
  std::map<uint32_t, std::pair<double, double>> shin_tilt;  // min, max
  std::map<uint32_t, double> still_motion;
  std::map<uint32_t, std::vector<Eigen::Vector3f>> first;
  std::map<uint32_t, Activity> activity;
  for (double t = 2.0; t <= 4.0; t += 0.05) {
    const std::vector<ActorState> states = StatesAt(crowd, t);
    const auto parts = ByInstance(PartsOf(crowd));
    for (const auto& s : states) {
      if (s.kind == ActorKind::kCar) continue;
      activity[s.instance] = s.activity;
      const auto& body = parts.at(s.instance);
      const double tilt = Tilt(body[13]);  // the left shin
      auto [it, fresh] = shin_tilt.try_emplace(s.instance, tilt, tilt);
      it->second.first = std::min(it->second.first, tilt);
      it->second.second = std::max(it->second.second, tilt);
      if (s.activity == Activity::kStanding || s.activity == Activity::kNextToWall) {
        auto [f, is_first] = first.try_emplace(s.instance);
        for (size_t k = 0; k < body.size(); ++k) {
          const Eigen::Vector3f c = body[k].transform.col(3);
          if (is_first) f->second.push_back(c);
          still_motion[s.instance] =
              std::max(still_motion[s.instance], static_cast<double>((c - f->second[k]).norm()));
        }
      }
    }
  }
  int walkers = 0;
  for (const auto& [id, range] : shin_tilt) {
    const double swing = range.second - range.first;
    if (activity[id] == Activity::kWalking) {
      ++walkers;
      EXPECT_GT(swing, 0.35) << "walker " << id - kDynamicInstanceBase;
    } else if (activity[id] != Activity::kCrossing) {
      EXPECT_LT(swing, 0.02);
      EXPECT_LT(still_motion[id], 0.03);
    }
  }
  EXPECT_GT(walkers, 10);
}

TEST(CrowdTest, WalkersKeepToSidewalksAndPlazasNobodyEntersBuildings) {
  const WorldDescription world = CrossWorld();
  Crowd crowd(world, kRoute, TestConfig());
  std::map<uint32_t, std::vector<double>> speeds;
  bool crossed_on_road = false, crosser_on_kerb = false;
  for (double t = 0.0; t <= 60.0; t += 0.25) {
    for (const auto& s : StatesAt(crowd, t)) {
      if (s.kind == ActorKind::kCar) {
        EXPECT_DOUBLE_EQ(s.base_z, 0.0);
        const double d = std::min(std::abs(s.position.y()), std::abs(s.position.x()));
        EXPECT_LT(d, kHalfCarriageway + 0.05) << "car off its road at t " << t;
        speeds[s.instance].push_back(s.velocity.norm());
        continue;
      }
      for (const auto& b : world.buildings) {
        EXPECT_FALSE(InsideBox(s.position, b.footprint.outer));
        EXPECT_GT(RingDistance(s.position, b.footprint.outer), 0.15);
      }
      const double dx = std::abs(s.position.x()), dy = std::abs(s.position.y());
      auto in_band = [](double d) {
        return d >= kHalfCarriageway - 0.02 && d <= kHalfCarriageway + kSidewalk + 0.02;
      };
      if (s.activity == Activity::kWalking) {
        const bool on_plaza = InsideBox(s.position, world.areas[0].polygon.outer);
        EXPECT_TRUE(on_plaza || in_band(dx) || in_band(dy))
            << "walker " << s.instance - kDynamicInstanceBase << " at " << s.position.transpose()
            << " t " << t;
        if (!on_plaza) {
          EXPECT_DOUBLE_EQ(s.base_z, kKerb);
        }
        speeds[s.instance].push_back(s.velocity.norm());
        EXPECT_LT(s.velocity.norm(), 3.5);
      }
      if (s.activity == Activity::kCrossing) {
        EXPECT_NEAR(s.position.x(), 25.0, 1e-6);
        if (dy < kHalfCarriageway - 0.1) {
          crossed_on_road = true;
          EXPECT_DOUBLE_EQ(s.base_z, 0.0);
        }
        if (dy > kHalfCarriageway + 0.1) {
          crosser_on_kerb = true;
          EXPECT_DOUBLE_EQ(s.base_z, kKerb);
        }
      }
    }
  }
  EXPECT_TRUE(crossed_on_road);
  EXPECT_TRUE(crosser_on_kerb);
  const std::vector<ActorState> states = StatesAt(crowd, 60.0);
  for (const auto& [id, v] : speeds) {
    const double m = Median(v);
    if (states[id - kDynamicInstanceBase].kind == ActorKind::kCar) {
      EXPECT_GE(m, 5.0 - 1e-6);
      EXPECT_LE(m, 12.0 + 1e-6);
    } else {
      EXPECT_GE(m, 0.8 - 1e-6);
      EXPECT_LE(m, 1.6 + 1e-6);
    }
  }
}

TEST(CrowdTest, PeopleNextToObjectsStayClose) {
  const WorldDescription world = CrossWorld();
  for (const uint64_t seed : {3u, 4u, 5u}) {
    Crowd crowd(world, kRoute, TestConfig(seed));
    int next_to = 0;
    for (const auto& s : StatesAt(crowd, 2.0)) {
      if (s.activity != Activity::kNextToWall) continue;
      ++next_to;
      double wall = std::numeric_limits<double>::infinity();
      for (const auto& b : world.buildings) {
        wall = std::min(wall, RingDistance(s.position, b.footprint.outer));
      }
      const double tree = (s.position - world.props[0].position).norm();
      const double pole = (s.position - world.props[1].position).norm();
      const bool at_wall = wall >= 0.2 - 1e-9 && wall <= std::max(0.3, s.width / 2 + 0.03) + 1e-9;
      const bool at_tree = tree >= 0.3 - 1e-9 && tree <= 0.5 + 1e-9;
      const bool at_pole = pole >= 0.3 - 1e-9 && pole <= 0.5 + 1e-9;
      EXPECT_TRUE(at_wall || at_tree || at_pole)
          << "wall " << wall << " tree " << tree << " pole " << pole;
    }
    EXPECT_EQ(next_to, 6);
  }
}

TEST(CrowdTest, GroupsWalkSideBySide) {
  const WorldDescription world = CrossWorld();
  Crowd crowd(world, kRoute, TestConfig());
  std::map<int32_t, int> members;
  for (const auto& s : StatesAt(crowd, 0.0)) {
    if (s.group >= 0) members[s.group]++;
  }
  ASSERT_FALSE(members.empty());
  for (const auto& [g, n] : members) {
    EXPECT_GE(n, 2);
    EXPECT_LE(n, 3);
  }
  for (double t = 0.0; t <= 40.0; t += 0.5) {
    const std::vector<ActorState> states = StatesAt(crowd, t);
    for (const auto& a : states) {
      for (const auto& b : states) {
        if (a.group < 0 || a.group != b.group || a.instance >= b.instance) continue;
        const double d = (a.position - b.position).norm();
        EXPECT_LE(d, 1.5) << "group " << a.group << " t " << t;
        EXPECT_GE(d, 0.3);
      }
    }
  }
}

TEST(CrowdTest, PedestriansSpawnNearTheRoute) {
  const WorldDescription world = CrossWorld();
  CrowdConfig config = TestConfig();
  config.near_route = 15.0;
  Crowd crowd(world, kRoute, config);
  int near = 0;
  for (const auto& s : StatesAt(crowd, 0.0)) {
    if (s.kind == ActorKind::kPedestrian && RouteDistance(s.position) <= 15.0 + 1e-6) ++near;
  }
  EXPECT_GE(near, config.pedestrians);
}

TEST(CrowdTest, CarsOnAOneWayRoadKeepTheirDirectionAndWrap) {
  WorldDescription world;
  world.min = {-10, -10};
  world.max = {50, 10};
  Road road = MakeRoad(1, {0, 0}, {40, 0});
  road.oneway = true;
  world.roads.push_back(road);
  CrowdConfig config;
  config.pedestrians = 0;
  config.moving_cars = 3;
  Crowd once(world, {}, config), stepped(world, {}, config);
  ASSERT_EQ(once.size(), 3u);
  for (double t = 0.0; t <= 20.0; t += 0.1) {
    for (const auto& s : StatesAt(once, t)) {
      EXPECT_EQ(s.kind, ActorKind::kCar);
      EXPECT_GT(s.velocity.x(), 4.9);
      EXPECT_NEAR(std::cos(s.heading), 1.0, 1e-9);
      EXPECT_LE(std::abs(s.position.y()), kHalfCarriageway);
      EXPECT_GE(s.position.x(), -1e-9);
      EXPECT_LE(s.position.x(), 40.0 + 1e-9);
    }
  }
  for (int i = 1; i <= 1000; ++i) stepped.AdvanceTo(0.02 * i);
  once.AdvanceTo(20.0);
  EXPECT_TRUE(SameParts(PartsOf(once), PartsOf(stepped)));
}

TEST(CrowdTest, BareWorldsFallBackGracefully) {
  WorldDescription world = CrossWorld();
  world.crossings.clear();
  world.props.clear();
  world.areas.clear();
  for (auto& r : world.roads) r.sidewalk_width = 0.0;
  for (const bool with_route : {true, false}) {
    const std::vector<Vector2d> route = with_route ? kRoute : std::vector<Vector2d>{};
    Crowd crowd(world, route, TestConfig());
    EXPECT_EQ(crowd.size(), 44u);
    for (double t = 0.0; t <= 10.0; t += 0.5) {
      for (const auto& s : StatesAt(crowd, t)) {
        for (const auto& b : world.buildings)
          EXPECT_FALSE(InsideBox(s.position, b.footprint.outer));
        if (s.kind == ActorKind::kPedestrian && s.activity != Activity::kCrossing) {
          // Off the carriageways (no sidewalks: walkers beside the route or in the open).
          EXPECT_GT(std::min(std::abs(s.position.x()), std::abs(s.position.y())), kHalfCarriageway);
        }
      }
    }
  }
  WorldDescription empty;
  Crowd nothing(empty, {}, TestConfig());
  EXPECT_EQ(nothing.size(), 40u);  // no road for a car
  nothing.AdvanceTo(3.0);
  EXPECT_EQ(PartsOf(nothing).size(), 40u * 14);
}

}  // namespace
}  // namespace navgraph::sim
