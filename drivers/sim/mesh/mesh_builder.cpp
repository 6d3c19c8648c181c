#include "sim/mesh/mesh_builder.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "digital_map/geometry.hpp"
#include "navgraph/base/violation.hpp"
#include "navgraph/msgs/messages.hpp"

namespace navgraph::sim {
namespace {

using msgs::PointLabel;
using Vec2 = Eigen::Vector2d;
using Vec3f = Eigen::Vector3f;

constexpr uint16_t LabelOf(PointLabel l) { return static_cast<uint16_t>(l); }

// ---------------------------------------------------------------------------------------
// Mesh primitives.

// A planar quad a b c d, counter-clockwise seen from its front; four shared vertices.
void AddQuad(WorldMesh& mesh, const Vec3f& a, const Vec3f& b, const Vec3f& c, const Vec3f& d,
             uint16_t label, uint32_t instance, Material material) {
  const auto base = static_cast<uint32_t>(mesh.vertices.size());
  mesh.vertices.push_back(a);
  mesh.vertices.push_back(b);
  mesh.vertices.push_back(c);
  mesh.vertices.push_back(d);
  for (int k = 0; k < 2; ++k) {
    mesh.label.push_back(label);
    mesh.instance.push_back(instance);
    mesh.material.push_back(material);
  }
  mesh.triangles.push_back({base, base + 1, base + 2});
  mesh.triangles.push_back({base, base + 2, base + 3});
}

// Adds the triangles of a closed convex unit shape (centred at the origin) through a
// transform: each face is turned to face away from the origin in unit space, and the
// winding flipped again if the transform mirrors.
class UnitShapeWriter {
 public:
  UnitShapeWriter(WorldMesh& mesh, const ShapeTransform& t, uint16_t label, uint32_t instance)
      : mesh_(mesh), t_(t), label_(label), instance_(instance) {
    mirror_ = t.leftCols<3>().determinant() < 0.f;
  }
  void Triangle(const Vec3f& a, const Vec3f& b, const Vec3f& c, Material material) {
    const bool inward = (b - a).cross(c - a).dot(a + b + c) < 0.f;
    const Vec3f wa = Map(a), wb = Map(b), wc = Map(c);
    if (inward != mirror_) {
      mesh_.AddTriangle(wa, wc, wb, label_, instance_, material);
    } else {
      mesh_.AddTriangle(wa, wb, wc, label_, instance_, material);
    }
  }

 private:
  Vec3f Map(const Vec3f& p) const { return t_.leftCols<3>() * p + t_.col(3); }
  WorldMesh& mesh_;
  const ShapeTransform& t_;
  uint16_t label_;
  uint32_t instance_;
  bool mirror_ = false;
};

// The box with a material per face: -x, +x, -y, +y, -z, +z.
void AddBoxFaces(WorldMesh& mesh, const ShapeTransform& t, uint16_t label, uint32_t instance,
                 const std::array<Material, 6>& face_material) {
  UnitShapeWriter w(mesh, t, label, instance);
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      std::array<Vec3f, 4> p;
      for (int k = 0; k < 4; ++k) {
        p[k][axis] = side ? 0.5f : -0.5f;
        p[k][u] = (k == 1 || k == 2) ? 0.5f : -0.5f;
        p[k][v] = (k >= 2) ? 0.5f : -0.5f;
      }
      const Material m = face_material[2 * axis + side];
      w.Triangle(p[0], p[1], p[2], m);
      w.Triangle(p[0], p[2], p[3], m);
    }
  }
}

// ---------------------------------------------------------------------------------------
// Planar geometry.

using digital_map::SignedArea;  // digital_map/geometry.hpp

double SegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0.0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - p).norm();
}

