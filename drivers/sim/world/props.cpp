#include "sim/world/props.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/random.hpp"
#include "navgraph/base/violation.hpp"
#include "sim/world/geometry2d.hpp"

namespace navgraph::sim {
namespace {

using geom::Ring;
using Vec = Eigen::Vector2d;

struct Box {
  Vec lo, hi;
};

Box BoxOf(const Ring& r, double grow = 0.0) {
  Box b{Vec::Constant(std::numeric_limits<double>::infinity()),
        Vec::Constant(-std::numeric_limits<double>::infinity())};
  for (const Vec& p : r) b.lo = b.lo.cwiseMin(p), b.hi = b.hi.cwiseMax(p);
  b.lo -= Vec::Constant(grow), b.hi += Vec::Constant(grow);
  return b;
}

// A uniform grid of buckets over the world's bounds; items outside go to the border cells.
class GridIndex {
 public:
  GridIndex(const Vec& lo, const Vec& hi, double cell) : lo_(lo), cell_(cell) {
    nx_ = std::clamp(static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)), 1, 4096);
    ny_ = std::clamp(static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)), 1, 4096);
    cells_.resize(static_cast<size_t>(nx_) * ny_);
  }
  void Insert(const Box& b, int item) {
    ForCells(b, [&](std::vector<int>& c) { c.push_back(item); });
  }
  // Items whose boxes share a cell with b, ascending, each once.
  const std::vector<int>& Query(const Box& b) {
    out_.clear();
    ForCells(b, [&](std::vector<int>& c) { out_.insert(out_.end(), c.begin(), c.end()); });
    std::sort(out_.begin(), out_.end());
    out_.erase(std::unique(out_.begin(), out_.end()), out_.end());
    return out_;
  }

 private:
  template <typename F>
  void ForCells(const Box& b, F&& f) {
    auto cx = [&](double x) {
      return std::clamp(static_cast<int>(std::floor((x - lo_.x()) / cell_)), 0, nx_ - 1);
    };
    auto cy = [&](double y) {
      return std::clamp(static_cast<int>(std::floor((y - lo_.y()) / cell_)), 0, ny_ - 1);
    };
    for (int j = cy(b.lo.y()); j <= cy(b.hi.y()); ++j) {
      for (int i = cx(b.lo.x()); i <= cx(b.hi.x()); ++i)
        f(cells_[static_cast<size_t>(j) * nx_ + i]);
    }
  }
  Vec lo_;
  double cell_;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> cells_;
  std::vector<int> out_;
};

// True if two convex rings are at least `gap` apart along one of their edge normals (a
// sufficient test: projections never exaggerate the distance).
bool ConvexApart(const Ring& a, const Ring& b, double gap) {
  for (const Ring* r : {&a, &b}) {
    for (size_t i = 0; i < r->size(); ++i) {
      const Vec e = (*r)[(i + 1) % r->size()] - (*r)[i];
      if (e.squaredNorm() < 1e-18) continue;
      const Vec n = Vec(e.y(), -e.x()).normalized();
      double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
      for (const Vec& p : a) amin = std::min(amin, n.dot(p)), amax = std::max(amax, n.dot(p));
      for (const Vec& p : b) bmin = std::min(bmin, n.dot(p)), bmax = std::max(bmax, n.dot(p));
      if (bmin - amax >= gap || amin - bmax >= gap) return true;
    }
  }
  return false;
}

// A point of a polyline at arc length s: position, unit direction, segment index.
struct Station {
  Vec p, d;
  size_t seg;
  double seg_s, seg_len;  // along its segment
};

std::vector<double> Cumulative(const Ring& line) {
  std::vector<double> c{0.0};
  for (size_t i = 0; i + 1 < line.size(); ++i)
    c.push_back(c.back() + (line[i + 1] - line[i]).norm());
  return c;
}

