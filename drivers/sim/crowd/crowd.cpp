#include "sim/crowd/crowd.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/angle.hpp"
#include "navgraph/base/random.hpp"
#include "navgraph/base/violation.hpp"
#include "sim/crowd/body.hpp"
#include "sim/crowd/geometry.hpp"
#include "sim/crowd/network.hpp"

namespace navgraph::sim {
namespace {

using base::Chance;
using base::Index;
using base::Uniform;
using base::WrapAngle;
using crowd_internal::Link;
using crowd_internal::PathSample;
using crowd_internal::Walkway;
using Eigen::Vector2d;

constexpr double kPi = std::numbers::pi;
constexpr double kTurnRate = 3.5;       // [rad/s] a pedestrian's heading follows its path
constexpr double kWalkBlendRate = 2.0;  // [1/s] between standing and walking
constexpr double kMinSpacing = 0.8;     // [m] between people placed still

// The kinematic state of an actor after a step; the pose between steps interpolates two.
struct Kin {
  Vector2d position = Vector2d::Zero();
  double base_z = 0.0;
  double heading = 0.0;
  double phase = 0.0;  // gait, strides
  double walk = 0.0;
  Vector2d velocity = Vector2d::Zero();
  bool teleported = false;  // a jump in this step (a car wrapping on a one-way road)
};

Kin Interpolate(const Kin& a, const Kin& b, double alpha) {
  if (b.teleported || alpha >= 1.0) return b;
  Kin k = b;
  k.position = a.position + alpha * (b.position - a.position);
  k.base_z = a.base_z + alpha * (b.base_z - a.base_z);
  k.heading = WrapAngle(a.heading + alpha * WrapAngle(b.heading - a.heading));
  k.phase = a.phase + alpha * (b.phase - a.phase);
  k.walk = a.walk + alpha * (b.walk - a.walk);
  return k;
}

enum class Mode : uint8_t { kWay, kLink, kCross, kDrive, kUTurn };

// Something that moves along a path: a walker or a walking group (its members keep lateral
// offsets), a crosser, a car.
struct Mover {
  Mode mode = Mode::kWay;
  double speed = 1.2;
  std::mt19937_64 rng;
  // kWay / kDrive: a walkway (or a lane), arc length s, direction ±1, and the side its
  // members' offsets are taken to (±1 times the walkway's left normal).
  uint32_t way = 0;
  double s = 0.0;
  int dir = 1;
  int side = 1;
  // kLink: from a walkway's end to the next walkway's end.
  Vector2d link_a = Vector2d::Zero(), link_na = Vector2d::Zero();
  Vector2d link_b = Vector2d::Zero(), link_nb = Vector2d::Zero();
  double link_za = 0.0, link_zb = 0.0, link_length = 0.0, u = 0.0;
  Link next;
  int next_side = 1;
  // kCross: back and forth between c0 and c1 (u in [0, 1]), pausing at each side.
  Vector2d c0 = Vector2d::Zero(), c1 = Vector2d::Zero();
  double pause = 0.0;
  // kDrive / kUTurn: the lane's offset to the right of the driving direction.
  double lane_offset = 0.0;
  bool oneway = false;
  double turn = 0.0;  // [rad] of the U-turn, 0..π
  bool teleported = false;
};

// Where a member of a mover is.
struct MemberPose {
  Vector2d position = Vector2d::Zero();
  double base_z = 0.0;
  Vector2d travel = Vector2d::UnitX();
  bool walking = true;
};

struct Actor {
  ActorKind kind = ActorKind::kPedestrian;
  Activity activity = Activity::kWalking;
  int32_t group = -1;
  int32_t mover = -1;  // -1: still
  double lateral = 0.0;
  crowd_internal::PedestrianBody body;
  crowd_internal::Gait gait;
  crowd_internal::CarBody car;
  Kin prev, curr;
};

// The crowd's violations share one line ("; "): the scenario prefixes each line of a
// section's message with the section's name.
void Fail(std::ostringstream& msg, const char* field, double value, const char* constraint) {
  base::AppendLine(msg, base::Violation(field, value, constraint), "; ");
}

}  // namespace

std::string Validate(const CrowdConfig& config) {
  std::ostringstream msg;
  if (config.pedestrians < 0 || config.pedestrians > 100000) {
    Fail(msg, "pedestrians", config.pedestrians, "0 <= pedestrians <= 100000");
  }
  if (!(config.near_route > 0.0) || !std::isfinite(config.near_route)) {
    Fail(msg, "near_route", config.near_route, "near_route > 0 (finite)");
  }
  const std::pair<const char*, double> shares[] = {
      {"group_share", config.group_share},
      {"standing_share", config.standing_share},
      {"next_to_object_share", config.next_to_object_share},
      {"crossing_share", config.crossing_share}};
  double sum = 0.0;
  bool shares_ok = true;
  for (const auto& [name, value] : shares) {
    if (!(value >= 0.0 && value <= 1.0)) {
      Fail(msg, name, value, "0 <= share <= 1");
      shares_ok = false;
    }
    sum += value;
  }
  if (shares_ok && sum > 1.0 + 1e-9) {
    Fail(msg, "group_share + standing_share + next_to_object_share + crossing_share", sum,
         "sum <= 1");
  }
  if (config.moving_cars < 0 || config.moving_cars > 10000) {
    Fail(msg, "moving_cars", config.moving_cars, "0 <= moving_cars <= 10000");
  }
  if (!(config.time_step > 0.0 && config.time_step <= 0.1)) {
    Fail(msg, "time_step", config.time_step, "0 < time_step <= 0.1");
  }
  return msg.str();
}

struct Crowd::Impl {
  Impl(const WorldDescription& world_in, std::span<const Vector2d> route,
       const CrowdConfig& config_in)
      : world(world_in),
        config(config_in),
        index(world, route, config.near_route),
        net(crowd_internal::BuildWalkNetwork(index, route)),
        rng(config.seed) {
    Spawn();
    for (auto& a : actors) {
      a.curr = Pose(a, nullptr, 0.0);
      a.prev = a.curr;
    }
  }

