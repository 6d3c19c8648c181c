#pragma once

// The walls of the digital map as segments, with the direction each faces, found near any
// position: what the Gaussian-map azimuth (paper Sec. 3.1) compares its dominant wall
// normals with, and what the wall matcher's tests know the answer from.

#include <Eigen/Core>
#include <cstddef>
#include <unordered_map>
#include <vector>

#include "digital_map/digital_map.hpp"

namespace navgraph::digital_map {

struct WallSegment {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  // Unit normal pointing out of the building, into the street (or into a courtyard).
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();
  size_t building = 0;  // index into DigitalMap::buildings
};

// A wall near a position: the part of a segment inside the disc.
struct NearWall {
  const WallSegment* segment = nullptr;
  double length = 0.0;  // [m] of the segment inside the disc
  double angle = 0.0;   // of the outward normal, atan2(n.y, n.x) [rad], (−π, π]
};

class WallIndex {
 public:
  // Every edge of every outer ring and courtyard, bucketed in square cells of `cell` [m].
  explicit WallIndex(const DigitalMap& map, double cell = 10.0);

  const std::vector<WallSegment>& segments() const { return segments_; }

  // The walls with a part within `radius` [m] of `at`, in segment order.
  std::vector<NearWall> Near(const Eigen::Vector2d& at, double radius) const;

 private:
  static int64_t Key(int64_t i, int64_t j) { return (i << 32) ^ (j & 0xffffffff); }

  double cell_;
  std::vector<WallSegment> segments_;
  std::unordered_map<int64_t, std::vector<size_t>> cells_;
};

// The length [m] of segment ab inside the disc of `radius` around c.
double LengthInDisc(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                    double radius);

}  // namespace navgraph::digital_map
