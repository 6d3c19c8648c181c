#include "sim/crowd/network.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace navgraph::sim::crowd_internal {
namespace {

using Eigen::Vector2d;

constexpr double kSpacing = 0.5;             // [m] between walkway points
constexpr double kLinkRadius = 4.0;          // [m]: walkway ends this close are linked
constexpr double kBuildingClearance = 0.35;  // [m] of a walker's centre from a wall
constexpr double kMinWalkway = 2.0;          // [m]

void BoxOf(std::span<const Vector2d> points, double grow, Vector2d& lo, Vector2d& hi) {
  lo = Vector2d::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  lo.array() -= grow;
  hi.array() += grow;
}

Vector2d Centroid(std::span<const Vector2d> ring) {
  double a = 0.0;
  Vector2d c = Vector2d::Zero();
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const double w = ring[j].x() * ring[i].y() - ring[i].x() * ring[j].y();
    a += w;
    c += w * (ring[j] + ring[i]);
  }
  if (std::abs(a) < 1e-9) {
    c.setZero();
    for (const auto& p : ring) c += p;
    return c / static_cast<double>(ring.size());
  }
  return c / (3.0 * a);
}

// A candidate path and what each of its points must satisfy.
struct Candidate {
  std::vector<Vector2d> line;
  double half_width = 0.5;
  double road_margin = 0.25;  // clearance from carriageways
  int32_t road = -1;
  const Area* area = nullptr;  // points must lie inside it
};

Walkway MakeWalkway(std::vector<Vector2d> points, const Candidate& c, const WorldIndex& index) {
  Walkway w;
  w.points = std::move(points);
  const size_t n = w.points.size();
  w.length = Length(w.points);
  w.ds = w.length / static_cast<double>(n - 1);
  w.half_width = c.half_width;
  w.road = c.road;
  w.normals.resize(n);
  w.z.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Vector2d d = w.points[std::min(i + 1, n - 1)] - w.points[i == 0 ? 0 : i - 1];
    const double len = d.norm();
    w.normals[i] = len > 1e-12 ? Vector2d(-d.y() / len, d.x() / len) : Vector2d::UnitY();
    w.z[i] = index.SurfaceZ(w.points[i]);
  }
  return w;
}

// The runs of valid points of a candidate, each a walkway.
void CutIntoWalkways(const Candidate& c, const WorldIndex& index, std::vector<Walkway>& out) {
  if (c.line.size() < 2) return;
  const std::vector<Vector2d> pts = Resample(c.line, kSpacing);
  std::vector<Vector2d> run;
  auto flush = [&] {
    if (run.size() >= 2 && Length(run) >= kMinWalkway) {
      out.push_back(MakeWalkway(run, c, index));
    }
    run.clear();
  };
  for (const auto& p : pts) {
    bool ok = !index.InBuilding(p, kBuildingClearance) && !index.InCarriageway(p, c.road_margin);
    if (ok && c.area != nullptr) {
      ok = InsidePolygon(p, c.area->polygon) && DistanceToRing(p, c.area->polygon.outer) > 0.3;
    }
    if (ok) {
      run.push_back(p);
    } else {
      flush();
    }
  }
  flush();
}

bool LinkClear(const Vector2d& a, const Vector2d& b, const WorldIndex& index) {
  const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.25)));
  for (int k = 0; k <= steps; ++k) {
    const Vector2d p = a + (b - a) * (static_cast<double>(k) / steps);
    if (index.InBuilding(p, 0.3) || index.InCarriageway(p, 0.0)) return false;
  }
  return true;
}

void LinkEnds(std::vector<Walkway>& ways, const WorldIndex& index) {
  Grid grid(2.0 * kLinkRadius);
  auto end_point = [&](uint32_t w, int e) -> const Vector2d& {
    return e == 0 ? ways[w].points.front() : ways[w].points.back();
  };
  for (uint32_t w = 0; w < ways.size(); ++w) {
    for (int e = 0; e < 2; ++e) {
      const Vector2d& p = end_point(w, e);
      grid.Insert(p.array() - kLinkRadius, p.array() + kLinkRadius, 2 * w + e);
    }
  }
  std::vector<uint32_t> near;
  for (uint32_t w = 0; w < ways.size(); ++w) {
    for (int e = 0; e < 2; ++e) {
      const Vector2d& p = end_point(w, e);
      grid.Query(p, near);
      for (const uint32_t item : near) {
        const uint32_t ow = item / 2;
        const int oe = static_cast<int>(item % 2);
        if (ow == w && oe == e) continue;
        const Vector2d& q = end_point(ow, oe);
        const double d = (q - p).norm();
        if (d > kLinkRadius || (ow == w && d > 0.5)) continue;
        if (!LinkClear(p, q, index)) continue;
        ways[w].ends[e].push_back(Link{ow, static_cast<uint8_t>(oe)});
      }
    }
  }
}

