#include "digital_map/walls.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace navgraph::digital_map {
namespace {

// Normals out of the building: (d.y, −d.x) points to the right of travel. A
// counter-clockwise outer ring has the building on its left; a clockwise courtyard ring
// has the courtyard on its right. Both put the right-hand normal out of the building.
void AddRing(const Ring& ring, size_t building, std::vector<WallSegment>& out) {
  for (size_t i = 0, n = ring.size(); i < n; ++i) {
    WallSegment s;
    s.a = ring[i];
    s.b = ring[(i + 1) % n];
    const Eigen::Vector2d d = s.b - s.a;
    if (d.norm() < 1e-9) continue;
    s.normal = Eigen::Vector2d(d.y(), -d.x()).normalized();
    s.building = building;
    out.push_back(s);
  }
}

}  // namespace

double LengthInDisc(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    double radius) {
  // |a + t (b − a) − c|² = r² : t² |d|² + 2 t d·f + |f|² − r² = 0, f = a − c.
  const Eigen::Vector2d d = b - a, f = a - c;
  const double A = d.squaredNorm();
  if (A <= 0.0) return 0.0;
  const double B = 2.0 * d.dot(f), C = f.squaredNorm() - radius * radius;
  const double disc = B * B - 4.0 * A * C;
  if (disc <= 0.0) return 0.0;
  const double root = std::sqrt(disc);
  const double t0 = std::max(0.0, (-B - root) / (2.0 * A));
  const double t1 = std::min(1.0, (-B + root) / (2.0 * A));
  return t1 > t0 ? (t1 - t0) * std::sqrt(A) : 0.0;
}

WallIndex::WallIndex(const DigitalMap& map, double cell) : cell_(cell) {
  if (!(cell > 0.0))
    throw std::invalid_argument("WallIndex: cell = " + std::to_string(cell) + " m, expected > 0");
  for (size_t i = 0; i < map.buildings.size(); ++i) {
    AddRing(map.buildings[i].outer, i, segments_);
    for (const Ring& hole : map.buildings[i].holes) AddRing(hole, i, segments_);
  }
  // Each segment in every cell its bounding box touches (segments are short: a façade).
  for (size_t s = 0; s < segments_.size(); ++s) {
    const Eigen::Vector2d lo = segments_[s].a.cwiseMin(segments_[s].b) / cell_;
    const Eigen::Vector2d hi = segments_[s].a.cwiseMax(segments_[s].b) / cell_;
    for (int64_t i = static_cast<int64_t>(std::floor(lo.x()));
         i <= static_cast<int64_t>(std::floor(hi.x())); ++i)
      for (int64_t j = static_cast<int64_t>(std::floor(lo.y()));
           j <= static_cast<int64_t>(std::floor(hi.y())); ++j)
        cells_[Key(i, j)].push_back(s);
  }
}

std::vector<NearWall> WallIndex::Near(const Eigen::Vector2d& at, double radius) const {
  std::vector<size_t> candidates;
  const int64_t i0 = static_cast<int64_t>(std::floor((at.x() - radius) / cell_));
  const int64_t i1 = static_cast<int64_t>(std::floor((at.x() + radius) / cell_));
  const int64_t j0 = static_cast<int64_t>(std::floor((at.y() - radius) / cell_));
  const int64_t j1 = static_cast<int64_t>(std::floor((at.y() + radius) / cell_));
  for (int64_t i = i0; i <= i1; ++i) {
    for (int64_t j = j0; j <= j1; ++j) {
      const auto it = cells_.find(Key(i, j));
      if (it != cells_.end())
        candidates.insert(candidates.end(), it->second.begin(), it->second.end());
    }
  }
  std::sort(candidates.begin(), candidates.end());
  candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
  std::vector<NearWall> out;
  for (const size_t s : candidates) {
    const WallSegment& w = segments_[s];
    const double length = LengthInDisc(w.a, w.b, at, radius);
    if (length <= 0.0) continue;
    out.push_back({&w, length, std::atan2(w.normal.y(), w.normal.x())});
  }
  return out;
}

}  // namespace navgraph::digital_map