Station At(const Ring& line, const std::vector<double>& cum, double s) {
  size_t i = std::upper_bound(cum.begin(), cum.end(), s) - cum.begin();
  i = std::clamp<size_t>(i, 1, line.size() - 1) - 1;
  const double len = cum[i + 1] - cum[i];
  const Vec d = len > 1e-12 ? Vec((line[i + 1] - line[i]) / len) : Vec(1.0, 0.0);
  const double t = std::clamp(s - cum[i], 0.0, len);
  return {line[i] + t * d, d, i, t, len};
}

class Placer {
 public:
  Placer(WorldDescription& w, const PropConfig& c)
      : w_(w),
        c_(c),
        rng_(c.seed),
        roads_index_(Lo(w), Hi(w), 24.0),
        buildings_index_(Lo(w), Hi(w), 24.0),
        props_index_(Lo(w), Hi(w), 12.0) {
    for (size_t r = 0; r < w.roads.size(); ++r) {
      const Road& road = w.roads[r];
      const double hb = 0.5 * road.carriageway_width() + road.sidewalk_width;
      for (size_t i = 0; i + 1 < road.centerline.size(); ++i) {
        segments_.push_back({static_cast<int>(r), road.centerline[i], road.centerline[i + 1]});
        roads_index_.Insert(BoxOf({road.centerline[i], road.centerline[i + 1]}, hb),
                            static_cast<int>(segments_.size()) - 1);
      }
    }
    for (size_t b = 0; b < w.buildings.size(); ++b) {
      buildings_index_.Insert(BoxOf(w.buildings[b].footprint.outer), static_cast<int>(b));
    }
    for (const Prop& p : w.props) AddFootprint(PropFootprint(p));
    uint32_t id = 0;
    for (const auto& x : w.buildings) id = std::max(id, x.id);
    for (const auto& x : w.roads) id = std::max(id, x.id);
    for (const auto& x : w.areas) id = std::max(id, x.id);
    for (const auto& x : w.crossings) id = std::max(id, x.id);
    for (const auto& x : w.props) id = std::max(id, x.id);
    next_id_ = id + 1;
  }

  void Run() {
    if (c_.crossing_bollards) CrossingBollards();
    SquareBollards();
    for (size_t r = 0; r < w_.roads.size(); ++r) {
      const Road& road = w_.roads[r];
      if (road.kind == RoadKind::kPedestrian || road.sidewalk_width <= 0.0) continue;
      for (int side : {1, -1}) {  // +1: right of the centerline's direction
        if (!(side > 0 ? road.sidewalk_right : road.sidewalk_left)) continue;
        StreetTrees(r, side);
        Poles(r, side);
      }
    }
    for (size_t r = 0; r < w_.roads.size(); ++r) {
      if (w_.roads[r].kind != RoadKind::kResidential || w_.roads[r].lanes < 2) continue;
      for (int side : {1, -1}) ParkedCars(r, side);
    }
    Benches();
    ParkTrees();
  }

 private:
  struct Segment {
    int road;
    Vec a, b;
  };

  static Vec Lo(const WorldDescription& w) { return w.min - Vec::Constant(50.0); }
  static Vec Hi(const WorldDescription& w) {
    return w.max.cwiseMax(w.min + Vec::Constant(1.0)) + Vec::Constant(50.0);
  }

  void AddFootprint(Ring f) {
    props_index_.Insert(BoxOf(f), static_cast<int>(footprints_.size()));
    footprints_.push_back(std::move(f));
  }

  uint32_t Add(Prop p) {
    if (next_id_ >= kDynamicInstanceBase) {
      throw std::runtime_error("PlaceProps: instance ids exhausted");
    }
    p.id = next_id_++;
    AddFootprint(PropFootprint(p));
    w_.props.push_back(p);
    return p.id;
  }

  // Distance from q to the nearest building's solid part (outer minus holes), up to `limit`.
  double BuildingDistance(const Vec& q, double limit) {
    double best = limit;
    for (int b : buildings_index_.Query({q - Vec::Constant(limit), q + Vec::Constant(limit)})) {
      const Polygon& fp = w_.buildings[b].footprint;
      double d = geom::PointRingDistance(q, fp.outer);
      if (d == 0.0) {
        for (const auto& h : fp.holes) {
          if (geom::PointInRing(q, h)) d = geom::PointRingBoundaryDistance(q, h);
        }
      }
      best = std::min(best, d);
    }
    return best;
  }

