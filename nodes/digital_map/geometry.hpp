#pragma once

// Plane geometry on map rings (digital_map.hpp's Ring: not closed, the last vertex joins
// the first). Shared by the digital map and the simulator's worlds; all functions pure.

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace navgraph::digital_map {

// Shoelace area: positive for a counter-clockwise ring.
inline double SignedArea(const std::vector<Eigen::Vector2d>& ring) {
  double a = 0.0;
  for (size_t i = 0, n = ring.size(); i < n; ++i) {
    const Eigen::Vector2d& p = ring[i];
    const Eigen::Vector2d& q = ring[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

// The area centroid of a ring (its vertex mean for a degenerate one).
inline Eigen::Vector2d Centroid(const std::vector<Eigen::Vector2d>& ring) {
  const double a = SignedArea(ring);
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  if (std::abs(a) < 1e-12) {
    for (const auto& p : ring) c += p;
    return c / static_cast<double>(ring.size());
  }
  // Relative to the first vertex, so large coordinates do not cancel.
  const Eigen::Vector2d o = ring.front();
  for (size_t i = 0, n = ring.size(); i < n; ++i) {
    const Eigen::Vector2d p = ring[i] - o;
    const Eigen::Vector2d q = ring[(i + 1) % n] - o;
    const double cross = p.x() * q.y() - q.x() * p.y();
    c += (p + q) * cross;
  }
  return o + c / (6.0 * a);
}

// An axis-aligned box that grows to hold the points added; empty (not Valid) at first.
struct Bounds {
  Eigen::Vector2d min = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d max = Eigen::Vector2d::Constant(-std::numeric_limits<double>::infinity());

  void Add(const Eigen::Vector2d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool Contains(const Eigen::Vector2d& p) const {
    return p.x() >= min.x() && p.x() <= max.x() && p.y() >= min.y() && p.y() <= max.y();
  }
  bool Valid() const { return min.x() <= max.x() && min.y() <= max.y(); }
};

// Even-odd point-in-ring test (a point on the boundary may go either way).
inline bool PointInRing(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& ring) {
  bool inside = false;
  for (size_t i = 0, n = ring.size(), j = n - 1; i < n; j = i++) {
    const Eigen::Vector2d& a = ring[i];
    const Eigen::Vector2d& b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

}  // namespace navgraph::digital_map
