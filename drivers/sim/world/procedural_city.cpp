#include "sim/world/procedural_city.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "navgraph/base/random.hpp"
#include "navgraph/base/violation.hpp"
#include "sim/world/geometry2d.hpp"

namespace navgraph::sim {
namespace {

using geom::Ring;
using Vec = Eigen::Vector2d;

// Extra clearance between a block's buildable rectangle and the road bands: covers the tilt
// of the jittered streets and rounding.
constexpr double kSafety = 0.3;

struct Rect {
  double x0, y0, x1, y1;
  double w() const { return x1 - x0; }
  double h() const { return y1 - y0; }
};

Ring RectRing(const Rect& r) { return {{r.x0, r.y0}, {r.x1, r.y0}, {r.x1, r.y1}, {r.x0, r.y1}}; }

void MakeCounterClockwise(Ring& ring) {
  if (geom::SignedArea(ring) < 0.0) std::reverse(ring.begin(), ring.end());
}

// One street line of the grid: its cross-section.
struct LineSpec {
  RoadKind kind = RoadKind::kResidential;
  int lanes = 2;
  double lane_width = 3.0;
  double sidewalk = 2.0;
  double kerb = 0.12;
  double half_band() const { return 0.5 * lanes * lane_width + sidewalk; }
};

class CityBuilder {
 public:
  explicit CityBuilder(const CityConfig& c) : c_(c), rng_(c.seed) {}

  WorldDescription Build();

 private:
  void MakeGrid();
  void MakeRoads();
  void MakeBlocks();
  void MakeCrossings();
  void FillLots(const Rect& r, double lot_max);
  void SplitLots(const Rect& r, double lot_max, std::vector<Rect>& lots);
  void AddBuilding(const Rect& lot);
  void AddCourtyardBlock(const Rect& r);
  void AddPark(const Rect& r);
  // Parks and squares lie at the level of the sidewalks around them (the mean kerb).
  double BlockLevel() const { return 0.5 * (c_.kerb_min + c_.kerb_max); }
  void AddSquare(const Rect& r);
  void SetBounds();
  double DrawHeight(bool tower);
  void PushBuilding(Polygon footprint, double height);

  // The buildable rectangle between x-lines i0, i1 and y-lines j0, j1 (i0 < i1, j0 < j1).
  Rect Interior(int i0, int i1, int j0, int j1, double extra) const;