  // --- spawning ------------------------------------------------------------------------

  const std::vector<PathSample>& WaySamples() {
    if (!net.near_ways.empty()) return net.near_ways;
    if (all_ways.empty()) {
      for (uint32_t w = 0; w < net.ways.size(); ++w) {
        for (uint32_t i = 0; i < net.ways[w].points.size(); ++i) all_ways.push_back({w, i});
      }
    }
    return all_ways;
  }

  bool Spaced(const Vector2d& p) const {
    for (const auto& q : still_spots) {
      if ((q - p).norm() < kMinSpacing) return false;
    }
    return true;
  }

  Actor NewPedestrian(Activity activity) {
    Actor a;
    a.kind = ActorKind::kPedestrian;
    a.activity = activity;
    a.body = crowd_internal::SamplePedestrianBody(rng);
    a.curr.phase = Uniform(rng, 0.0, 1.0);
    return a;
  }

  void AddStill(Actor a, const Vector2d& p, double heading) {
    a.curr.position = p;
    a.curr.heading = WrapAngle(heading);
    a.curr.base_z = index.SurfaceZ(p);
    still_spots.push_back(p);
    actors.push_back(std::move(a));
  }

  Mover NewMover(Mode mode, double speed) {
    Mover m;
    m.mode = mode;
    m.speed = speed;
    m.rng.seed(base::SplitMix64(config.seed ^ (0x5851f42d4c957f2dull * (movers.size() + 1))));
    return m;
  }

