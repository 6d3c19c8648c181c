#pragma once

// Small plane-geometry helpers on the world description's polygons and polylines, shared
// by the procedural city, the props, the routes and their tests. Rings are not closed
// (the last vertex is not repeated). All functions are pure.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "digital_map/geometry.hpp"

namespace navgraph::sim::geom {

using Ring = std::vector<Eigen::Vector2d>;

inline double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// The digital map's (digital_map/geometry.hpp): SignedArea (positive for a counter-clockwise
// ring) and PointInRing (even-odd; a point on the boundary may go either way).
using digital_map::PointInRing;
using digital_map::SignedArea;

inline double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                                   const Eigen::Vector2d& b, double* t_out = nullptr) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  if (t_out != nullptr) *t_out = t;
  return (a + t * ab - p).norm();
}

// True if the closed segments ab and cd share a point.
inline bool SegmentsIntersect(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                              const Eigen::Vector2d& c, const Eigen::Vector2d& d) {
  const double d1 = Cross(b - a, c - a), d2 = Cross(b - a, d - a);
  const double d3 = Cross(d - c, a - c), d4 = Cross(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) {
    return true;
  }
  auto on = [](const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& r) {
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
           std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
  };
  return (d1 == 0 && on(a, b, c)) || (d2 == 0 && on(a, b, d)) || (d3 == 0 && on(c, d, a)) ||
         (d4 == 0 && on(c, d, b));
}

inline double SegmentSegmentDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                     const Eigen::Vector2d& c, const Eigen::Vector2d& d) {
  if (SegmentsIntersect(a, b, c, d)) return 0.0;
  return std::min({PointSegmentDistance(a, c, d), PointSegmentDistance(b, c, d),
                   PointSegmentDistance(c, a, b), PointSegmentDistance(d, a, b)});
}

// Distance from a point to a ring's boundary.
inline double PointRingBoundaryDistance(const Eigen::Vector2d& p, const Ring& ring) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0, n = ring.size(); i < n; ++i) {
    best = std::min(best, PointSegmentDistance(p, ring[i], ring[(i + 1) % n]));
  }
  return best;
}

// Distance from a point to the region bounded by a ring: 0 inside.
inline double PointRingDistance(const Eigen::Vector2d& p, const Ring& ring) {
  return PointInRing(p, ring) ? 0.0 : PointRingBoundaryDistance(p, ring);
}

// Distance from the segment ab to the region bounded by a ring: 0 if they meet.
inline double SegmentRingDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                  const Ring& ring) {
  if (ring.empty()) return std::numeric_limits<double>::infinity();
  if (PointInRing(a, ring) || PointInRing(b, ring)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0, n = ring.size(); i < n; ++i) {
    best = std::min(best, SegmentSegmentDistance(a, b, ring[i], ring[(i + 1) % n]));
  }
  return best;
}

// True if the regions bounded by two rings share a point (boundaries cross or one lies
// inside the other).
inline bool RingsOverlap(const Ring& a, const Ring& b) {
  for (size_t i = 0; i < a.size(); ++i) {
    for (size_t j = 0; j < b.size(); ++j) {
      if (SegmentsIntersect(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) {
        return true;
      }
    }
  }
  return (!a.empty() && PointInRing(a[0], b)) || (!b.empty() && PointInRing(b[0], a));
}

// Distance between the regions of two rings (0 when they overlap).
inline double RingRingDistance(const Ring& a, const Ring& b) {
  if (RingsOverlap(a, b)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < a.size(); ++i) {
    for (size_t j = 0; j < b.size(); ++j) {
      best = std::min(
          best, SegmentSegmentDistance(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()]));
    }
  }
  return best;
}

// Distance from a point to a polyline.
inline double PointPolylineDistance(const Eigen::Vector2d& p, const Ring& line) {
  if (line.size() == 1) return (p - line[0]).norm();
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    best = std::min(best, PointSegmentDistance(p, line[i], line[i + 1]));
  }
  return best;
}

// A rectangle centred at c with half extents (hl along u, hw across u), counter-clockwise.
inline Ring OrientedRect(const Eigen::Vector2d& c, const Eigen::Vector2d& u, double hl, double hw) {
  const Eigen::Vector2d v(-u.y(), u.x());
  return {c - hl * u - hw * v, c + hl * u - hw * v, c + hl * u + hw * v, c - hl * u + hw * v};
}

// A regular n-gon circumscribing the circle (c, r), counter-clockwise.
inline Ring CirclePolygon(const Eigen::Vector2d& c, double r, int n = 12) {
  Ring ring;
  const double rr = r / std::cos(M_PI / n);
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n;
    ring.emplace_back(c.x() + rr * std::cos(a), c.y() + rr * std::sin(a));
  }
  return ring;
}

// Length of a polyline.
inline double PolylineLength(const Ring& line) {
  double l = 0.0;
  for (size_t i = 0; i + 1 < line.size(); ++i) l += (line[i + 1] - line[i]).norm();
  return l;
}

}  // namespace navgraph::sim::geom