struct Box2 {
  Vec2 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  Vec2 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  void Add(const Vec2& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  Box2 Grown(double r) const { return {lo.array() - r, hi.array() + r}; }
};

Box2 BoxOf(const Polygon& poly) {
  Box2 b;
  for (const auto& p : poly.outer) b.Add(p);
  for (const auto& h : poly.holes)
    for (const auto& p : h) b.Add(p);
  return b;
}

// ---------------------------------------------------------------------------------------
// Input checks: the description's coordinates must be finite (anything else would put
// NaNs into the raster's index arithmetic).

[[noreturn]] void Bad(const std::string& what) {
  throw std::invalid_argument("BuildWorldMesh: " + what);
}

void CheckPoint(const Vec2& p, const char* kind, size_t index, uint32_t id, const char* field) {
  if (!p.allFinite()) {
    std::ostringstream os;
    os << kind << "[" << index << "] (id " << id << "): " << field << " is not finite";
    Bad(os.str());
  }
}

void CheckPolygon(const Polygon& poly, const char* kind, size_t index, uint32_t id) {
  for (const auto& p : poly.outer) CheckPoint(p, kind, index, id, "outer ring point");
  for (const auto& h : poly.holes)
    for (const auto& p : h) CheckPoint(p, kind, index, id, "hole point");
}

void CheckDescription(const WorldDescription& w) {
  if (!w.min.allFinite() || !w.max.allFinite() || !(w.max.x() > w.min.x()) ||
      !(w.max.y() > w.min.y())) {
    std::ostringstream bounds;
    bounds << "(" << w.min.x() << ", " << w.min.y() << "), max = (" << w.max.x() << ", "
           << w.max.y() << ")";
    Bad("world bounds " + base::Violation("min", bounds.str(), "min < max, finite"));
  }
  for (size_t i = 0; i < w.buildings.size(); ++i) {
    CheckPolygon(w.buildings[i].footprint, "buildings", i, w.buildings[i].id);
    if (!std::isfinite(w.buildings[i].height))
      Bad("buildings[" + std::to_string(i) + "]: height is not finite");
  }
  for (size_t i = 0; i < w.roads.size(); ++i) {
    const Road& r = w.roads[i];
    for (const auto& p : r.centerline) CheckPoint(p, "roads", i, r.id, "centerline point");
    if (!std::isfinite(r.carriageway_width()) || !std::isfinite(r.sidewalk_width) ||
        !std::isfinite(r.kerb_height))
      Bad("roads[" + std::to_string(i) + "]: width or kerb height is not finite");
  }
  for (size_t i = 0; i < w.areas.size(); ++i) {
    CheckPolygon(w.areas[i].polygon, "areas", i, w.areas[i].id);
    if (!std::isfinite(w.areas[i].elevation))
      Bad("areas[" + std::to_string(i) + "]: elevation is not finite");
  }
  for (size_t i = 0; i < w.crossings.size(); ++i) {
    const Crossing& c = w.crossings[i];
    CheckPoint(c.center, "crossings", i, c.id, "center");
    CheckPoint(c.along, "crossings", i, c.id, "along");
    if (!std::isfinite(c.length) || !std::isfinite(c.width))
      Bad("crossings[" + std::to_string(i) + "]: length or width is not finite");
  }
  for (size_t i = 0; i < w.props.size(); ++i) {
    const Prop& p = w.props[i];
    CheckPoint(p.position, "props", i, p.id, "position");
    if (!std::isfinite(p.heading) || !std::isfinite(p.base_z) || !std::isfinite(p.size[0]) ||
        !std::isfinite(p.size[1]) || !std::isfinite(p.size[2]))
      Bad("props[" + std::to_string(i) + "]: heading, base_z or size is not finite");
  }
}

// ---------------------------------------------------------------------------------------
// The ground raster.

// What a cell is, in priority order (a higher value wins), with the index of the feature
// that made it. Packed as (category << 32) | index so that runs compare as integers.
enum Category : uint64_t {
  kCatGround = 0,
  kCatArea = 1,
  kCatPedestrian = 2,  // a pedestrian way: paved, flush with the road
  kCatDropped = 3,     // a sidewalk lowered at a crossing
  kCatSidewalk = 4,
  kCatRoad = 5,
  kCatPaint = 6,  // a crossing stripe (index: the crossing)
  kCatBuilding = 7,
  kCatNone = 15,  // outside the world
};
constexpr uint64_t Code(Category c, uint32_t index) { return (uint64_t{c} << 32) | index; }
constexpr Category CategoryOf(uint64_t code) { return static_cast<Category>(code >> 32); }
constexpr uint32_t IndexOf(uint64_t code) { return static_cast<uint32_t>(code); }

struct CellSurface {
  uint16_t label = 0;
  Material material = Material::kPaving;
  float z = 0.f;
  uint32_t instance = 0;
};

struct Bins {
  // Per tile, the indices of the features whose (grown) box touches it, in index order.
  std::vector<std::vector<uint32_t>> segments, buildings, areas, crossings;
};

struct Segment {
  Vec2 a, b;
  uint32_t road;
};

class GroundBuilder {
 public:
  // raster_roof[b]: building b's roof comes from the raster (its footprint has holes or
  // could not be triangulated).
  GroundBuilder(const WorldDescription& world, const MeshConfig& config,
                const std::vector<bool>& raster_roof, WorldMesh& mesh)
      : w_(world), c_(config), raster_roof_(raster_roof), mesh_(mesh), cell_(config.ground_cell) {
    nx_ = static_cast<int64_t>(std::ceil((w_.max.x() - w_.min.x()) / cell_ - 1e-9));
    ny_ = static_cast<int64_t>(std::ceil((w_.max.y() - w_.min.y()) / cell_ - 1e-9));
    nx_ = std::max<int64_t>(nx_, 1);
    ny_ = std::max<int64_t>(ny_, 1);
    if (static_cast<double>(nx_) * static_cast<double>(ny_) > c_.max_ground_cells) {
      std::ostringstream os;
      os << "the ground grid of " << nx_ << " x " << ny_
         << " cells exceeds max_ground_cells = " << c_.max_ground_cells
         << " (raise ground_cell or max_ground_cells)";
      Bad(os.str());
    }
    tiles_x_ = (nx_ + c_.tile_cells - 1) / c_.tile_cells;
    tiles_y_ = (ny_ + c_.tile_cells - 1) / c_.tile_cells;
    PrepareFeatures();
  }

  void Build() {
    for (int64_t ty = 0; ty < tiles_y_; ++ty)
      for (int64_t tx = 0; tx < tiles_x_; ++tx) BuildTile(tx, ty);
  }

 private:
  // Cell edges in world coordinates, computed the same way everywhere so that edges shared
  // by rectangles and kerb faces are bit-identical (no cracks at T-junctions).
  float X(int64_t i) const {
    return static_cast<float>(w_.min.x() + static_cast<double>(i) * cell_);
  }
  float Y(int64_t j) const {
    return static_cast<float>(w_.min.y() + static_cast<double>(j) * cell_);
  }
  double CenterX(int64_t i) const { return w_.min.x() + (static_cast<double>(i) + 0.5) * cell_; }
  double CenterY(int64_t j) const { return w_.min.y() + (static_cast<double>(j) + 0.5) * cell_; }

  void PrepareFeatures() {
    const size_t tiles = static_cast<size_t>(tiles_x_ * tiles_y_);
    bins_.segments.resize(tiles);
    bins_.buildings.resize(tiles);
    bins_.areas.resize(tiles);
    bins_.crossings.resize(tiles);
    max_sidewalk_ = 0.0;
    for (size_t r = 0; r < w_.roads.size(); ++r) {
      const Road& road = w_.roads[r];
      max_sidewalk_ = std::max(max_sidewalk_, std::max(0.0, road.sidewalk_width));
      const auto& cl = road.centerline;
      const double reach = RoadReach(road);
      if (cl.empty() || reach <= 0.0) continue;
      for (size_t k = 0; k + 1 < std::max<size_t>(cl.size(), 2); ++k) {
        const Vec2& a = cl[k];
        const Vec2& b = cl.size() > 1 ? cl[k + 1] : cl[k];
        Box2 box;
        box.Add(a);
        box.Add(b);
        Bin(box.Grown(reach), static_cast<uint32_t>(segments_.size()), bins_.segments);
        segments_.push_back({a, b, static_cast<uint32_t>(r)});
      }
    }
    for (size_t i = 0; i < w_.buildings.size(); ++i)
      Bin(BoxOf(w_.buildings[i].footprint), static_cast<uint32_t>(i), bins_.buildings);
    for (size_t i = 0; i < w_.areas.size(); ++i)
      Bin(BoxOf(w_.areas[i].polygon), static_cast<uint32_t>(i), bins_.areas);
    crossing_reach_.resize(w_.crossings.size());
    for (size_t i = 0; i < w_.crossings.size(); ++i) {
      const Crossing& x = w_.crossings[i];
      // The dropped kerb reaches over the sidewalk of the road the crossing is on (the
      // nearest centerline of a road with a carriageway: OSM maps the crossing's footway as
      // a way of its own); one more cell so that no sliver of kerb is left.
      double best = std::numeric_limits<double>::infinity(), sidewalk = max_sidewalk_;
      for (const Segment& s : segments_) {
        if (w_.roads[s.road].kind == RoadKind::kPedestrian) continue;
        const double d = SegmentDistance(x.center, s.a, s.b);
        if (d < best) {
          best = d;
          sidewalk = std::max(0.0, w_.roads[s.road].sidewalk_width);
        }
      }
      crossing_reach_[i] = std::max(0.0, x.length) / 2 + sidewalk + cell_;
      const double r = std::hypot(crossing_reach_[i], std::max(0.0, x.width) / 2);
      Box2 box;
      box.Add(x.center);
      Bin(box.Grown(r), static_cast<uint32_t>(i), bins_.crossings);
    }
  }