  // Next to a wall (0.2–0.3 m from the footprint edge to the body's axis, facing away or
  // along it), a tree or a pole (0.3–0.5 m from its centre, more for a thick trunk).
  bool TryNextToObject() {
    enum Kind { kWall, kTree, kPole };
    std::vector<Kind> kinds;
    if (!walls.empty()) kinds.push_back(kWall);
    if (!trees.empty()) kinds.push_back(kTree);
    if (!poles.empty()) kinds.push_back(kPole);
    if (kinds.empty()) return false;
    const size_t first_kind = Index(rng, kinds.size());
    Actor a = NewPedestrian(Activity::kNextToWall);
    for (int attempt = 0; attempt < 60 * static_cast<int>(kinds.size()); ++attempt) {
      // Each kind in turn: a pole has room for two or three people only.
      const Kind kind = kinds[(first_kind + attempt / 60) % kinds.size()];
      const bool need_near = attempt % 60 < 45;
      Vector2d p;
      double heading;
      if (kind == kWall) {
        const auto [b, e] = walls[Index(rng, walls.size())];
        const auto& ring = world.buildings[b].footprint.outer;
        const Vector2d p0 = ring[e], p1 = ring[(e + 1) % ring.size()];
        const Vector2d along = (p1 - p0).normalized();
        // Outward: to the right of a counter-clockwise ring.
        const double orientation = crowd_internal::SignedArea(ring) >= 0.0 ? 1.0 : -1.0;
        const Vector2d out = orientation * Vector2d(along.y(), -along.x());
        const bool facing_away = Chance(rng, 0.6);
        double d = Uniform(rng, 0.2, 0.3);
        if (!facing_away) d = std::max(d, a.body.shoulder_width / 2 + 0.03);
        p = p0 + Uniform(rng, 0.15, 0.85) * (p1 - p0) + d * out;
        const double away = std::atan2(out.y(), out.x());
        heading = facing_away ? away + Uniform(rng, -0.35, 0.35)
                              : away + (Chance(rng, 0.5) ? 0.5 : -0.5) * kPi;
        if (index.InBuilding(p, 0.15) || (p - p0).dot(out) < 0.15) continue;
      } else {
        const auto& list = kind == kTree ? trees : poles;
        const Prop& prop = world.props[list[Index(rng, list.size())]];
        const double radius = std::max(prop.size[1], 0.0);
        const double d = std::max(Uniform(rng, 0.3, 0.5), radius + 0.22);
        const double bearing = Uniform(rng, -kPi, kPi);
        p = prop.position + d * Vector2d(std::cos(bearing), std::sin(bearing));
        heading = bearing + (Chance(rng, 0.6) ? 0.0 : 0.5 * kPi) + Uniform(rng, -0.3, 0.3);
        if (index.InBuilding(p, 0.3)) continue;
      }
      if (index.InCarriageway(p, 0.3) || !Spaced(p) || (need_near && !index.NearRoute(p))) {
        continue;
      }
      AddStill(std::move(a), p, heading);
      return true;
    }
    return false;
  }

  // Still in the open: on a sidewalk, a pedestrian street or a plaza, or anywhere free.
  void AddStanding() {
    Actor a = NewPedestrian(Activity::kStanding);
    const auto& samples = WaySamples();
    for (int attempt = 0; attempt < 60 && !samples.empty(); ++attempt) {
      const PathSample ps = samples[Index(rng, samples.size())];
      const Walkway& w = net.ways[ps.way];
      const Vector2d p =
          w.points[ps.point] + Uniform(rng, -w.half_width, w.half_width) * w.normals[ps.point];
      if (!index.Free(p, 0.3) || !Spaced(p)) continue;
      AddStill(std::move(a), p, Uniform(rng, -kPi, kPi));
      return;
    }
    // No walkway room: anywhere free in the world's bounds (or around the origin).
    Vector2d lo = world.min, hi = world.max;
    if (!((hi - lo).minCoeff() > 1.0) || !lo.allFinite() || !hi.allFinite()) {
      lo = Vector2d(-20, -20);
      hi = Vector2d(20, 20);
    }
    Vector2d p = 0.5 * (lo + hi);
    for (int attempt = 0; attempt < 200; ++attempt) {
      const Vector2d q(Uniform(rng, lo.x(), hi.x()), Uniform(rng, lo.y(), hi.y()));
      if (index.Free(q, 0.3) && Spaced(q) && (attempt >= 150 || index.NearRoute(q))) {
        p = q;
        break;
      }
    }
    AddStill(std::move(a), p, Uniform(rng, -kPi, kPi));
  }

  // The half length of a crossing path at `centre` across `road`: from sidewalk middle to
  // sidewalk middle (1 m past the kerb without sidewalks).
  static double CrossingHalf(const Road& road) {
    return road.carriageway_width() / 2 +
           (road.sidewalk_width > 0.3 ? road.sidewalk_width / 2 : 1.0);
  }