  const CityConfig& c_;
  base::Rng rng_;
  WorldDescription w_;
  std::vector<double> xs_, ys_;               // grid line positions before the jitter
  std::vector<std::vector<Vec>> p_;           // p_[i][j]: intersection of x-line i, y-line j
  std::vector<LineSpec> xline_, yline_;       // cross-sections
  int park_i_ = -1, park_j_ = -1;             // park: blocks (park_i_, park_j_) and its
  bool park_along_x_ = true;                  // neighbour east (true) or north (false)
  bool park_two_ = false;                     // two blocks (else park_i_, park_j_ only)
  std::vector<std::pair<int, int>> squares_;  // square blocks
  double max_half_band_ = 0.0;
};

WorldDescription CityBuilder::Build() {
  w_.name = c_.name;
  char buf[256];
  std::snprintf(buf, sizeof(buf),
                "+proj=tmerc +lat_0=%.9f +lon_0=%.9f +k=1 +x_0=0 +y_0=0 +ellps=WGS84", c_.latitude,
                c_.longitude);
  w_.georeference.latitude = c_.latitude;
  w_.georeference.longitude = c_.longitude;
  w_.georeference.projection = buf;
  w_.georeference.attribution = "navgraph procedural city, seed " + std::to_string(c_.seed);
  MakeGrid();
  MakeRoads();
  MakeBlocks();
  MakeCrossings();
  SetBounds();
  return std::move(w_);
}

void CityBuilder::MakeGrid() {
  auto positions = [&](int blocks) {
    std::vector<double> v{0.0};
    for (int k = 0; k < blocks; ++k)
      v.push_back(v.back() + rng_.Uniform(c_.block_min, c_.block_max));
    const double mid = 0.5 * v.back();
    for (double& x : v) x -= mid;
    return v;
  };
  xs_ = positions(c_.blocks_x);
  ys_ = positions(c_.blocks_y);

  auto spec = [&](RoadKind kind) {
    LineSpec s;
    s.kind = kind;
    const bool avenue = kind != RoadKind::kResidential;
    s.lanes = avenue ? c_.avenue_lanes : c_.street_lanes;
    s.lane_width = avenue ? c_.avenue_lane_width : c_.street_lane_width;
    s.sidewalk = rng_.Uniform(c_.sidewalk_min, c_.sidewalk_max);
    if (avenue) s.sidewalk = std::max(s.sidewalk, 0.5 * (c_.sidewalk_min + c_.sidewalk_max));
    s.kerb = rng_.Uniform(c_.kerb_min, c_.kerb_max);
    return s;
  };
  // The avenues: one interior line each way.
  const int avenue_x = rng_.Int(1, c_.blocks_x - 1);
  const int avenue_y = rng_.Int(1, c_.blocks_y - 1);
  for (int i = 0; i <= c_.blocks_x; ++i) {
    xline_.push_back(spec(i == avenue_x ? RoadKind::kPrimary : RoadKind::kResidential));
  }
  for (int j = 0; j <= c_.blocks_y; ++j) {
    yline_.push_back(spec(j == avenue_y ? RoadKind::kSecondary : RoadKind::kResidential));
  }
  for (const auto& s : xline_) max_half_band_ = std::max(max_half_band_, s.half_band());
  for (const auto& s : yline_) max_half_band_ = std::max(max_half_band_, s.half_band());

  p_.assign(xs_.size(), std::vector<Vec>(ys_.size()));
  const double jit = c_.intersection_jitter;
  for (size_t i = 0; i < xs_.size(); ++i) {
    for (size_t j = 0; j < ys_.size(); ++j) {
      p_[i][j] = Vec(xs_[i] + rng_.Uniform(-jit, jit), ys_[j] + rng_.Uniform(-jit, jit));
    }
  }

  // The park over two blocks: the residential street segment between them is removed,
  // which leaves T-junctions. Across an x-line i (blocks i-1 and i in row j) when both
  // remaining pieces of that line keep a segment, else across a y-line.
  if (c_.park) {
    std::vector<std::pair<int, int>> across_x, across_y;
    for (int i = 1; i < c_.blocks_x; ++i) {
      if (xline_[i].kind != RoadKind::kResidential) continue;
      for (int j = 1; j + 2 <= c_.blocks_y; ++j) across_x.emplace_back(i, j);
    }
    for (int j = 1; j < c_.blocks_y; ++j) {
      if (yline_[j].kind != RoadKind::kResidential) continue;
      for (int i = 1; i + 2 <= c_.blocks_x; ++i) across_y.emplace_back(i, j);
    }
    if (!across_x.empty() && (across_y.empty() || rng_.Chance(0.5))) {
      const auto [i, j] = across_x[rng_.Int(0, static_cast<int>(across_x.size()) - 1)];
      park_i_ = i - 1, park_j_ = j, park_along_x_ = true, park_two_ = true;
    } else if (!across_y.empty()) {
      const auto [i, j] = across_y[rng_.Int(0, static_cast<int>(across_y.size()) - 1)];
      park_i_ = i, park_j_ = j - 1, park_along_x_ = false, park_two_ = true;
    } else {
      park_i_ = rng_.Int(0, c_.blocks_x - 1), park_j_ = rng_.Int(0, c_.blocks_y - 1);
    }
  }
}

void CityBuilder::MakeRoads() {
  uint32_t id = 1;
  auto push = [&](const LineSpec& s, std::vector<Vec> line) {
    Road r;
    r.id = id++;
    r.kind = s.kind;
    r.centerline = std::move(line);
    r.lanes = s.lanes;
    r.lane_width = s.lane_width;
    r.sidewalk_width = s.sidewalk;
    r.kerb_height = s.kerb;
    w_.roads.push_back(std::move(r));
  };
  const bool two_block_park = park_two_;
  for (int i = 0; i <= c_.blocks_x; ++i) {
    std::vector<Vec> line;
    for (int j = 0; j <= c_.blocks_y; ++j) {
      line.push_back(p_[i][j]);
      // The removed segment of the park: x-line park_i_ + 1 between rows park_j_ and +1.
      if (two_block_park && park_along_x_ && i == park_i_ + 1 && j == park_j_) {
        push(xline_[i], std::move(line));
        line.clear();
      }
    }
    push(xline_[i], std::move(line));
  }
  for (int j = 0; j <= c_.blocks_y; ++j) {
    std::vector<Vec> line;
    for (int i = 0; i <= c_.blocks_x; ++i) {
      line.push_back(p_[i][j]);
      if (two_block_park && !park_along_x_ && j == park_j_ + 1 && i == park_i_) {
        push(yline_[j], std::move(line));
        line.clear();
      }
    }
    push(yline_[j], std::move(line));
  }
}

Rect CityBuilder::Interior(int i0, int i1, int j0, int j1, double extra) const {
  Rect r{-1e18, -1e18, 1e18, 1e18};
  for (int j = j0; j <= j1; ++j) {
    r.x0 = std::max(r.x0, p_[i0][j].x() + xline_[i0].half_band());
    r.x1 = std::min(r.x1, p_[i1][j].x() - xline_[i1].half_band());
  }
  for (int i = i0; i <= i1; ++i) {
    r.y0 = std::max(r.y0, p_[i][j0].y() + yline_[j0].half_band());
    r.y1 = std::min(r.y1, p_[i][j1].y() - yline_[j1].half_band());
  }
  r.x0 += kSafety + extra, r.y0 += kSafety + extra;
  r.x1 -= kSafety + extra, r.y1 -= kSafety + extra;
  return r;
}

void CityBuilder::MakeBlocks() {
  const int bx = c_.blocks_x, by = c_.blocks_y;
  // Squares: blocks other than the park's.
  auto in_park = [&](int i, int j) {
    if (park_i_ < 0) return false;
    if (i == park_i_ && j == park_j_) return true;
    return park_two_ && (park_along_x_ ? (i == park_i_ + 1 && j == park_j_)
                                       : (i == park_i_ && j == park_j_ + 1));
  };
  std::vector<std::pair<int, int>> candidates;
  for (int i = 0; i < bx; ++i) {
    for (int j = 0; j < by; ++j) {
      if (!in_park(i, j)) candidates.emplace_back(i, j);
    }
  }
  for (int k = 0; k < c_.squares && !candidates.empty(); ++k) {
    const int pick = rng_.Int(0, static_cast<int>(candidates.size()) - 1);
    squares_.push_back(candidates[pick]);
    candidates.erase(candidates.begin() + pick);
  }

  for (int i = 0; i < bx; ++i) {
    for (int j = 0; j < by; ++j) {
      if (in_park(i, j)) continue;
      const Rect r = Interior(i, i + 1, j, j + 1, 0.0);
      if (std::find(squares_.begin(), squares_.end(), std::make_pair(i, j)) != squares_.end()) {
        AddSquare(r);
        continue;
      }
      if (r.w() >= 45.0 && r.h() >= 45.0 && rng_.Chance(c_.courtyard_block_share)) {
        AddCourtyardBlock(r);
        continue;
      }
      FillLots(r, rng_.Uniform(0.7, 1.0) * c_.lot_max);
    }
  }
  if (park_i_ >= 0) {
    const bool two = park_two_;
    const int i1 = park_i_ + 1 + (two && park_along_x_ ? 1 : 0);
    const int j1 = park_j_ + 1 + (two && !park_along_x_ ? 1 : 0);
    // The ends of the removed street's pieces: keep off their band's rounded ends too.
    Rect r = Interior(park_i_, i1, park_j_, j1, 0.0);
    if (two) {
      const double cap =
          park_along_x_ ? xline_[park_i_ + 1].half_band() : yline_[park_j_ + 1].half_band();
      if (park_along_x_) {
        r.y0 = std::max(r.y0, p_[park_i_ + 1][park_j_].y() + cap + kSafety);
        r.y1 = std::min(r.y1, p_[park_i_ + 1][park_j_ + 1].y() - cap - kSafety);
      } else {
        r.x0 = std::max(r.x0, p_[park_i_][park_j_ + 1].x() + cap + kSafety);
        r.x1 = std::min(r.x1, p_[park_i_ + 1][park_j_ + 1].x() - cap - kSafety);
      }
    }
    AddPark(r);
  }

  // The row of buildings outside the perimeter streets (so that the perimeter streets have
  // walls on both sides). Kept off every band's rounded end by the widest half band.
  if (c_.edge_depth > 0.0) {
    double west = 1e18, east = -1e18, south = 1e18, north = -1e18;
    for (int j = 0; j <= by; ++j) {
      west = std::min(west, p_[0][j].x()), east = std::max(east, p_[bx][j].x());
    }
    for (int i = 0; i <= bx; ++i) {
      south = std::min(south, p_[i][0].y()), north = std::max(north, p_[i][by].y());
    }
    const double gap = max_half_band_ + kSafety;
    const double d = c_.edge_depth;
    const double lm = std::max(c_.lot_max, d + 1.0);
    FillLots({west - gap - d, south - gap - d, west - gap, north + gap + d}, lm);
    FillLots({east + gap, south - gap - d, east + gap + d, north + gap + d}, lm);
    FillLots({west - gap + 2.0, south - gap - d, east + gap - 2.0, south - gap}, lm);
    FillLots({west - gap + 2.0, north + gap, east + gap - 2.0, north + gap + d}, lm);
  }
}

void CityBuilder::SplitLots(const Rect& r, double lot_max, std::vector<Rect>& lots) {
  const bool along_x = r.w() >= r.h();
  const double len = along_x ? r.w() : r.h();
  if (r.w() <= lot_max && r.h() <= lot_max) {
    lots.push_back(r);
    return;
  }
  const double gap =
      rng_.Chance(c_.alley_share) ? rng_.Uniform(3.0, c_.alley_width_max) : rng_.Uniform(1.0, 2.0);
  const double avail = len - gap;
  if (avail < 2.0 * c_.lot_min) {
    lots.push_back(r);
    return;
  }
  const double lo = std::max(0.3, c_.lot_min / avail), hi = std::min(0.7, 1.0 - c_.lot_min / avail);
  const double f = lo < hi ? rng_.Uniform(lo, hi) : 0.5;
  const double cut = f * avail;
  Rect a = r, b = r;
  if (along_x) {
    a.x1 = r.x0 + cut, b.x0 = a.x1 + gap;
  } else {
    a.y1 = r.y0 + cut, b.y0 = a.y1 + gap;
  }
  SplitLots(a, lot_max, lots);
  SplitLots(b, lot_max, lots);
}

void CityBuilder::FillLots(const Rect& r, double lot_max) {
  if (r.w() < c_.lot_min || r.h() < c_.lot_min) return;
  std::vector<Rect> lots;
  SplitLots(r, lot_max, lots);
  for (const Rect& lot : lots) {
    if (rng_.Chance(0.04)) continue;  // a vacant lot
    AddBuilding(lot);
  }
}

double CityBuilder::DrawHeight(bool tower) {
  if (tower) return rng_.Uniform(c_.height_max, c_.tower_height_max);
  // Low buildings are more common than high ones.
  const double u = std::pow(rng_.Uniform(), 1.7);
  return c_.height_min + u * (c_.height_max - c_.height_min);
}

void CityBuilder::PushBuilding(Polygon footprint, double height) {
  Building b;
  b.footprint = std::move(footprint);
  b.height = height;
  w_.buildings.push_back(std::move(b));
}

void CityBuilder::AddBuilding(const Rect& lot) {
  // Small setbacks on every side.
  Rect r = lot;
  r.x0 += rng_.Uniform(0.0, c_.setback_max), r.x1 -= rng_.Uniform(0.0, c_.setback_max);
  r.y0 += rng_.Uniform(0.0, c_.setback_max), r.y1 -= rng_.Uniform(0.0, c_.setback_max);
  const double w = r.w(), h = r.h();
  if (w < 6.0 || h < 6.0) return;

  Polygon fp;
  const bool tower = rng_.Chance(c_.tower_share);
  if (tower) {
    // A slender tower somewhere in its lot.
    const double tw = std::min(w, rng_.Uniform(14.0, 24.0));
    const double th = std::min(h, rng_.Uniform(14.0, 24.0));
    const double x0 = r.x0 + rng_.Uniform(0.0, w - tw), y0 = r.y0 + rng_.Uniform(0.0, h - th);
    fp.outer = RectRing({x0, y0, x0 + tw, y0 + th});
    PushBuilding(std::move(fp), DrawHeight(true));
    return;
  }

  const double u = rng_.Uniform();
  const bool flip_x = rng_.Chance(0.5), flip_y = rng_.Chance(0.5);
  auto place = [&](Ring ring, bool transpose) {
    for (Vec& p : ring) {
      if (transpose) p = Vec(p.y(), p.x());
      if (flip_x) p.x() = w - p.x();
      if (flip_y) p.y() = h - p.y();
      p += Vec(r.x0, r.y0);
    }
    MakeCounterClockwise(ring);
    return ring;
  };
  if (w >= 26.0 && h >= 26.0 && u < 0.2) {
    // Courtyard building: the hole clockwise.
    const double d = rng_.Uniform(8.0, std::min(12.0, 0.5 * (std::min(w, h) - 6.0)));
    fp.outer = RectRing(r);
    Ring hole = RectRing({r.x0 + d, r.y0 + d, r.x1 - d, r.y1 - d});
    std::reverse(hole.begin(), hole.end());
    fp.holes.push_back(std::move(hole));
  } else if (w >= 16.0 && h >= 16.0 && u < 0.45) {
    // L-shape: one corner cut away.
    const double a = w * rng_.Uniform(0.35, 0.6), b = h * rng_.Uniform(0.35, 0.6);
    fp.outer = place({{0, 0}, {w, 0}, {w, h - b}, {w - a, h - b}, {w - a, h}, {0, h}}, false);
  } else if (std::max(w, h) >= 24.0 && std::min(w, h) >= 16.0 && u < 0.6) {
    // U-shape: a notch in the middle of a long side.
    const bool transpose = h > w;
    const double lw = transpose ? h : w, lh = transpose ? w : h;
    const double n0 = lw * rng_.Uniform(0.25, 0.35), n1 = lw - lw * rng_.Uniform(0.25, 0.35);
    const double d = lh * rng_.Uniform(0.35, 0.6);
    fp.outer =
        place({{0, 0}, {lw, 0}, {lw, lh}, {n1, lh}, {n1, lh - d}, {n0, lh - d}, {n0, lh}, {0, lh}},
              transpose);
  } else {
    fp.outer = RectRing(r);
  }
  PushBuilding(std::move(fp), DrawHeight(false));
}

void CityBuilder::AddCourtyardBlock(const Rect& block) {
  Rect r = block;
  const double s = rng_.Uniform(0.0, c_.setback_max);
  r.x0 += s, r.y0 += s, r.x1 -= s, r.y1 -= s;
  const double d = rng_.Uniform(12.0, 16.0);
  Polygon fp;
  fp.outer = RectRing(r);
  Ring hole = RectRing({r.x0 + d, r.y0 + d, r.x1 - d, r.y1 - d});
  std::reverse(hole.begin(), hole.end());
  fp.holes.push_back(std::move(hole));
  PushBuilding(std::move(fp), std::min(c_.height_max, DrawHeight(false) + 6.0));
}

void CityBuilder::AddPark(const Rect& r) {
  // Lawns in four quadrants around a cross of gravel paths.
  const double pw = rng_.Uniform(3.0, 4.5);
  const double xm = r.x0 + r.w() * rng_.Uniform(0.4, 0.6);
  const double ym = r.y0 + r.h() * rng_.Uniform(0.4, 0.6);
  const double a0 = xm - 0.5 * pw, a1 = xm + 0.5 * pw, b0 = ym - 0.5 * pw, b1 = ym + 0.5 * pw;
  const Rect lawns[] = {
      {r.x0, r.y0, a0, b0}, {a1, r.y0, r.x1, b0}, {a1, b1, r.x1, r.y1}, {r.x0, b1, a0, r.y1}};
  for (const Rect& l : lawns) {
    Area a;
    a.polygon.outer = RectRing(l);
    a.surface = Surface::kGrass;
    a.elevation = BlockLevel();
    w_.areas.push_back(std::move(a));
  }
  Area path;
  path.surface = Surface::kGravel;
  path.elevation = BlockLevel();
  path.polygon.outer = {{a0, r.y0}, {a1, r.y0}, {a1, b0}, {r.x1, b0}, {r.x1, b1}, {a1, b1},
                        {a1, r.y1}, {a0, r.y1}, {a0, b1}, {r.x0, b1}, {r.x0, b0}, {a0, b0}};
  w_.areas.push_back(std::move(path));
}

void CityBuilder::AddSquare(const Rect& r) {
  Area a;
  a.polygon.outer = RectRing(r);
  a.surface = Surface::kPaving;
  a.elevation = BlockLevel();
  w_.areas.push_back(std::move(a));
}

void CityBuilder::MakeCrossings() {
  // Across each road on each side of every vertex it shares with another road, just
  // outside the other road's carriageway.
  const auto& roads = w_.roads;
  for (size_t a = 0; a < roads.size(); ++a) {
    const auto& line = roads[a].centerline;
    for (size_t k = 0; k < line.size(); ++k) {
      double other_half = -1.0;
      for (size_t b = 0; b < roads.size(); ++b) {
        if (b == a) continue;
        for (const Vec& q : roads[b].centerline) {
          if ((q - line[k]).norm() < 1e-6) {
            other_half = std::max(other_half, 0.5 * roads[b].carriageway_width());
          }
        }
      }
      if (other_half < 0.0) continue;
      for (int side : {-1, 1}) {
        const long n = static_cast<long>(k) + side;
        if (n < 0 || n >= static_cast<long>(line.size())) continue;
        const Vec seg = line[n] - line[k];
        const double offset = other_half + c_.crossing_setback + 0.5 * c_.crossing_width;
        if (seg.norm() < 2.0 * offset + c_.crossing_width) continue;
        const Vec dir = seg.normalized();
        Crossing x;
        x.center = line[k] + offset * dir;
        x.along = Vec(-dir.y(), dir.x());
        x.length = roads[a].carriageway_width();
        x.width = c_.crossing_width;
        w_.crossings.push_back(x);
      }
    }
  }
}

void CityBuilder::SetBounds() {
  uint32_t id = static_cast<uint32_t>(w_.roads.size()) + 1;
  for (auto& b : w_.buildings) b.id = id++;
  for (auto& a : w_.areas) a.id = id++;
  for (auto& x : w_.crossings) x.id = id++;

  Vec lo = Vec::Constant(1e18), hi = Vec::Constant(-1e18);
  auto grow = [&](const Vec& p, double r) {
    lo = lo.cwiseMin(p - Vec::Constant(r));
    hi = hi.cwiseMax(p + Vec::Constant(r));
  };
  for (const auto& r : w_.roads) {
    const double hb = 0.5 * r.carriageway_width() + r.sidewalk_width;
    for (const Vec& p : r.centerline) grow(p, hb);
  }
  for (const auto& b : w_.buildings) {
    for (const Vec& p : b.footprint.outer) grow(p, 0.0);
  }
  w_.min = lo - Vec::Constant(c_.margin);
  w_.max = hi + Vec::Constant(c_.margin);
}

}  // namespace

std::string Validate(const CityConfig& c) {
  if (c.blocks_x < 2) return base::Violation("blocks_x", c.blocks_x, "blocks_x >= 2");
  if (c.blocks_y < 2) return base::Violation("blocks_y", c.blocks_y, "blocks_y >= 2");
  if (c.blocks_x > 40) return base::Violation("blocks_x", c.blocks_x, "blocks_x <= 40");
  if (c.blocks_y > 40) return base::Violation("blocks_y", c.blocks_y, "blocks_y <= 40");
  if (!(c.block_min >= 40.0)) return base::Violation("block_min", c.block_min, "block_min >= 40");
  if (!(c.block_max >= c.block_min))
    return base::Violation("block_max", c.block_max, "block_max >= block_min");
  if (!(c.block_max <= 500.0)) return base::Violation("block_max", c.block_max, "block_max <= 500");
  if (!(c.intersection_jitter >= 0.0 && c.intersection_jitter <= 0.05 * c.block_min)) {
    return base::Violation("intersection_jitter", c.intersection_jitter,
                           "0 <= intersection_jitter <= 0.05 * block_min");
  }
  if (c.avenue_lanes < 1 || c.avenue_lanes > 8) {
    return base::Violation("avenue_lanes", c.avenue_lanes, "1 <= avenue_lanes <= 8");
  }
  if (c.street_lanes < 1 || c.street_lanes > 8) {
    return base::Violation("street_lanes", c.street_lanes, "1 <= street_lanes <= 8");
  }
  if (!(c.avenue_lane_width >= 2.0 && c.avenue_lane_width <= 5.0)) {
    return base::Violation("avenue_lane_width", c.avenue_lane_width, "2 <= avenue_lane_width <= 5");
  }
  if (!(c.street_lane_width >= 2.0 && c.street_lane_width <= 5.0)) {
    return base::Violation("street_lane_width", c.street_lane_width, "2 <= street_lane_width <= 5");
  }
  if (!(c.sidewalk_min >= 0.0))
    return base::Violation("sidewalk_min", c.sidewalk_min, "sidewalk_min >= 0");
  if (!(c.sidewalk_max >= c.sidewalk_min && c.sidewalk_max <= 10.0)) {
    return base::Violation("sidewalk_max", c.sidewalk_max, "sidewalk_min <= sidewalk_max <= 10");
  }
  if (!(c.kerb_min >= 0.0)) return base::Violation("kerb_min", c.kerb_min, "kerb_min >= 0");
  if (!(c.kerb_max >= c.kerb_min && c.kerb_max <= 0.5)) {
    return base::Violation("kerb_max", c.kerb_max, "kerb_min <= kerb_max <= 0.5");
  }
  if (!(c.crossing_width > 0.0))
    return base::Violation("crossing_width", c.crossing_width, "crossing_width > 0");
  if (!(c.crossing_setback >= 0.0)) {
    return base::Violation("crossing_setback", c.crossing_setback, "crossing_setback >= 0");
  }
  if (!(c.height_min > 0.0)) return base::Violation("height_min", c.height_min, "height_min > 0");
  if (!(c.height_max >= c.height_min)) {
    return base::Violation("height_max", c.height_max, "height_max >= height_min");
  }
  if (!(c.tower_share >= 0.0 && c.tower_share <= 1.0)) {
    return base::Violation("tower_share", c.tower_share, "0 <= tower_share <= 1");
  }
  if (!(c.tower_height_max >= c.height_max)) {
    return base::Violation("tower_height_max", c.tower_height_max,
                           "tower_height_max >= height_max");
  }
  if (!(c.setback_max >= 0.0 && c.setback_max <= 10.0)) {
    return base::Violation("setback_max", c.setback_max, "0 <= setback_max <= 10");
  }
  if (!(c.lot_min >= 8.0)) return base::Violation("lot_min", c.lot_min, "lot_min >= 8");
  if (!(c.lot_max >= 2.0 * c.lot_min))
    return base::Violation("lot_max", c.lot_max, "lot_max >= 2 * lot_min");
  if (!(c.alley_share >= 0.0 && c.alley_share <= 1.0)) {
    return base::Violation("alley_share", c.alley_share, "0 <= alley_share <= 1");
  }
  if (!(c.alley_width_max >= 3.0)) {
    return base::Violation("alley_width_max", c.alley_width_max, "alley_width_max >= 3");
  }
  if (!(c.courtyard_block_share >= 0.0 && c.courtyard_block_share <= 1.0)) {
    return base::Violation("courtyard_block_share", c.courtyard_block_share,
                           "0 <= courtyard_block_share <= 1");
  }
  if (c.squares < 0 || c.squares > 2)
    return base::Violation("squares", c.squares, "0 <= squares <= 2");
  if (!(c.edge_depth >= 0.0)) return base::Violation("edge_depth", c.edge_depth, "edge_depth >= 0");
  if (!(c.margin >= 0.0)) return base::Violation("margin", c.margin, "margin >= 0");
  if (!(c.latitude >= -85.0 && c.latitude <= 85.0)) {
    return base::Violation("latitude", c.latitude, "-85 <= latitude <= 85");
  }
  if (!(c.longitude >= -180.0 && c.longitude <= 180.0)) {
    return base::Violation("longitude", c.longitude, "-180 <= longitude <= 180");
  }
  return "";
}

WorldDescription GenerateCity(const CityConfig& config) {
  if (const std::string e = Validate(config); !e.empty()) {
    throw std::invalid_argument("GenerateCity: " + e);
  }
  return CityBuilder(config).Build();
}

}  // namespace navgraph::sim