  // Whether p lies on a side of the segment that has a sidewalk (left of a -> b: the
  // centerline's left).
  static bool HasSidewalkOn(const Road& r, const Segment& s, const Vec2& p) {
    if (r.sidewalk_left && r.sidewalk_right) return true;
    const Vec2 d = s.b - s.a, q = p - s.a;
    const bool left = d.x() * q.y() - d.y() * q.x() > 0.0;
    return left ? r.sidewalk_left : r.sidewalk_right;
  }

  static double RoadReach(const Road& r) {
    const double half = std::max(0.0, r.carriageway_width()) / 2;
    return half + std::max(0.0, r.sidewalk_width);
  }

  // The tiles a box touches (inclusive tile ranges, clamped to the world).
  void Bin(const Box2& box, uint32_t index, std::vector<std::vector<uint32_t>>& bins) const {
    if (!(box.lo.x() <= box.hi.x()) || !(box.lo.y() <= box.hi.y())) return;
    const double span = cell_ * c_.tile_cells;
    // One cell of slack: tiles read a margin of one cell around themselves.
    const auto lo_x = static_cast<int64_t>(std::floor((box.lo.x() - w_.min.x() - cell_) / span));
    const auto hi_x = static_cast<int64_t>(std::floor((box.hi.x() - w_.min.x() + cell_) / span));
    const auto lo_y = static_cast<int64_t>(std::floor((box.lo.y() - w_.min.y() - cell_) / span));
    const auto hi_y = static_cast<int64_t>(std::floor((box.hi.y() - w_.min.y() + cell_) / span));
    for (int64_t ty = std::max<int64_t>(lo_y, 0); ty <= std::min(hi_y, tiles_y_ - 1); ++ty)
      for (int64_t tx = std::max<int64_t>(lo_x, 0); tx <= std::min(hi_x, tiles_x_ - 1); ++tx)
        bins[static_cast<size_t>(ty * tiles_x_ + tx)].push_back(index);
  }

  // --- One tile: cells [i0, i1) × [j0, j1) plus a margin of one cell.
  struct Tile {
    int64_t i0, j0, w, h;  // the first cell of the margin (global index) and the size
    std::vector<int32_t> building, road, area, pedestrian, sidewalk_road;
    std::vector<float> kerb;
    std::vector<int32_t> paint, dropped;
    std::vector<uint64_t> code;
    size_t At(int64_t li, int64_t lj) const { return static_cast<size_t>(lj * w + li); }
  };

  // The local cell range [lo, hi) of the cells whose centres lie in [a, b] along x or y.
  static std::pair<int64_t, int64_t> CellRange(double a, double b, double origin, double cell,
                                               int64_t first, int64_t count) {
    const double fa = std::ceil((a - origin) / cell - 0.5);
    const double fb = std::floor((b - origin) / cell - 0.5);
    const double lo = std::max(fa, static_cast<double>(first));
    const double hi = std::min(fb + 1, static_cast<double>(first + count));
    if (!(lo < hi)) return {0, 0};
    return {static_cast<int64_t>(lo) - first, static_cast<int64_t>(hi) - first};
  }

  void BuildTile(int64_t tx, int64_t ty) {
    const size_t tile_index = static_cast<size_t>(ty * tiles_x_ + tx);
    Tile t;
    t.i0 = tx * c_.tile_cells - 1;
    t.j0 = ty * c_.tile_cells - 1;
    const int64_t iw = std::min<int64_t>(c_.tile_cells, nx_ - tx * c_.tile_cells);
    const int64_t ih = std::min<int64_t>(c_.tile_cells, ny_ - ty * c_.tile_cells);
    t.w = iw + 2;
    t.h = ih + 2;
    const size_t n = static_cast<size_t>(t.w * t.h);
    t.building.assign(n, -1);
    t.road.assign(n, -1);
    t.area.assign(n, -1);
    t.pedestrian.assign(n, -1);
    t.sidewalk_road.assign(n, -1);
    t.kerb.assign(n, -1.f);
    t.paint.assign(n, -1);
    t.dropped.assign(n, -1);

    for (uint32_t s : bins_.segments[tile_index]) RasterSegment(t, segments_[s]);
    for (uint32_t a : bins_.areas[tile_index])
      FillPolygon(t, w_.areas[a].polygon, static_cast<int32_t>(a), t.area);
    for (uint32_t b : bins_.buildings[tile_index])
      FillPolygon(t, w_.buildings[b].footprint, static_cast<int32_t>(b), t.building);
    for (uint32_t x : bins_.crossings[tile_index]) RasterCrossing(t, x);

    Classify(t);
    MeshSurfaces(t, iw, ih);
    MeshSteps(t, iw, ih);
  }

  void RasterSegment(Tile& t, const Segment& s) {
    const Road& road = w_.roads[s.road];
    const double half = std::max(0.0, road.carriageway_width()) / 2;
    const double reach = RoadReach(road);
    const bool pedestrian = road.kind == RoadKind::kPedestrian;
    const auto [xa, xb] =
        CellRange(std::min(s.a.x(), s.b.x()) - reach, std::max(s.a.x(), s.b.x()) + reach,
                  w_.min.x(), cell_, t.i0, t.w);
    const auto [ya, yb] =
        CellRange(std::min(s.a.y(), s.b.y()) - reach, std::max(s.a.y(), s.b.y()) + reach,
                  w_.min.y(), cell_, t.j0, t.h);
    const auto r = static_cast<int32_t>(s.road);
    const float kerb = static_cast<float>(std::max(0.0, road.kerb_height));
    for (int64_t lj = ya; lj < yb; ++lj) {
      for (int64_t li = xa; li < xb; ++li) {
        const Vec2 p(CenterX(t.i0 + li), CenterY(t.j0 + lj));
        const double d = SegmentDistance(p, s.a, s.b);
        if (d > reach) continue;
        const size_t k = t.At(li, lj);
        if (pedestrian) {
          // A pedestrian way has no carriageway of its own: all of it is paved walkway.
          if (t.pedestrian[k] < 0) t.pedestrian[k] = r;
        } else if (d <= half) {
          if (t.road[k] < 0) t.road[k] = r;  // the first road in the list owns the cell
        } else if (kerb > t.kerb[k] && HasSidewalkOn(road, s, p)) {
          t.kerb[k] = kerb;  // overlapping sidewalk bands take the highest kerb
          t.sidewalk_road[k] = r;
        }
      }
    }
  }