  bool CrossingClear(const Vector2d& c0, const Vector2d& c1) const {
    return !index.InBuilding(c0, 0.3) && !index.InBuilding(c1, 0.3) &&
           !index.InCarriageway(c0, 0.0) && !index.InCarriageway(c1, 0.0);
  }

  // A path across a road at one of the world's crossings near the route; else across a
  // road near the route where there is none (people cross anywhere); else at any crossing.
  bool CrossingPath(Vector2d& c0, Vector2d& c1) {
    std::vector<size_t> near;
    for (size_t c = 0; c < world.crossings.size(); ++c) {
      if (index.NearRoute(world.crossings[c].center)) near.push_back(c);
    }
    auto at_crossing = [&](size_t ci) {
      const Crossing& crossing = world.crossings[ci];
      Vector2d along = crossing.along;
      if (!(along.norm() > 1e-9)) along = Vector2d::UnitX();
      along.normalize();
      double half = std::max(crossing.length, 1.0) / 2 + 1.0;
      double best = std::numeric_limits<double>::infinity();
      for (size_t r = 0; r < world.roads.size(); ++r) {
        const Road& road = world.roads[r];
        if (!crowd_internal::WorldIndex::Drivable(road)) continue;
        const double d = index.RoadDistance(r, crossing.center);
        if (d < best && d <= road.carriageway_width() / 2) {
          best = d;
          half = CrossingHalf(road);
        }
      }
      c0 = crossing.center - half * along;
      c1 = crossing.center + half * along;
      return !index.InBuilding(c0, 0.3) && !index.InBuilding(c1, 0.3);
    };
    if (!near.empty() && at_crossing(near[Index(rng, near.size())])) return true;
    for (int attempt = 0; attempt < 30 && !net.near_lanes.empty(); ++attempt) {
      const PathSample ps = net.near_lanes[Index(rng, net.near_lanes.size())];
      const Walkway& lane = net.lanes[ps.way];
      const double half = CrossingHalf(world.roads[lane.road]);
      c0 = lane.points[ps.point] - half * lane.normals[ps.point];
      c1 = lane.points[ps.point] + half * lane.normals[ps.point];
      if (CrossingClear(c0, c1)) return true;
    }
    return !world.crossings.empty() && at_crossing(Index(rng, world.crossings.size()));
  }

  // Back and forth across a road, pausing 1–5 s on each side.
  bool TryCrosser() {
    Vector2d c0, c1;
    if (!CrossingPath(c0, c1)) return false;
    Mover m = NewMover(Mode::kCross, Uniform(rng, 0.8, 1.6));
    m.c0 = c0;
    m.c1 = c1;
    m.u = Uniform(rng, 0.0, 1.0);
    m.dir = Chance(rng, 0.5) ? 1 : -1;
    Actor a = NewPedestrian(Activity::kCrossing);
    a.gait = crowd_internal::GaitFor(a.body, m.speed);
    a.mover = static_cast<int32_t>(movers.size());
    movers.push_back(std::move(m));
    actors.push_back(std::move(a));
    return true;
  }

  // A walker alone (size 1) or a group side by side, sharing one mover.
  bool TryWalkers(int size) {
    const auto& samples = WaySamples();
    if (samples.empty()) return false;
    const PathSample ps = samples[Index(rng, samples.size())];
    const Walkway& w = net.ways[ps.way];
    Mover m = NewMover(Mode::kWay, Uniform(rng, 0.8, 1.6));
    m.way = ps.way;
    m.s = std::min(ps.point * w.ds, w.length);
    m.dir = Chance(rng, 0.5) ? 1 : -1;
    std::vector<double> offsets;
    if (size == 1) {
      offsets.push_back(Uniform(rng, -0.8, 0.8) * w.half_width);
    } else {
      const double spacing = Uniform(rng, 0.5, 0.8);
      const double span = spacing * (size - 1);
      const double room = std::max(w.half_width - span / 2, 0.0);
      const double centre = Uniform(rng, -room, room);
      for (int k = 0; k < size; ++k) offsets.push_back(centre + (k - 0.5 * (size - 1)) * spacing);
    }
    const int32_t group = size > 1 ? next_group++ : -1;
    for (const double off : offsets) {
      Actor a = NewPedestrian(Activity::kWalking);
      a.group = group;
      a.lateral = off;
      a.gait = crowd_internal::GaitFor(a.body, m.speed);
      a.mover = static_cast<int32_t>(movers.size());
      actors.push_back(std::move(a));
    }
    movers.push_back(std::move(m));
    return true;
  }