  bool ClearOfBuildings(const Ring& f, double clearance) {
    const Box box = BoxOf(f, clearance);
    for (int b : buildings_index_.Query(box)) {
      const Polygon& fp = w_.buildings[b].footprint;
      if (geom::RingRingDistance(f, fp.outer) >= clearance) continue;
      // Inside a courtyard and clear of its walls?
      bool in_hole = false;
      for (const auto& h : fp.holes) {
        bool all = true;
        for (const Vec& p : f) all = all && geom::PointInRing(p, h);
        if (all) {
          double d = 1e300;
          for (const Vec& p : f) d = std::min(d, geom::PointRingBoundaryDistance(p, h));
          in_hole = d >= clearance;
        }
      }
      if (!in_hole) return false;
    }
    return true;
  }

  bool ClearOfProps(const Ring& f, double gap) {
    for (int k : props_index_.Query(BoxOf(f, gap))) {
      if (!ConvexApart(f, footprints_[k], gap)) return false;
    }
    return true;
  }

  // No part of f within `extra` of a carriageway (skipping road `except`, or within
  // `except_extra` of it when except_extra >= 0).
  bool ClearOfCarriageways(const Ring& f, double extra, int except = -1,
                           double except_extra = -1.0) {
    Vec c = Vec::Zero();
    for (const Vec& p : f) c += p;
    c /= static_cast<double>(f.size());
    double rad = 0.0;
    for (const Vec& p : f) rad = std::max(rad, (p - c).norm());
    for (int s : roads_index_.Query(BoxOf(f, extra + 30.0))) {
      const Segment& seg = segments_[s];
      const Road& road = w_.roads[seg.road];
      double need = 0.5 * road.carriageway_width() + extra;
      if (seg.road == except) {
        if (except_extra < 0.0) continue;
        need = 0.5 * road.carriageway_width() + except_extra;
      }
      if (geom::PointSegmentDistance(c, seg.a, seg.b) - rad < need) return false;
    }
    return true;
  }

  // Outside every crossing grown by (dl across the road, dw along it).
  bool ClearOfCrossings(const Ring& f, double dl, double dw) {
    for (const Crossing& x : w_.crossings) {
      const Vec u = x.along.normalized();
      if ((x.center - f[0]).norm() > 0.5 * x.length + 0.5 * x.width + dl + dw + 10.0) continue;
      const Ring zone = geom::OrientedRect(x.center, u, 0.5 * x.length + dl, 0.5 * x.width + dw);
      if (!ConvexApart(f, zone, 0.0)) return false;
    }
    return true;
  }

  bool OnSidewalk(const Vec& q, size_t r) {
    const Road& road = w_.roads[r];
    const double d = geom::PointPolylineDistance(q, road.centerline);
    const double cw = 0.5 * road.carriageway_width();
    return d > cw && d < cw + road.sidewalk_width;
  }

  void CrossingBollards() {
    for (const Crossing& x : w_.crossings) {
      const Vec u = x.along.normalized(), v(-u.y(), u.x());
      for (int end : {-1, 1}) {
        for (int s : {-1, 1}) {
          Prop p;
          p.kind = PropKind::kBollard;
          p.position = x.center + end * u * (0.5 * x.length + 0.6) + s * v * (0.5 * x.width + 0.4);
          p.size = {rng_.Uniform(0.8, 1.0), rng_.Uniform(0.08, 0.12), 0.0};
          p.base_z = KerbAt(p.position);
          TryStatic(p, 0.2);
        }
      }
    }
  }

  // The kerb height of the sidewalk a point stands on (0 if on none).
  double KerbAt(const Vec& q) {
    for (int s : roads_index_.Query({q, q})) {
      const Road& road = w_.roads[segments_[s].road];
      const double d = geom::PointSegmentDistance(q, segments_[s].a, segments_[s].b);
      const double cw = 0.5 * road.carriageway_width();
      if (d > cw && d < cw + road.sidewalk_width) return road.kerb_height;
    }
    return 0.0;
  }

