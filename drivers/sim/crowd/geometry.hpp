#pragma once

// Plane geometry for the crowd: distances to segments and polylines, point in polygon,
// offset and resampled polylines, and a uniform grid that finds the items near a point.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "digital_map/geometry.hpp"
#include "sim/world/world.hpp"

namespace navgraph::sim::crowd_internal {

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b);
// +infinity for fewer than one point; the distance to the point for one.
double DistanceToPolyline(const Eigen::Vector2d& p, std::span<const Eigen::Vector2d> line);
// Even-odd rule; a ring is not closed (its last vertex is not repeated).
bool InsideRing(const Eigen::Vector2d& p, std::span<const Eigen::Vector2d> ring);
bool InsidePolygon(const Eigen::Vector2d& p, const Polygon& polygon);
// Distance to the ring's edges (closing edge included).
double DistanceToRing(const Eigen::Vector2d& p, std::span<const Eigen::Vector2d> ring);
// Positive for a counter-clockwise ring (digital_map/geometry.hpp).
using digital_map::SignedArea;
double Length(std::span<const Eigen::Vector2d> line);
// The polyline moved by `offset` to its left (negative: right), mitred at the vertices
// (the mitre limited to twice the offset).
std::vector<Eigen::Vector2d> OffsetPolyline(std::span<const Eigen::Vector2d> line, double offset);
// Points at equal arc-length spacing ≤ max_spacing, first and last kept.
std::vector<Eigen::Vector2d> Resample(std::span<const Eigen::Vector2d> line, double max_spacing);

// Items (indices) registered over axis-aligned boxes; a query returns those whose box
// covers the cell of a point, sorted, without repeats. Thread-compatible.
class Grid {
 public:
  explicit Grid(double cell = 10.0) : cell_(cell) {}
  void Insert(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, uint32_t item);
  // Appends to `out` (cleared first) the items whose box covers p's cell.
  void Query(const Eigen::Vector2d& p, std::vector<uint32_t>& out) const;

 private:
  int64_t Key(int64_t ix, int64_t iy) const { return (ix << 32) ^ (iy & 0xffffffffll); }
  double cell_;
  std::unordered_map<int64_t, std::vector<uint32_t>> cells_;
};

}  // namespace navgraph::sim::crowd_internal