  bool TryCar() {
    if (net.lanes.empty()) return false;
    PathSample ps;
    if (!net.near_lanes.empty()) {
      ps = net.near_lanes[Index(rng, net.near_lanes.size())];
    } else {
      ps.way = static_cast<uint32_t>(Index(rng, net.lanes.size()));
      ps.point = static_cast<uint32_t>(Index(rng, net.lanes[ps.way].points.size()));
    }
    const Walkway& lane = net.lanes[ps.way];
    const Road& road = world.roads[lane.road];
    Mover m = NewMover(Mode::kDrive, Uniform(rng, 5.0, 12.0));
    m.way = ps.way;
    m.s = std::min(ps.point * lane.ds, lane.length);
    m.oneway = road.oneway;
    const int lanes = std::max(road.lanes, 1);
    const double lw = std::max(road.lane_width, 0.5);
    if (road.oneway) {
      m.dir = 1;
      m.lane_offset = lanes * lw / 2 - lw * (Index(rng, lanes) + 0.5);
    } else {
      m.dir = Chance(rng, 0.5) ? 1 : -1;
      m.lane_offset = lanes >= 2 ? lw * (Index(rng, lanes / 2) + 0.5) : 0.0;
    }
    Actor a;
    a.kind = ActorKind::kCar;
    a.activity = Activity::kDriving;
    a.car = crowd_internal::SampleCarBody(rng);
    a.mover = static_cast<int32_t>(movers.size());
    movers.push_back(std::move(m));
    actors.push_back(std::move(a));
    return true;
  }

  void Spawn() {
    std::vector<std::pair<uint32_t, uint32_t>> far_walls;
    for (uint32_t b = 0; b < world.buildings.size(); ++b) {
      const auto& ring = world.buildings[b].footprint.outer;
      if (ring.size() < 3) continue;
      for (uint32_t e = 0; e < ring.size(); ++e) {
        const Vector2d& p0 = ring[e];
        const Vector2d& p1 = ring[(e + 1) % ring.size()];
        if ((p1 - p0).norm() < 1.5) continue;
        (index.NearRoute(0.5 * (p0 + p1)) ? walls : far_walls).emplace_back(b, e);
      }
    }
    std::vector<uint32_t> far_trees, far_poles;
    for (uint32_t i = 0; i < world.props.size(); ++i) {
      const Prop& prop = world.props[i];
      const bool near = index.NearRoute(prop.position);
      if (prop.kind == PropKind::kTree) (near ? trees : far_trees).push_back(i);
      if (prop.kind == PropKind::kPole) (near ? poles : far_poles).push_back(i);
    }
    // Objects near the route first; the others where there are none.
    if (walls.empty()) walls.swap(far_walls);
    if (trees.empty()) trees.swap(far_trees);
    if (poles.empty()) poles.swap(far_poles);

    const int n = config.pedestrians;
    auto share = [&](double s, int left) {
      return std::min(static_cast<int>(std::lround(s * n)), left);
    };
    int left = n;
    const int n_object = share(config.next_to_object_share, left);
    left -= n_object;
    const int n_standing = share(config.standing_share, left);
    left -= n_standing;
    const int n_crossing = share(config.crossing_share, left);
    left -= n_crossing;
    int n_grouped = share(config.group_share, left);
    left -= n_grouped;
    int n_single = left;

    int standing = n_standing;
    for (int i = 0; i < n_object; ++i) {
      if (!TryNextToObject()) ++standing;
    }
    for (int i = 0; i < standing; ++i) AddStanding();
    for (int i = 0; i < n_crossing; ++i) {
      if (!TryCrosser()) ++n_single;
    }
    while (n_grouped >= 2) {
      int size = n_grouped == 3 || (n_grouped >= 5 && Chance(rng, 0.4)) ? 3 : 2;
      const auto& samples = WaySamples();
      if (size == 3 && !samples.empty()) {
        // A group of three needs 1 m of room across the walkway.
        const PathSample ps = samples[Index(rng, samples.size())];
        if (net.ways[ps.way].half_width < 0.5) size = 2;
      }
      if (!TryWalkers(size)) break;
      n_grouped -= size;
    }
    n_single += n_grouped;
    for (int i = 0; i < n_single; ++i) {
      if (!TryWalkers(1)) AddStanding();
    }
    for (int i = 0; i < config.moving_cars; ++i) {
      if (!TryCar()) break;
    }
  }