  // Adds p if its footprint is clear of carriageways, buildings, crossings and props.
  bool TryStatic(const Prop& p, double carriageway_gap) {
    const Ring f = PropFootprint(p);
    if (!ClearOfCarriageways(f, carriageway_gap)) return false;
    if (!ClearOfBuildings(f, 0.3)) return false;
    if (!ClearOfCrossings(f, 0.0, 0.0)) return false;
    if (!ClearOfProps(f, c_.min_gap)) return false;
    Add(p);
    return true;
  }

  void SquareBollards() {
    if (c_.square_bollards <= 0) return;
    for (const Area& a : w_.areas) {
      if (a.surface != Surface::kPaving) continue;
      const Ring& ring = a.polygon.outer;
      const double sign = geom::SignedArea(ring) >= 0.0 ? 1.0 : -1.0;
      for (size_t i = 0; i < ring.size(); ++i) {
        const Vec e = ring[(i + 1) % ring.size()] - ring[i];
        if (e.norm() < 12.0) continue;
        const Vec d = e.normalized(), in = sign * Vec(-d.y(), d.x());
        const Vec mid = ring[i] + 0.5 * e;
        for (int k = 0; k < c_.square_bollards; ++k) {
          Prop p;
          p.kind = PropKind::kBollard;
          p.position = mid + in * 0.6 + d * (1.6 * (k - 0.5 * (c_.square_bollards - 1)));
          p.size = {rng_.Uniform(0.8, 1.0), rng_.Uniform(0.08, 0.12), 0.0};
          p.base_z = a.elevation;
          TryStatic(p, 0.3);
        }
      }
    }
  }

  void StreetTrees(size_t r, int side) {
    const Road& road = w_.roads[r];
    const Ring& line = road.centerline;
    const auto cum = Cumulative(line);
    const double off = std::min(c_.tree_kerb_offset, 0.5 * road.sidewalk_width);
    const double lateral = 0.5 * road.carriageway_width() + off;
    for (double s = rng_.Uniform(0.0, c_.tree_spacing_max); s < cum.back();
         s += rng_.Uniform(c_.tree_spacing_min, c_.tree_spacing_max)) {
      if (rng_.Chance(c_.tree_gap_share)) continue;
      const Station st = At(line, cum, s);
      const Vec n(st.d.y(), -st.d.x());  // right of the direction of travel
      Prop p;
      p.kind = PropKind::kTree;
      p.position = st.p + side * lateral * n;
      p.base_z = road.kerb_height;
      p.size = {rng_.Uniform(c_.tree_height_min, c_.tree_height_max), rng_.Uniform(0.12, 0.25),
                rng_.Uniform(c_.crown_radius_min, c_.crown_radius_max)};
      if (!OnSidewalk(p.position, r)) continue;
      // The crown keeps clear of walls.
      const double wall = BuildingDistance(p.position, 10.0);
      p.size[2] = std::min(p.size[2], wall - 0.3);
      if (p.size[2] < 1.0) continue;
      const Ring f = PropFootprint(p);
      if (!ClearOfCarriageways(f, 0.2)) continue;
      if (!ClearOfCrossings(f, 2.5, 1.0)) continue;
      if (!ClearOfProps(f, c_.min_gap + 0.5)) continue;  // the tree pit
      Add(p);
    }
  }