  // Even-odd scanline fill of the cells whose centres lie inside the polygon (holes and
  // self-overlaps follow the even-odd rule); later features overwrite earlier ones.
  void FillPolygon(Tile& t, const Polygon& poly, int32_t index, std::vector<int32_t>& layer) {
    std::vector<double> xs;
    for (int64_t lj = 0; lj < t.h; ++lj) {
      const double y = CenterY(t.j0 + lj);
      xs.clear();
      auto ring_crossings = [&](const std::vector<Vec2>& ring) {
        for (size_t i = 0, m = ring.size(); i < m && m >= 3; ++i) {
          const Vec2& a = ring[i];
          const Vec2& b = ring[(i + 1) % m];
          if ((a.y() <= y) != (b.y() <= y))
            xs.push_back(a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
        }
      };
      ring_crossings(poly.outer);
      for (const auto& hole : poly.holes) ring_crossings(hole);
      std::sort(xs.begin(), xs.end());
      for (size_t k = 0; k + 1 < xs.size(); k += 2) {
        // Cells with centre in [xs[k], xs[k+1]).
        const auto [a, b] = CellRange(xs[k], xs[k + 1] - 1e-12, w_.min.x(), cell_, t.i0, t.w);
        for (int64_t li = a; li < b; ++li) layer[t.At(li, lj)] = index;
      }
    }
  }

  void RasterCrossing(Tile& t, uint32_t index) {
    const Crossing& x = w_.crossings[index];
    const double along_norm = x.along.norm();
    if (!(along_norm > 1e-9) || !(x.length > 0.0) || !(x.width > 0.0)) return;
    const Vec2 u = x.along / along_norm;  // across the road
    const Vec2 v(-u.y(), u.x());          // along the road
    const double reach = c_.dropped_kerbs ? crossing_reach_[index] : x.length / 2;
    const double r = std::hypot(reach, x.width / 2);
    const auto [xa, xb] =
        CellRange(x.center.x() - r, x.center.x() + r, w_.min.x(), cell_, t.i0, t.w);
    const auto [ya, yb] =
        CellRange(x.center.y() - r, x.center.y() + r, w_.min.y(), cell_, t.j0, t.h);
    const double period = c_.stripe_width + c_.stripe_gap;
    for (int64_t lj = ya; lj < yb; ++lj) {
      for (int64_t li = xa; li < xb; ++li) {
        const Vec2 d = Vec2(CenterX(t.i0 + li), CenterY(t.j0 + lj)) - x.center;
        const double s = d.dot(u), q = d.dot(v);
        if (std::abs(q) > x.width / 2 || std::abs(s) > reach) continue;
        const size_t k = t.At(li, lj);
        t.dropped[k] = static_cast<int32_t>(index);
        if (std::abs(s) <= x.length / 2) {
          const double phase = std::fmod(s + x.length / 2, period);
          if (phase < c_.stripe_width) t.paint[k] = static_cast<int32_t>(index);
        }
      }
    }
  }

  void Classify(Tile& t) const {
    t.code.assign(t.building.size(), Code(kCatNone, 0));
    for (int64_t lj = 0; lj < t.h; ++lj) {
      for (int64_t li = 0; li < t.w; ++li) {
        const int64_t gi = t.i0 + li, gj = t.j0 + lj;
        if (gi < 0 || gj < 0 || gi >= nx_ || gj >= ny_) continue;
        const size_t k = t.At(li, lj);
        uint64_t code = Code(kCatGround, 0);
        if (t.building[k] >= 0) {
          code = Code(kCatBuilding, static_cast<uint32_t>(t.building[k]));
        } else if (t.road[k] >= 0) {
          code = t.paint[k] >= 0 ? Code(kCatPaint, static_cast<uint32_t>(t.paint[k]))
                                 : Code(kCatRoad, static_cast<uint32_t>(t.road[k]));
        } else if (t.sidewalk_road[k] >= 0) {
          const auto r = static_cast<uint32_t>(t.sidewalk_road[k]);
          code = (c_.dropped_kerbs && t.dropped[k] >= 0) ? Code(kCatDropped, r)
                                                         : Code(kCatSidewalk, r);
        } else if (t.pedestrian[k] >= 0) {
          code = Code(kCatPedestrian, static_cast<uint32_t>(t.pedestrian[k]));
        } else if (t.area[k] >= 0) {
          code = Code(kCatArea, static_cast<uint32_t>(t.area[k]));
        }
        t.code[k] = code;
      }
    }
  }

  CellSurface SurfaceOf(uint64_t code) const {
    const uint32_t i = IndexOf(code);
    switch (CategoryOf(code)) {
      case kCatArea: {
        const Area& a = w_.areas[i];
        const auto z = static_cast<float>(a.elevation);
        switch (a.surface) {
          case Surface::kAsphalt:
            return {LabelOf(PointLabel::kRoad), Material::kAsphalt, z, a.id};
          case Surface::kPaving:
            return {LabelOf(PointLabel::kGround), Material::kPaving, z, a.id};
          case Surface::kGrass:
            return {LabelOf(PointLabel::kGrass), Material::kGrass, z, a.id};
          case Surface::kGravel:
            return {LabelOf(PointLabel::kGravel), Material::kGravel, z, a.id};
          case Surface::kPaint:
            return {LabelOf(PointLabel::kCrossing), Material::kPaint, z, a.id};
        }
        return {LabelOf(PointLabel::kGround), Material::kPaving, z, a.id};
      }
      case kCatPedestrian:
      case kCatDropped:
        return {LabelOf(PointLabel::kSidewalk), Material::kPaving, 0.f, w_.roads[i].id};
      case kCatSidewalk:
        return {LabelOf(PointLabel::kSidewalk), Material::kPaving,
                static_cast<float>(std::max(0.0, w_.roads[i].kerb_height)), w_.roads[i].id};
      case kCatRoad:
        return {LabelOf(PointLabel::kRoad), Material::kAsphalt, 0.f, w_.roads[i].id};
      case kCatPaint:
        return {LabelOf(PointLabel::kCrossing), Material::kPaint, 0.f, w_.crossings[i].id};
      case kCatBuilding:  // the floor under the building
      case kCatGround:
      case kCatNone:
        break;
    }
    return {LabelOf(PointLabel::kGround), c_.ground_material,
            static_cast<float>(c_.ground_elevation), 0};
  }

  // Greedy meshing: grow a run of cells of equal key along x, then grow it along y while the
  // whole run matches; each rectangle is two triangles. Two passes: the ground, where a
  // building's cells are plain ground (its floor, hidden by the walls, merges with the
  // ground around it), and the roofs of the buildings whose footprint could not be
  // triangulated (raster_roof_).
  void MeshSurfaces(const Tile& t, int64_t iw, int64_t ih) {
    const uint64_t ground = Code(kCatGround, 0), none = Code(kCatNone, 0);
    Greedy(
        t, iw, ih, [&](uint64_t code) { return CategoryOf(code) == kCatBuilding ? ground : code; },
        [&](uint64_t key, float x0, float y0, float x1, float y1) {
          const CellSurface s = SurfaceOf(key);
          AddQuad(mesh_, {x0, y0, s.z}, {x1, y0, s.z}, {x1, y1, s.z}, {x0, y1, s.z}, s.label,
                  s.instance, s.material);
        });
    if (!c_.roofs) return;
    Greedy(
        t, iw, ih,
        [&](uint64_t code) {
          return CategoryOf(code) == kCatBuilding && raster_roof_[IndexOf(code)] ? code : none;
        },
        [&](uint64_t key, float x0, float y0, float x1, float y1) {
          if (key == none) return;
          const Building& b = w_.buildings[IndexOf(key)];
          const auto z = static_cast<float>(std::max(0.0, b.height));
          AddQuad(mesh_, {x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z},
                  LabelOf(PointLabel::kBuilding), b.id, Material::kConcrete);
        });
  }

  template <typename KeyOf, typename Emit>
  void Greedy(const Tile& t, int64_t iw, int64_t ih, const KeyOf& key_of, const Emit& emit) {
    std::vector<uint8_t> done(static_cast<size_t>(iw * ih), 0);
    auto key_at = [&](int64_t i, int64_t j) { return key_of(t.code[t.At(i + 1, j + 1)]); };
    auto done_at = [&](int64_t i, int64_t j) -> uint8_t& {
      return done[static_cast<size_t>(j * iw + i)];
    };
    for (int64_t j = 0; j < ih; ++j) {
      for (int64_t i = 0; i < iw; ++i) {
        if (done_at(i, j)) continue;
        const uint64_t key = key_at(i, j);
        int64_t i2 = i;
        while (i2 + 1 < iw && !done_at(i2 + 1, j) && key_at(i2 + 1, j) == key) ++i2;
        int64_t j2 = j;
        for (bool grow = true; grow && j2 + 1 < ih;) {
          for (int64_t k = i; k <= i2 && grow; ++k)
            grow = !done_at(k, j2 + 1) && key_at(k, j2 + 1) == key;
          if (grow) ++j2;
        }
        for (int64_t jj = j; jj <= j2; ++jj)
          for (int64_t ii = i; ii <= i2; ++ii) done_at(ii, jj) = 1;
        emit(key, X(t.i0 + 1 + i), Y(t.j0 + 1 + j), X(t.i0 + 2 + i2), Y(t.j0 + 2 + j2));
      }
    }
  }

  // The vertical face on the edge between two cells of different height, facing the lower
  // one: a kerb (kCurb, kConcrete, the higher side's instance). None against a building's
  // floor: the wall stands there (the floor only fills the raster's half-cell slivers).
  struct Step {
    float lo = 0.f, hi = 0.f;
    bool toward_neighbour = false;  // the neighbour (+x / +y) is the lower side
    uint32_t instance = 0;
    bool operator==(const Step&) const = default;
  };

  bool StepBetween(uint64_t a, uint64_t b, Step& step) const {
    if (a == b || CategoryOf(a) == kCatNone || CategoryOf(b) == kCatNone ||
        CategoryOf(a) == kCatBuilding || CategoryOf(b) == kCatBuilding)
      return false;
    const CellSurface sa = SurfaceOf(a), sb = SurfaceOf(b);
    if (std::abs(sa.z - sb.z) < 1e-4f) return false;
    step.lo = std::min(sa.z, sb.z);
    step.hi = std::max(sa.z, sb.z);
    step.toward_neighbour = sb.z < sa.z;
    step.instance = step.toward_neighbour ? sa.instance : sb.instance;
    return true;
  }

  // Each tile owns the edges from its cells to their +x and +y neighbours (the neighbour
  // may be in the margin); runs of equal steps along an edge line become one quad.
  void MeshSteps(const Tile& t, int64_t iw, int64_t ih) {
    const uint16_t kCurb = LabelOf(PointLabel::kCurb);
    auto code_at = [&](int64_t i, int64_t j) { return t.code[t.At(i + 1, j + 1)]; };
    // Edges x = X(i + 1) between cells (i, j) and (i + 1, j), runs along j.
    for (int64_t i = 0; i < iw; ++i) {
      const float x = X(t.i0 + 2 + i);
      Step run, step;
      int64_t start = -1;
      for (int64_t j = 0; j <= ih; ++j) {
        const bool has = j < ih && StepBetween(code_at(i, j), code_at(i + 1, j), step);
        if (start >= 0 && (!has || !(step == run))) {
          const float y0 = Y(t.j0 + 1 + start), y1 = Y(t.j0 + 1 + j);
          if (run.toward_neighbour) {  // faces +x
            AddQuad(mesh_, {x, y0, run.lo}, {x, y1, run.lo}, {x, y1, run.hi}, {x, y0, run.hi},
                    kCurb, run.instance, Material::kConcrete);
          } else {
            AddQuad(mesh_, {x, y1, run.lo}, {x, y0, run.lo}, {x, y0, run.hi}, {x, y1, run.hi},
                    kCurb, run.instance, Material::kConcrete);
          }
          start = -1;
        }
        if (has && start < 0) {
          start = j;
          run = step;
        }
      }
    }
    // Edges y = Y(j + 1) between cells (i, j) and (i, j + 1), runs along i.
    for (int64_t j = 0; j < ih; ++j) {
      const float y = Y(t.j0 + 2 + j);
      Step run, step;
      int64_t start = -1;
      for (int64_t i = 0; i <= iw; ++i) {
        const bool has = i < iw && StepBetween(code_at(i, j), code_at(i, j + 1), step);
        if (start >= 0 && (!has || !(step == run))) {
          const float x0 = X(t.i0 + 1 + start), x1 = X(t.i0 + 1 + i);
          if (run.toward_neighbour) {  // faces +y
            AddQuad(mesh_, {x1, y, run.lo}, {x0, y, run.lo}, {x0, y, run.hi}, {x1, y, run.hi},
                    kCurb, run.instance, Material::kConcrete);
          } else {
            AddQuad(mesh_, {x0, y, run.lo}, {x1, y, run.lo}, {x1, y, run.hi}, {x0, y, run.hi},
                    kCurb, run.instance, Material::kConcrete);
          }
          start = -1;
        }
        if (has && start < 0) {
          start = i;
          run = step;
        }
      }
    }
  }

  const WorldDescription& w_;
  const MeshConfig& c_;
  const std::vector<bool>& raster_roof_;
  WorldMesh& mesh_;
  double cell_;
  int64_t nx_ = 0, ny_ = 0, tiles_x_ = 0, tiles_y_ = 0;
  std::vector<Segment> segments_;
  std::vector<double> crossing_reach_;
  double max_sidewalk_ = 0.0;
  Bins bins_;
};

// ---------------------------------------------------------------------------------------
// Roofs: ear clipping of a simple footprint without holes (counter-clockwise triangles).
// False if the ring is degenerate or not simple (no ear is found), and the caller takes
// the raster roof instead.

double Cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

bool EarClip(const std::vector<Vec2>& input, std::vector<std::array<Vec2, 3>>& triangles) {
  std::vector<Vec2> ring;
  for (const Vec2& p : input)
    if (ring.empty() || (p - ring.back()).norm() > 1e-9) ring.push_back(p);
  while (ring.size() > 1 && (ring.front() - ring.back()).norm() <= 1e-9) ring.pop_back();
  if (ring.size() < 3 || ring.size() > 4096) return false;
  const double area = SignedArea(ring);
  if (std::abs(area) < 1e-9) return false;
  if (area < 0) std::reverse(ring.begin(), ring.end());
  const double eps = 1e-12 * std::max(1.0, std::abs(area));
  std::vector<size_t> idx(ring.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::vector<std::array<Vec2, 3>> out;
  while (idx.size() > 3) {
    bool clipped = false;
    for (size_t k = 0; k < idx.size() && !clipped; ++k) {
      const size_t ip = idx[(k + idx.size() - 1) % idx.size()], ic = idx[k],
                   in = idx[(k + 1) % idx.size()];
      const Vec2 &a = ring[ip], &b = ring[ic], &c = ring[in];
      const double turn = Cross(a, b, c);
      if (std::abs(turn) <= eps) {  // collinear: drop the middle vertex
        idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(k));
        clipped = true;
        break;
      }
      if (turn < 0) continue;  // reflex
      bool empty = true;
      for (size_t m : idx) {
        if (m == ip || m == ic || m == in) continue;
        const Vec2& p = ring[m];
        if (Cross(a, b, p) >= -eps && Cross(b, c, p) >= -eps && Cross(c, a, p) >= -eps) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      out.push_back({a, b, c});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
    }
    if (!clipped) return false;
  }
  if (Cross(ring[idx[0]], ring[idx[1]], ring[idx[2]]) > eps)
    out.push_back({ring[idx[0]], ring[idx[1]], ring[idx[2]]});
  triangles.insert(triangles.end(), out.begin(), out.end());
  return true;
}

// ---------------------------------------------------------------------------------------
// Buildings: a wall per footprint edge, facing away from the building (outer rings
// counter-clockwise, holes clockwise, whatever the input's orientation).

void AddWall(WorldMesh& mesh, const Vec2& a2, const Vec2& b2, double height, uint32_t id,
             const MeshConfig& c) {
  const double len = (b2 - a2).norm();
  if (!(len > 1e-6) || !(height > 0.0)) return;
  const auto lab = LabelOf(PointLabel::kBuilding);
  // Points on the wall by (distance along the edge, height); for an edge a→b with the
  // building on its left, (a,lo) (b,lo) (b,hi) (a,hi) is counter-clockwise from outside.
  auto P = [&](double s, double z) {
    const Vec2 p = a2 + (b2 - a2) * (s / len);
    return Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(z));
  };
  auto quad = [&](double s0, double s1, double z0, double z1, Material m) {
    if (s1 - s0 < 1e-6 || z1 - z0 < 1e-6) return;
    AddQuad(mesh, P(s0, z0), P(s1, z0), P(s1, z1), P(s0, z1), lab, id, m);
  };
  // Window columns along the edge, centred, with at least a pier at each end.
  const double bay = c.window_width + c.pier_width;
  const int windows = static_cast<int>(std::floor((len - c.pier_width) / bay));
  const double margin = (len - windows * c.window_width - (windows - 1) * c.pier_width) / 2;
  // Rows: solid facade between the window bands of the floors.
  double z = 0.0;
  for (int floor = 0; windows > 0; ++floor) {
    const double band0 = floor * c.floor_height + c.window_bottom;
    const double band1 = floor * c.floor_height + c.window_top;
    if (band1 > height) break;
    quad(0.0, len, z, band0, Material::kFacade);
    double s = 0.0;
    for (int k = 0; k < windows; ++k) {
      const double w0 = margin + k * bay;
      quad(s, w0, band0, band1, Material::kFacade);
      quad(w0, w0 + c.window_width, band0, band1, Material::kGlass);
      s = w0 + c.window_width;
    }
    quad(s, len, band0, band1, Material::kFacade);
    z = band1;
  }
  quad(0.0, len, z, height, Material::kFacade);
}

void AddRing(WorldMesh& mesh, std::vector<Vec2> ring, bool hole, double height, uint32_t id,
             const MeshConfig& c) {
  if (ring.size() < 2) return;
  const double area = SignedArea(ring);
  if ((!hole && area < 0.0) || (hole && area > 0.0)) std::reverse(ring.begin(), ring.end());
  for (size_t i = 0, n = ring.size(); i < n; ++i) {
    if (n == 2 && i == 1) break;  // a two-point "ring" is one wall
    AddWall(mesh, ring[i], ring[(i + 1) % n], height, id, c);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------

std::string Validate(const MeshConfig& c) {
  if (!(c.ground_cell > 0.0 && c.ground_cell <= 2.0))
    return base::Violation("ground_cell", c.ground_cell, "0 < ground_cell <= 2");
  if (c.tile_cells < 16 || c.tile_cells > 4096)
    return base::Violation("tile_cells", c.tile_cells, "16 <= tile_cells <= 4096");
  if (static_cast<size_t>(c.ground_material) >= static_cast<size_t>(Material::kCount))
    return base::Violation("ground_material", static_cast<double>(c.ground_material), "a Material");
  if (!(std::abs(c.ground_elevation) <= 1.0))
    return base::Violation("ground_elevation", c.ground_elevation, "|ground_elevation| <= 1");
  if (!(c.max_ground_cells >= 1.0))
    return base::Violation("max_ground_cells", c.max_ground_cells, "max_ground_cells >= 1");
  if (!(c.stripe_width > 0.0 && std::isfinite(c.stripe_width)))
    return base::Violation("stripe_width", c.stripe_width, "stripe_width > 0");
  if (!(c.stripe_gap > 0.0 && std::isfinite(c.stripe_gap)))
    return base::Violation("stripe_gap", c.stripe_gap, "stripe_gap > 0");
  if (!(c.floor_height > 0.0 && std::isfinite(c.floor_height)))
    return base::Violation("floor_height", c.floor_height, "floor_height > 0");
  if (!(c.window_bottom >= 0.0))
    return base::Violation("window_bottom", c.window_bottom, "window_bottom >= 0");
  if (!(c.window_top > c.window_bottom))
    return base::Violation("window_top", c.window_top, "window_top > window_bottom");
  if (!(c.window_top <= c.floor_height))
    return base::Violation("window_top", c.window_top, "window_top <= floor_height");
  if (!(c.window_width > 0.0 && std::isfinite(c.window_width)))
    return base::Violation("window_width", c.window_width, "window_width > 0");
  if (!(c.pier_width > 0.0 && std::isfinite(c.pier_width)))
    return base::Violation("pier_width", c.pier_width, "pier_width > 0");
  if (c.cylinder_sides < 3 || c.cylinder_sides > 256)
    return base::Violation("cylinder_sides", c.cylinder_sides, "3 <= cylinder_sides <= 256");
  if (c.sphere_subdivisions < 0 || c.sphere_subdivisions > 3)
    return base::Violation("sphere_subdivisions", c.sphere_subdivisions,
                           "0 <= sphere_subdivisions <= 3");
  return "";
}

ShapeTransform PlaceShape(const Eigen::Vector3f& center, float heading,
                          const Eigen::Vector3f& size) {
  ShapeTransform t;
  const Eigen::Matrix3f r = Eigen::AngleAxisf(heading, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  t.leftCols<3>() = r * size.asDiagonal();
  t.col(3) = center;
  return t;
}

void AddBox(WorldMesh& mesh, const ShapeTransform& transform, uint16_t label, uint32_t instance,
            Material material) {
  std::array<Material, 6> m;
  m.fill(material);
  AddBoxFaces(mesh, transform, label, instance, m);
}

void AddCylinder(WorldMesh& mesh, const ShapeTransform& transform, uint16_t label,
                 uint32_t instance, Material material, int sides) {
  sides = std::max(sides, 3);
  UnitShapeWriter w(mesh, transform, label, instance);
  std::vector<Vec3f> ring(static_cast<size_t>(sides));
  for (int k = 0; k < sides; ++k) {
    const double a = 2.0 * std::numbers::pi * k / sides;
    ring[static_cast<size_t>(k)] =
        Vec3f(static_cast<float>(0.5 * std::cos(a)), static_cast<float>(0.5 * std::sin(a)), 0.f);
  }
  const Vec3f up(0.f, 0.f, 0.5f);
  for (int k = 0; k < sides; ++k) {
    const Vec3f& p = ring[static_cast<size_t>(k)];
    const Vec3f& q = ring[static_cast<size_t>((k + 1) % sides)];
    w.Triangle(p - up, q - up, q + up, material);
    w.Triangle(p - up, q + up, p + up, material);
    w.Triangle(-up, q - up, p - up, material);
    w.Triangle(up, p + up, q + up, material);
  }
}

void AddSphere(WorldMesh& mesh, const ShapeTransform& transform, uint16_t label, uint32_t instance,
               Material material, int subdivisions) {
  // The icosahedron, then each face cut in four with the new points pushed onto the sphere.
  const float g = static_cast<float>((1.0 + std::sqrt(5.0)) / 2.0);
  std::vector<Vec3f> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                          {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                          {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  for (auto& p : v) p = p.normalized() * 0.5f;
  std::vector<std::array<Vec3f, 3>> faces;
  static constexpr int kFaces[20][3] = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (const auto& f : kFaces) faces.push_back({v[f[0]], v[f[1]], v[f[2]]});
  for (int s = 0; s < std::clamp(subdivisions, 0, 4); ++s) {
    std::vector<std::array<Vec3f, 3>> next;
    next.reserve(faces.size() * 4);
    auto mid = [](const Vec3f& a, const Vec3f& b) -> Vec3f {
      return ((a + b) * 0.5f).normalized() * 0.5f;
    };
    for (const auto& f : faces) {
      const Vec3f ab = mid(f[0], f[1]), bc = mid(f[1], f[2]), ca = mid(f[2], f[0]);
      next.push_back({f[0], ab, ca});
      next.push_back({ab, f[1], bc});
      next.push_back({ca, bc, f[2]});
      next.push_back({ab, bc, ca});
    }
    faces = std::move(next);
  }
  UnitShapeWriter w(mesh, transform, label, instance);
  for (const auto& f : faces) w.Triangle(f[0], f[1], f[2], material);
}

void AddProp(WorldMesh& mesh, const Prop& prop, const MeshConfig& c) {
  auto size = [&](int i, double typical) {
    return static_cast<float>(
        prop.size[static_cast<size_t>(i)] > 0.0 ? prop.size[static_cast<size_t>(i)] : typical);
  };
  const auto heading = static_cast<float>(prop.heading);
  const float cs = std::cos(heading), sn = std::sin(heading);
  // A point in the prop's frame (x along the heading, z up from its base) in the world.
  auto at = [&](float x, float y, float z) {
    return Vec3f(static_cast<float>(prop.position.x()) + cs * x - sn * y,
                 static_cast<float>(prop.position.y()) + sn * x + cs * y,
                 static_cast<float>(prop.base_z) + z);
  };
  auto place = [&](float x, float y, float z, float sx, float sy, float sz) {
    return PlaceShape(at(x, y, z), heading, Vec3f(sx, sy, sz));
  };
  const uint32_t id = prop.id;
  switch (prop.kind) {
    case PropKind::kTree: {
      const float h = size(0, 6.0), rt = size(1, 0.15), rc = size(2, 2.0);
      const float rv = std::min(rc, 0.45f * h);  // crown's vertical semi-axis
      const float zc = h - rv;
      AddCylinder(mesh, place(0, 0, zc / 2, 2 * rt, 2 * rt, zc), LabelOf(PointLabel::kTrunk), id,
                  Material::kBark, c.cylinder_sides);
      AddSphere(mesh, place(0, 0, zc, 2 * rc, 2 * rc, 2 * rv), LabelOf(PointLabel::kVegetation), id,
                Material::kFoliage, c.sphere_subdivisions);
      break;
    }
    case PropKind::kPole: {
      const float h = size(0, 6.0), r = size(1, 0.08);
      AddCylinder(mesh, place(0, 0, h / 2, 2 * r, 2 * r, h), LabelOf(PointLabel::kPole), id,
                  Material::kMetal, c.cylinder_sides);
      AddBox(mesh, place(0.25f, 0, h - 0.06f, 0.5f + 2 * r, 0.25f, 0.12f),
             LabelOf(PointLabel::kPole), id, Material::kMetal);
      break;
    }
    case PropKind::kBollard: {
      const float h = size(0, 0.9), r = size(1, 0.1);
      AddCylinder(mesh, place(0, 0, h / 2, 2 * r, 2 * r, h), LabelOf(PointLabel::kBollard), id,
                  Material::kMetal, c.cylinder_sides);
      break;
    }
    case PropKind::kBench: {
      const float len = size(0, 1.8), depth = size(1, 0.6), h = size(2, 0.85);
      const float seat = std::min(0.45f, 0.6f * h), board = std::min(0.06f, seat / 2);
      const auto lab = LabelOf(PointLabel::kBench);
      AddBox(mesh, place(0, 0, seat - board / 2, len, depth, board), lab, id, Material::kWood);
      const float leg_h = seat - board, leg_x = len / 2 - std::min(0.1f, len / 4);
      for (float sx : {-1.f, 1.f})
        AddBox(mesh, place(sx * leg_x, 0, leg_h / 2, 0.06f, 0.9f * depth, leg_h), lab, id,
               Material::kWood);
      const float back = std::min(0.05f, depth / 4);
      if (h > seat)
        AddBox(mesh, place(0, -depth / 2 + back / 2, (seat + h) / 2, len, back, h - seat), lab, id,
               Material::kWood);
      break;
    }
    case PropKind::kParkedCar: {
      const float len = size(0, 4.4), wid = size(1, 1.8), h = size(2, 1.5);
      const auto lab = LabelOf(PointLabel::kVehicle);
      const float rw = std::min(0.33f, 0.25f * h);  // wheel radius
      const float bottom = rw, top = std::max(bottom + 0.1f, 0.6f * h);
      AddBox(mesh, place(0, 0, (bottom + top) / 2, len, wid, top - bottom), lab, id,
             Material::kCarPaint);
      const float cabin_len = 0.5f * len;
      const std::array<Material, 6> cabin = {Material::kGlass,    Material::kGlass,
                                             Material::kGlass,    Material::kGlass,
                                             Material::kCarPaint, Material::kCarPaint};
      if (h > top)
        AddBoxFaces(mesh, place(-0.05f * len, 0, (top + h) / 2, cabin_len, 0.86f * wid, h - top),
                    lab, id, cabin);
      const float wheel_w = std::min(0.22f, wid / 4);
      for (float sx : {-1.f, 1.f}) {
        for (float sy : {-1.f, 1.f}) {
          // A wheel: the unit cylinder turned to lie along the car's y axis.
          ShapeTransform t;
          const Eigen::Matrix3f r =
              Eigen::AngleAxisf(heading, Vec3f::UnitZ()).toRotationMatrix() *
              Eigen::AngleAxisf(static_cast<float>(std::numbers::pi / 2), Vec3f::UnitX())
                  .toRotationMatrix();
          t.leftCols<3>() = r * Vec3f(2 * rw, 2 * rw, wheel_w).asDiagonal();
          t.col(3) = at(sx * 0.34f * len, sy * (wid / 2 - wheel_w / 2), rw);
          AddCylinder(mesh, t, lab, id, Material::kClothDark, c.cylinder_sides);
        }
      }
      break;
    }
  }
}

WorldMesh BuildWorldMesh(const WorldDescription& world, const MeshConfig& config) {
  if (const std::string error = Validate(config); !error.empty())
    throw std::invalid_argument("BuildWorldMesh: MeshConfig: " + error);
  CheckDescription(world);
  WorldMesh mesh;
  // Roofs: the footprint's triangulation where it is simple and without holes, else cells
  // of the ground raster at the roof height.
  std::vector<bool> raster_roof(world.buildings.size(), false);
  std::vector<std::array<Vec2, 3>> roof;
  for (size_t i = 0; i < world.buildings.size() && config.roofs; ++i) {
    const Building& b = world.buildings[i];
    roof.clear();
    if (!b.footprint.holes.empty() || !EarClip(b.footprint.outer, roof)) {
      raster_roof[i] = true;
      continue;
    }
    const auto z = static_cast<float>(std::max(0.0, b.height));
    for (const auto& t : roof)
      mesh.AddTriangle(Vec3f(static_cast<float>(t[0].x()), static_cast<float>(t[0].y()), z),
                       Vec3f(static_cast<float>(t[1].x()), static_cast<float>(t[1].y()), z),
                       Vec3f(static_cast<float>(t[2].x()), static_cast<float>(t[2].y()), z),
                       LabelOf(PointLabel::kBuilding), b.id, Material::kConcrete);
  }
  GroundBuilder(world, config, raster_roof, mesh).Build();
  for (const Building& b : world.buildings) {
    AddRing(mesh, b.footprint.outer, false, b.height, b.id, config);
    for (const auto& hole : b.footprint.holes) AddRing(mesh, hole, true, b.height, b.id, config);
  }
  for (const Prop& p : world.props) AddProp(mesh, p, config);
  return mesh;
}

}  // namespace navgraph::sim