  // --- moving --------------------------------------------------------------------------

  void EnterWay(Mover& m, const Link& link, int side) {
    m.mode = Mode::kWay;
    m.way = link.way;
    m.s = link.end == 0 ? 0.0 : net.ways[link.way].length;
    m.dir = link.end == 0 ? 1 : -1;
    m.side = side;
  }

  // At a walkway's end: on to a linked walkway (around a corner) or back.
  void ChooseNext(Mover& m) {
    const Walkway& w = net.ways[m.way];
    const int end = m.dir > 0 ? 1 : 0;
    const auto& options = w.ends[end];
    if (options.empty() || Chance(m.rng, 0.1)) {
      m.dir = -m.dir;
      return;
    }
    const Link link = options[Index(m.rng, options.size())];
    const Walkway& next = net.ways[link.way];
    const int next_dir = link.end == 0 ? 1 : -1;
    // Keep the members' order across the direction of travel.
    const int next_side = m.side * m.dir * next_dir;
    const size_t ia = end == 0 ? 0 : w.points.size() - 1;
    const size_t ib = link.end == 0 ? 0 : next.points.size() - 1;
    m.link_a = w.points[ia];
    m.link_na = w.normals[ia] * m.side;
    m.link_za = w.z[ia];
    m.link_b = next.points[ib];
    m.link_nb = next.normals[ib] * next_side;
    m.link_zb = next.z[ib];
    m.link_length = (m.link_b - m.link_a).norm();
    m.next = link;
    m.next_side = next_side;
    if (m.link_length < 1e-6) {
      EnterWay(m, link, next_side);
    } else {
      m.mode = Mode::kLink;
      m.u = 0.0;
    }
  }

  void Advance(Mover& m, double dt) {
    m.teleported = false;
    double dist = m.speed * dt;
    for (int guard = 0; guard < 16 && dist > 0.0; ++guard) {
      switch (m.mode) {
        case Mode::kWay: {
          const double target = m.dir > 0 ? net.ways[m.way].length : 0.0;
          const double rem = std::abs(target - m.s);
          if (dist < rem) {
            m.s += m.dir * dist;
            return;
          }
          m.s = target;
          dist -= rem;
          ChooseNext(m);
          break;
        }
        case Mode::kLink: {
          const double rem = (1.0 - m.u) * m.link_length;
          if (dist < rem) {
            m.u += dist / m.link_length;
            return;
          }
          dist -= rem;
          EnterWay(m, m.next, m.next_side);
          break;
        }
        case Mode::kCross: {
          if (m.pause > 0.0) {
            m.pause -= dt;
            return;
          }
          const double len = std::max((m.c1 - m.c0).norm(), 1e-6);
          m.u += m.dir * dist / len;
          if (m.u >= 1.0 || m.u <= 0.0) {
            m.u = std::clamp(m.u, 0.0, 1.0);
            m.dir = -m.dir;
            m.pause = Uniform(m.rng, 1.0, 5.0);
          }
          return;
        }
        case Mode::kDrive: {
          const Walkway& lane = net.lanes[m.way];
          const double target = m.dir > 0 ? lane.length : 0.0;
          const double rem = std::abs(target - m.s);
          if (dist < rem) {
            m.s += m.dir * dist;
            return;
          }
          dist -= rem;
          if (m.oneway) {  // wrap to the start
            m.s = 0.0;
            m.teleported = true;
          } else {
            m.s = target;
            m.mode = Mode::kUTurn;
            m.turn = 0.0;
          }
          break;
        }
        case Mode::kUTurn: {
          const double o = std::abs(m.lane_offset), f = std::max(o, 2.5);
          const double arc = kPi * std::sqrt(0.5 * (o * o + f * f));
          const double rem = (kPi - m.turn) / kPi * arc;
          if (dist < rem) {
            m.turn += dist / arc * kPi;
            return;
          }
          dist -= rem;
          m.dir = -m.dir;
          m.mode = Mode::kDrive;
          break;
        }
      }
    }
  }