  void Poles(size_t r, int side) {
    const Road& road = w_.roads[r];
    const Ring& line = road.centerline;
    const auto cum = Cumulative(line);
    const double off = std::min(c_.pole_kerb_offset, 0.5 * road.sidewalk_width);
    const double lateral = 0.5 * road.carriageway_width() + off;
    for (double s = rng_.Uniform(0.0, c_.pole_spacing_max); s < cum.back();
         s += rng_.Uniform(c_.pole_spacing_min, c_.pole_spacing_max)) {
      Prop p;
      p.kind = PropKind::kPole;
      p.base_z = road.kerb_height;
      p.size = {rng_.Uniform(c_.pole_height_min, c_.pole_height_max), rng_.Uniform(0.08, 0.12),
                0.0};
      // Shift along the kerb to a free spot.
      for (double shift : {0.0, 1.0, -1.0, 2.0, -2.0, 3.0, -3.0, 4.5, -4.5, 6.0, -6.0}) {
        const Station st = At(line, cum, std::clamp(s + shift, 0.0, cum.back()));
        const Vec n(st.d.y(), -st.d.x());
        p.position = st.p + side * lateral * n;
        if (!OnSidewalk(p.position, r)) continue;
        const Ring f = PropFootprint(p);
        if (!ClearOfCarriageways(f, 0.2) || !ClearOfBuildings(f, 0.3) ||
            !ClearOfCrossings(f, 2.0, 0.8) || !ClearOfProps(f, c_.min_gap)) {
          continue;
        }
        Add(p);
        break;
      }
    }
  }

  void ParkedCars(size_t r, int side) {
    const Road& road = w_.roads[r];
    const Ring& line = road.centerline;
    const auto cum = Cumulative(line);
    const double cw = 0.5 * road.carriageway_width();
    double s = rng_.Uniform(0.0, 6.0);
    while (s < cum.back()) {
      const double len = rng_.Uniform(c_.car_length_min, c_.car_length_max);
      const double wid = rng_.Uniform(c_.car_width_min, c_.car_width_max);
      const double gap = rng_.Uniform(0.8, 1.8);
      const double p_slot = std::min(1.0, c_.parked_car_share * (len + gap) / len);
      const bool want = rng_.Chance(p_slot);
      const Station st = At(line, cum, s + 0.5 * len);
      const bool one_segment = st.seg_s >= 0.5 * len && st.seg_s + 0.5 * len <= st.seg_len;
      if (want && one_segment && s + len <= cum.back()) {
        const Vec n(st.d.y(), -st.d.x());
        Prop p;
        p.kind = PropKind::kParkedCar;
        p.position = st.p + side * (cw - c_.parked_car_kerb_gap - 0.5 * wid) * n;
        p.heading = std::atan2(side * st.d.y(), side * st.d.x());
        p.base_z = 0.0;
        p.size = {len, wid, rng_.Uniform(c_.car_height_min, c_.car_height_max)};
        const Ring f = PropFootprint(p);
        // Off the other roads' carriageways and sidewalks by the clearance (junctions),
        // inside the own carriageway.
        bool ok = ClearOfBuildings(f, 0.5) && ClearOfCrossings(f, 0.0, c_.parked_car_clearance) &&
                  ClearOfProps(f, c_.min_gap);
        if (ok) {
          for (int k : roads_index_.Query(BoxOf(f, 40.0))) {
            const Segment& seg = segments_[k];
            if (seg.road == static_cast<int>(r)) continue;
            const Road& q = w_.roads[seg.road];
            const double need =
                0.5 * q.carriageway_width() + q.sidewalk_width + c_.parked_car_clearance;
            for (const Vec& v : f) {
              if (geom::PointSegmentDistance(v, seg.a, seg.b) < need) ok = false;
            }
          }
        }
        if (ok) {
          for (const Vec& v : f) {
            if (geom::PointPolylineDistance(v, line) > cw - 0.05) ok = false;
          }
        }
        if (ok) {
          Add(p);
          s += len + gap;
          continue;
        }
      }
      s += want ? 1.0 : len + gap;
    }
  }

  bool InSurface(const Vec& q, Surface s) {
    for (const Area& a : w_.areas) {
      if (a.surface != s || !geom::PointInRing(q, a.polygon.outer)) continue;
      bool in_hole = false;
      for (const auto& h : a.polygon.holes) in_hole = in_hole || geom::PointInRing(q, h);
      if (!in_hole) return true;
    }
    return false;
  }