void AddFallbackWalkways(std::span<const Vector2d> route, const WorldIndex& index,
                         std::vector<Walkway>& ways) {
  std::vector<Candidate> candidates;
  if (route.size() >= 2) {
    for (const double side : {-3.0, 3.0}) {
      Candidate c;
      c.line = OffsetPolyline(route, side);
      c.half_width = 0.8;
      candidates.push_back(std::move(c));
    }
  } else {
    const WorldDescription& world = index.world();
    Vector2d centre = route.size() == 1 ? route[0] : 0.5 * (world.min + world.max);
    if (!centre.allFinite()) centre.setZero();
    const Vector2d extent = world.max - world.min;
    double half = 0.25 * std::min(extent.x(), extent.y());
    if (!(half >= 5.0)) half = 10.0;
    half = std::min(half, 20.0);
    Candidate c;
    c.line = {centre + Vector2d(-half, -half), centre + Vector2d(half, -half),
              centre + Vector2d(half, half), centre + Vector2d(-half, half),
              centre + Vector2d(-half, -half)};
    c.half_width = 0.8;
    candidates.push_back(std::move(c));
  }
  for (const auto& c : candidates) CutIntoWalkways(c, index, ways);
}

std::vector<PathSample> NearSamples(const std::vector<Walkway>& ways, const WorldIndex& index) {
  std::vector<PathSample> out;
  for (uint32_t w = 0; w < ways.size(); ++w) {
    for (uint32_t i = 0; i < ways[w].points.size(); ++i) {
      if (index.NearRoute(ways[w].points[i])) out.push_back(PathSample{w, i});
    }
  }
  return out;
}

}  // namespace

WorldIndex::WorldIndex(const WorldDescription& world, std::span<const Vector2d> route,
                       double near_route)
    : world_(world), route_(route.begin(), route.end()), near_route_(near_route) {
  Vector2d lo, hi;
  for (uint32_t r = 0; r < world.roads.size(); ++r) {
    const Road& road = world.roads[r];
    const auto first = static_cast<uint32_t>(road_segments_.size());
    const double grow = road.carriageway_width() / 2 + std::max(road.sidewalk_width, 0.0) + 1.0;
    for (size_t i = 0; i + 1 < road.centerline.size(); ++i) {
      const Vector2d a = road.centerline[i];
      const Vector2d b = road.centerline[i + 1];
      roads_.Insert(a.cwiseMin(b).array() - grow, a.cwiseMax(b).array() + grow,
                    static_cast<uint32_t>(road_segments_.size()));
      road_segments_.push_back(Segment{r, a, b});
    }
    road_ranges_.emplace_back(first, static_cast<uint32_t>(road_segments_.size()));
  }
  for (uint32_t b = 0; b < world.buildings.size(); ++b) {
    const auto& outer = world.buildings[b].footprint.outer;
    if (outer.size() < 3) continue;
    BoxOf(outer, 1.0, lo, hi);
    buildings_.Insert(lo, hi, b);
  }
  for (uint32_t a = 0; a < world.areas.size(); ++a) {
    const auto& outer = world.areas[a].polygon.outer;
    if (outer.size() < 3) continue;
    BoxOf(outer, 0.0, lo, hi);
    areas_.Insert(lo, hi, a);
  }
  for (size_t i = 0; i < route_.size(); ++i) {
    const Vector2d a = route_[i];
    const Vector2d b = route_[i + 1 < route_.size() ? i + 1 : i];
    if (route_.size() > 1 && i + 1 == route_.size()) break;
    route_grid_.Insert(a.cwiseMin(b).array() - near_route_, a.cwiseMax(b).array() + near_route_,
                       static_cast<uint32_t>(route_segments_.size()));
    route_segments_.emplace_back(a, b);
  }
}

double WorldIndex::RoadDistance(size_t road, const Vector2d& p) const {
  double best = std::numeric_limits<double>::infinity();
  const auto [first, last] = road_ranges_[road];
  for (uint32_t s = first; s < last; ++s) {
    best = std::min(best, DistanceToSegment(p, road_segments_[s].a, road_segments_[s].b));
  }
  if (first == last && !world_.roads[road].centerline.empty()) {
    best = (world_.roads[road].centerline[0] - p).norm();
  }
  return best;
}

bool WorldIndex::InCarriageway(const Vector2d& p, double margin) const {
  roads_.Query(p, scratch_);
  for (const uint32_t s : scratch_) {
    const Road& road = world_.roads[road_segments_[s].road];
    if (!Drivable(road)) continue;
    if (DistanceToSegment(p, road_segments_[s].a, road_segments_[s].b) <
        road.carriageway_width() / 2 + margin) {
      return true;
    }
  }
  return false;
}

bool WorldIndex::InBuilding(const Vector2d& p, double margin) const {
  buildings_.Query(p, scratch_);
  for (const uint32_t b : scratch_) {
    const Polygon& footprint = world_.buildings[b].footprint;
    if (InsidePolygon(p, footprint) || DistanceToRing(p, footprint.outer) < margin) return true;
    for (const auto& hole : footprint.holes) {
      if (DistanceToRing(p, hole) < margin) return true;
    }
  }
  return false;
}