  MemberPose Member(const Mover& m, double off) const {
    MemberPose p;
    switch (m.mode) {
      case Mode::kWay: {
        const Walkway& w = net.ways[m.way];
        p.position = w.PointAt(m.s) + (m.side * off) * w.NormalAt(m.s);
        p.base_z = w.ZAt(m.s);
        p.travel = m.dir * w.TangentAt(m.s);
        break;
      }
      case Mode::kLink: {
        const Vector2d a = m.link_a + off * m.link_na, b = m.link_b + off * m.link_nb;
        p.position = a + m.u * (b - a);
        p.base_z = m.u < 0.5 ? m.link_za : m.link_zb;
        p.travel = (m.link_b - m.link_a).normalized();
        break;
      }
      case Mode::kCross: {
        p.position = m.c0 + m.u * (m.c1 - m.c0);
        p.base_z = index.SurfaceZ(p.position);
        p.travel = (m.dir * (m.c1 - m.c0)).normalized();
        p.walking = m.pause <= 0.0;
        break;
      }
      case Mode::kDrive: {
        const Walkway& lane = net.lanes[m.way];
        p.travel = m.dir * lane.TangentAt(m.s);
        p.position = lane.PointAt(m.s) - (m.dir * m.lane_offset) * lane.NormalAt(m.s);
        break;
      }
      case Mode::kUTurn: {
        const Walkway& lane = net.lanes[m.way];
        const Vector2d out = m.dir * lane.TangentAt(m.s);
        const Vector2d right = -m.dir * lane.NormalAt(m.s);
        const double o = m.lane_offset, f = std::max(std::abs(o), 2.5);
        p.position = lane.PointAt(m.s) + o * std::cos(m.turn) * right + f * std::sin(m.turn) * out;
        const Vector2d d = -o * std::sin(m.turn) * right + f * std::cos(m.turn) * out;
        p.travel = d.norm() > 1e-9 ? Vector2d(d.normalized()) : out;
        break;
      }
    }
    return p;
  }

  // The actor's state after a step of dt from `prev` (dt = 0: the initial state).
  Kin Pose(const Actor& a, const Kin* prev, double dt) const {
    Kin k = prev != nullptr ? *prev : a.curr;
    k.teleported = false;
    k.velocity.setZero();
    if (a.mover < 0) return k;
    const Mover& m = movers[a.mover];
    const MemberPose mp = Member(m, a.lateral);
    const double target = std::atan2(mp.travel.y(), mp.travel.x());
    if (a.kind == ActorKind::kCar) {
      k.heading = target;
    } else if (prev == nullptr) {
      k.heading = target;
      k.walk = mp.walking ? 1.0 : 0.0;
    } else {
      const double turn =
          std::clamp(WrapAngle(target - k.heading), -kTurnRate * dt, kTurnRate * dt);
      k.heading = WrapAngle(k.heading + turn);
      const double goal = mp.walking ? 1.0 : 0.0;
      k.walk += std::clamp(goal - k.walk, -kWalkBlendRate * dt, kWalkBlendRate * dt);
      k.phase += k.walk * a.gait.stride_frequency * dt;
    }
    if (prev != nullptr && dt > 0.0) {
      k.teleported = m.teleported;
      k.velocity = m.teleported ? Vector2d(m.speed * mp.travel)
                                : Vector2d((mp.position - prev->position) / dt);
    } else if (mp.walking) {
      k.velocity = m.speed * mp.travel;
    }
    k.position = mp.position;
    k.base_z = mp.base_z;
    return k;
  }