  void Benches() {
    for (const Area& a : w_.areas) {
      const bool path = a.surface == Surface::kGravel;
      const bool square = a.surface == Surface::kPaving;
      if (!path && !square) continue;
      const Ring& ring = a.polygon.outer;
      const double sign = geom::SignedArea(ring) >= 0.0 ? 1.0 : -1.0;
      for (size_t i = 0; i < ring.size(); ++i) {
        const Vec e = ring[(i + 1) % ring.size()] - ring[i];
        const double len = e.norm();
        if (len < (path ? 8.0 : 15.0)) continue;
        const Vec d = e / len, in = sign * Vec(-d.y(), d.x());
        for (double s = 0.5 * c_.bench_spacing; s + 2.0 < len; s += c_.bench_spacing) {
          if (!rng_.Chance(c_.bench_share)) continue;
          Prop p;
          p.kind = PropKind::kBench;
          p.size = {rng_.Uniform(1.6, 2.0), rng_.Uniform(0.5, 0.7), rng_.Uniform(0.8, 0.9)};
          // Path benches stand on the lawn beside the path, square benches inside the edge;
          // both face the path or square.
          const double lateral = path ? -(0.6 + 0.5 * p.size[1]) : 2.5;
          p.position = ring[i] + d * s + in * lateral;
          p.heading = std::atan2(d.y(), d.x());
          p.base_z = a.elevation;
          if (path && !InSurface(p.position, Surface::kGrass)) continue;
          if (square && !geom::PointInRing(p.position, ring)) continue;
          TryStatic(p, 0.5);
        }
      }
    }
  }

  void ParkTrees() {
    for (const Area& a : w_.areas) {
      if (a.surface != Surface::kGrass) continue;
      const Ring& ring = a.polygon.outer;
      const double area = std::abs(geom::SignedArea(ring));
      const int want = std::min(c_.park_trees_max, static_cast<int>(area * c_.park_tree_density));
      if (want <= 0) continue;
      const Box box = BoxOf(ring);
      std::vector<Vec> placed;
      for (int attempt = 0; attempt < 8 * want && static_cast<int>(placed.size()) < want;
           ++attempt) {
        const Vec q(rng_.Uniform(box.lo.x(), box.hi.x()), rng_.Uniform(box.lo.y(), box.hi.y()));
        if (!geom::PointInRing(q, ring) || geom::PointRingBoundaryDistance(q, ring) < 1.0) continue;
        bool in_hole = false;
        for (const auto& h : a.polygon.holes) {
          in_hole = in_hole || geom::PointRingDistance(q, h) < 1.0;
        }
        if (in_hole) continue;
        bool near = false;
        for (const Vec& o : placed) near = near || (o - q).norm() < c_.park_tree_spacing;
        if (near) continue;
        Prop p;
        p.kind = PropKind::kTree;
        p.position = q;
        p.base_z = a.elevation;
        p.size = {rng_.Uniform(c_.tree_height_min, c_.tree_height_max * 1.3),
                  rng_.Uniform(0.15, 0.35),
                  rng_.Uniform(c_.crown_radius_min * 1.2, c_.crown_radius_max * 1.4)};
        p.size[2] = std::min(p.size[2], BuildingDistance(q, 10.0) - 0.3);
        if (p.size[2] < 1.0) continue;
        const Ring f = PropFootprint(p);
        if (!ClearOfCarriageways(f, 1.0) || !ClearOfProps(f, c_.min_gap + 0.5)) continue;
        Add(p);
        placed.push_back(q);
      }
    }
  }

  WorldDescription& w_;
  const PropConfig& c_;
  base::Rng rng_;
  std::vector<Segment> segments_;
  GridIndex roads_index_, buildings_index_, props_index_;
  std::vector<Ring> footprints_;
  uint32_t next_id_ = 1;
};

}  // namespace

std::vector<Eigen::Vector2d> PropFootprint(const Prop& p) {
  switch (p.kind) {
    case PropKind::kTree:
    case PropKind::kPole:
    case PropKind::kBollard:
      return geom::CirclePolygon(p.position, std::max(0.02, p.size[1]));
    case PropKind::kBench:
    case PropKind::kParkedCar:
      break;
  }
  const Vec u(std::cos(p.heading), std::sin(p.heading));
  return geom::OrientedRect(p.position, u, 0.5 * p.size[0], 0.5 * p.size[1]);
}