double WorldIndex::SurfaceZ(const Vector2d& p) const {
  roads_.Query(p, scratch_);
  double kerb = -1.0;
  for (const uint32_t s : scratch_) {
    const Road& road = world_.roads[road_segments_[s].road];
    const double d = DistanceToSegment(p, road_segments_[s].a, road_segments_[s].b);
    if (!Drivable(road)) continue;
    if (d < road.carriageway_width() / 2) return 0.0;
    if (road.sidewalk_width > 0 && d <= road.carriageway_width() / 2 + road.sidewalk_width) {
      kerb = std::max(kerb, road.kerb_height);
    }
  }
  if (kerb >= 0.0) return kerb;
  areas_.Query(p, scratch_);
  for (const uint32_t a : scratch_) {
    if (InsidePolygon(p, world_.areas[a].polygon)) return world_.areas[a].elevation;
  }
  return 0.0;
}

bool WorldIndex::NearRoute(const Vector2d& p) const {
  if (route_.empty()) return true;
  route_grid_.Query(p, scratch_);
  for (const uint32_t s : scratch_) {
    if (DistanceToSegment(p, route_segments_[s].first, route_segments_[s].second) <= near_route_) {
      return true;
    }
  }
  return false;
}

void Walkway::Locate(double s, size_t& i, double& f) const {
  const double u = std::clamp(s / ds, 0.0, static_cast<double>(points.size() - 1));
  i = std::min(static_cast<size_t>(u), points.size() - 2);
  f = u - static_cast<double>(i);
}

Vector2d Walkway::PointAt(double s) const {
  size_t i;
  double f;
  Locate(s, i, f);
  return points[i] + f * (points[i + 1] - points[i]);
}

Vector2d Walkway::NormalAt(double s) const {
  size_t i;
  double f;
  Locate(s, i, f);
  const Vector2d n = (1.0 - f) * normals[i] + f * normals[i + 1];
  const double len = n.norm();
  return len > 1e-9 ? Vector2d(n / len) : normals[i];
}

Vector2d Walkway::TangentAt(double s) const {
  const Vector2d n = NormalAt(s);
  return Vector2d(n.y(), -n.x());
}

double Walkway::ZAt(double s) const {
  size_t i;
  double f;
  Locate(s, i, f);
  return f < 0.5 ? z[i] : z[i + 1];
}

WalkNetwork BuildWalkNetwork(const WorldIndex& index, std::span<const Vector2d> route) {
  const WorldDescription& world = index.world();
  WalkNetwork net;
  std::vector<Candidate> candidates;
  for (uint32_t r = 0; r < world.roads.size(); ++r) {
    const Road& road = world.roads[r];
    if (road.centerline.size() < 2) continue;
    const double half = road.carriageway_width() / 2;
    if (WorldIndex::Drivable(road)) {
      if (!(road.sidewalk_width > 0.3)) continue;
      for (const double side : {1.0, -1.0}) {  // +1: left of the centerline's direction
        if (!(side > 0 ? road.sidewalk_left : road.sidewalk_right)) continue;
        Candidate c;
        c.line = OffsetPolyline(road.centerline, side * (half + road.sidewalk_width / 2));
        c.half_width = std::max(road.sidewalk_width / 2 - 0.3, 0.05);
        c.road_margin = std::clamp(road.sidewalk_width / 2 - 0.05, 0.0, 0.25);
        c.road = static_cast<int32_t>(r);
        candidates.push_back(std::move(c));
      }
    } else {
      Candidate c;
      c.line = road.centerline;
      c.half_width = std::max(half + road.sidewalk_width - 0.3, 0.2);
      c.road = static_cast<int32_t>(r);
      candidates.push_back(std::move(c));
    }
  }
  for (const Area& area : world.areas) {
    const auto& outer = area.polygon.outer;
    if (outer.size() < 3 || std::abs(SignedArea(outer)) < 100.0) continue;
    const Vector2d centre = Centroid(outer);
    Candidate c;
    for (const auto& p : outer) c.line.push_back(centre + 0.6 * (p - centre));
    c.line.push_back(c.line.front());
    c.half_width = 0.8;
    c.area = &area;
    candidates.push_back(std::move(c));
  }
  for (const auto& c : candidates) CutIntoWalkways(c, index, net.ways);
  if (net.ways.empty()) AddFallbackWalkways(route, index, net.ways);
  LinkEnds(net.ways, index);
  net.near_ways = NearSamples(net.ways, index);

  for (uint32_t r = 0; r < world.roads.size(); ++r) {
    const Road& road = world.roads[r];
    if (!WorldIndex::Drivable(road) || road.centerline.size() < 2) continue;
    if (Length(road.centerline) < 15.0) continue;
    Candidate c;
    c.road = static_cast<int32_t>(r);
    c.half_width = road.carriageway_width() / 2;
    net.lanes.push_back(MakeWalkway(Resample(road.centerline, 1.0), c, index));
  }
  net.near_lanes = NearSamples(net.lanes, index);
  return net;
}

}  // namespace navgraph::sim::crowd_internal