  void Step() {
    const double dt = config.time_step;
    for (auto& m : movers) Advance(m, dt);
    for (auto& a : actors) {
      a.prev = a.curr;
      a.curr = Pose(a, &a.prev, dt);
    }
  }

  Kin Now(const Actor& a) const { return Interpolate(a.prev, a.curr, alpha); }

  const WorldDescription& world;
  CrowdConfig config;
  crowd_internal::WorldIndex index;
  crowd_internal::WalkNetwork net;
  std::mt19937_64 rng;
  std::vector<Mover> movers;
  std::vector<Actor> actors;
  std::vector<PathSample> all_ways;
  std::vector<Vector2d> still_spots;
  std::vector<std::pair<uint32_t, uint32_t>> walls;  // (building, edge) near the route
  std::vector<uint32_t> trees, poles;
  int32_t next_group = 0;
  int64_t steps = 0;
  double time = 0.0;
  double alpha = 1.0;  // of the last step at `time`
};

Crowd::Crowd(const WorldDescription& world, std::span<const Vector2d> route,
             const CrowdConfig& config) {
  if (const std::string error = Validate(config); !error.empty()) {
    throw std::invalid_argument("CrowdConfig: " + error);
  }
  impl_ = std::make_unique<Impl>(world, route, config);
}

Crowd::~Crowd() = default;
Crowd::Crowd(Crowd&&) noexcept = default;
Crowd& Crowd::operator=(Crowd&&) noexcept = default;

void Crowd::AdvanceTo(double t) {
  Impl& s = *impl_;
  if (!(t >= s.time) || !std::isfinite(t)) {
    std::ostringstream msg;
    msg << "Crowd::AdvanceTo: t = " << t << " is before time() = " << s.time << " (or not finite)";
    throw std::invalid_argument(msg.str());
  }
  const double dt = s.config.time_step;
  const auto needed = static_cast<int64_t>(std::ceil(t / dt));
  while (s.steps < needed) {
    s.Step();
    ++s.steps;
  }
  s.time = t;
  s.alpha = s.steps == 0 ? 1.0 : std::clamp((t - (s.steps - 1) * dt) / dt, 0.0, 1.0);
}

double Crowd::time() const { return impl_->time; }

void Crowd::Parts(std::vector<BodyPart>& out) const {
  const Impl& s = *impl_;
  out.reserve(out.size() + s.actors.size() * crowd_internal::kPedestrianParts);
  for (size_t i = 0; i < s.actors.size(); ++i) {
    const Actor& a = s.actors[i];
    const Kin k = s.Now(a);
    const auto instance = static_cast<uint32_t>(kDynamicInstanceBase + i);
    if (a.kind == ActorKind::kCar) {
      crowd_internal::AppendCarParts(a.car, k.position, k.base_z, k.heading, instance, out);
      continue;
    }
    crowd_internal::PedestrianPose pose;
    pose.position = k.position;
    pose.base_z = k.base_z;
    pose.heading = k.heading;
    pose.phase = k.phase;
    pose.walk = k.walk;
    pose.time = s.time;
    crowd_internal::AppendPedestrianParts(a.body, a.gait, pose, instance, out);
  }
}

void Crowd::States(std::vector<ActorState>& out) const {
  const Impl& s = *impl_;
  for (size_t i = 0; i < s.actors.size(); ++i) {
    const Actor& a = s.actors[i];
    const Kin k = s.Now(a);
    ActorState st;
    st.instance = static_cast<uint32_t>(kDynamicInstanceBase + i);
    st.kind = a.kind;
    st.activity = a.activity;
    st.group = a.group;
    st.position = k.position;
    st.base_z = k.base_z;
    st.heading = k.heading;
    st.velocity = k.velocity;
    st.height = a.kind == ActorKind::kCar ? a.car.height : a.body.height;
    st.width = a.kind == ActorKind::kCar ? a.car.width : a.body.shoulder_width;
    out.push_back(st);
  }
}

size_t Crowd::size() const { return impl_->actors.size(); }

}  // namespace navgraph::sim