std::string Validate(const PropConfig& c) {
  auto range = [](const char* lo_name, double lo, const char* hi_name, double hi,
                  double floor) -> std::string {
    if (!(lo >= floor)) {
      std::ostringstream constraint;
      constraint << lo_name << " >= " << floor;
      return base::Violation(lo_name, lo, constraint.str());
    }
    if (!(hi >= lo)) return base::Violation(hi_name, hi, std::string(hi_name) + " >= " + lo_name);
    return "";
  };
  for (const std::string& e :
       {range("tree_spacing_min", c.tree_spacing_min, "tree_spacing_max", c.tree_spacing_max, 1.0),
        range("tree_height_min", c.tree_height_min, "tree_height_max", c.tree_height_max, 1.0),
        range("crown_radius_min", c.crown_radius_min, "crown_radius_max", c.crown_radius_max, 0.3),
        range("pole_spacing_min", c.pole_spacing_min, "pole_spacing_max", c.pole_spacing_max, 1.0),
        range("pole_height_min", c.pole_height_min, "pole_height_max", c.pole_height_max, 1.0),
        range("car_length_min", c.car_length_min, "car_length_max", c.car_length_max, 2.0),
        range("car_width_min", c.car_width_min, "car_width_max", c.car_width_max, 1.0),
        range("car_height_min", c.car_height_min, "car_height_max", c.car_height_max, 0.8)}) {
    if (!e.empty()) return e;
  }
  auto share = [](const char* name, double v) -> std::string {
    return v >= 0.0 && v <= 1.0 ? "" : base::Violation(name, v, "0 <= value <= 1");
  };
  for (const std::string& e :
       {share("tree_gap_share", c.tree_gap_share), share("bench_share", c.bench_share),
        share("parked_car_share", c.parked_car_share)}) {
    if (!e.empty()) return e;
  }
  if (!(c.tree_kerb_offset >= 0.0)) {
    return base::Violation("tree_kerb_offset", c.tree_kerb_offset, "tree_kerb_offset >= 0");
  }
  if (!(c.pole_kerb_offset >= 0.0)) {
    return base::Violation("pole_kerb_offset", c.pole_kerb_offset, "pole_kerb_offset >= 0");
  }
  if (c.square_bollards < 0 || c.square_bollards > 20) {
    return base::Violation("square_bollards", c.square_bollards, "0 <= square_bollards <= 20");
  }
  if (!(c.bench_spacing >= 3.0))
    return base::Violation("bench_spacing", c.bench_spacing, "bench_spacing >= 3");
  if (!(c.parked_car_kerb_gap >= 0.0)) {
    return base::Violation("parked_car_kerb_gap", c.parked_car_kerb_gap,
                           "parked_car_kerb_gap >= 0");
  }
  if (!(c.parked_car_clearance >= 0.0)) {
    return base::Violation("parked_car_clearance", c.parked_car_clearance,
                           "parked_car_clearance >= 0");
  }
  if (!(c.park_tree_spacing >= 2.0)) {
    return base::Violation("park_tree_spacing", c.park_tree_spacing, "park_tree_spacing >= 2");
  }
  if (!(c.park_tree_density >= 0.0 && c.park_tree_density <= 0.1)) {
    return base::Violation("park_tree_density", c.park_tree_density,
                           "0 <= park_tree_density <= 0.1");
  }
  if (c.park_trees_max < 0)
    return base::Violation("park_trees_max", c.park_trees_max, "park_trees_max >= 0");
  if (!(c.min_gap >= 0.0)) return base::Violation("min_gap", c.min_gap, "min_gap >= 0");
  return "";
}

void PlaceProps(WorldDescription& world, const PropConfig& config) {
  if (const std::string e = Validate(config); !e.empty()) {
    throw std::invalid_argument("PlaceProps: " + e);
  }
  Placer(world, config).Run();
}

}  // namespace navgraph::sim
