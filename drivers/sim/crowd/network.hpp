#pragma once

// What the crowd knows of the world: the roads, buildings, areas and the robot's route
// indexed for point queries (WorldIndex), and the paths people walk and cars drive on
// (WalkNetwork): a walkway along each side of each road with sidewalks (the centerline
// offset by ±(carriageway/2 + sidewalk/2), cut where it runs into another carriageway or
// a building), pedestrian streets, loops in plazas and parks, and the links between
// walkway ends at corners.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "sim/crowd/geometry.hpp"
#include "sim/world/world.hpp"

namespace navgraph::sim::crowd_internal {

class WorldIndex {
 public:
  WorldIndex(const WorldDescription& world, std::span<const Eigen::Vector2d> route,
             double near_route);

  const WorldDescription& world() const { return world_; }
  bool has_route() const { return !route_.empty(); }
  // Cars drive on every road but pedestrian streets.
  static bool Drivable(const Road& road) { return road.kind != RoadKind::kPedestrian; }
  double RoadDistance(size_t road, const Eigen::Vector2d& p) const;  // to the centerline
  // Within `margin` (≤ 1 m) of a drivable carriageway.
  bool InCarriageway(const Eigen::Vector2d& p, double margin) const;
  // Inside a footprint or within `margin` (≤ 1 m) of one.
  bool InBuilding(const Eigen::Vector2d& p, double margin) const;
  // The height of the surface at p: 0 on a carriageway, the kerb on a sidewalk, an area's
  // elevation, else 0.
  double SurfaceZ(const Eigen::Vector2d& p) const;
  // Within near_route of the route (everywhere when the route is empty).
  bool NearRoute(const Eigen::Vector2d& p) const;
  // A place a person may stand: `clearance` from buildings and carriageways.
  bool Free(const Eigen::Vector2d& p, double clearance) const {
    return !InBuilding(p, clearance) && !InCarriageway(p, clearance);
  }

 private:
  struct Segment {
    uint32_t road;
    Eigen::Vector2d a, b;
  };
  const WorldDescription& world_;
  std::vector<Eigen::Vector2d> route_;
  double near_route_;
  std::vector<Segment> road_segments_;
  std::vector<std::pair<uint32_t, uint32_t>> road_ranges_;  // per road: its segments
  Grid roads_{10.0}, buildings_{10.0}, areas_{10.0}, route_grid_{10.0};
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> route_segments_;
  mutable std::vector<uint32_t> scratch_;
};

struct Link {
  uint32_t way = 0;
  uint8_t end = 0;  // 0: the walkway's start, 1: its end
};

// A path at uniform spacing, with the left normal and the surface height per point.
struct Walkway {
  std::vector<Eigen::Vector2d> points;
  std::vector<Eigen::Vector2d> normals;
  std::vector<double> z;
  double ds = 0.0;                        // [m] between points
  double length = 0.0;                    // [m]
  double half_width = 0.5;                // [m] lateral room for a body's centre either side
  int32_t road = -1;                      // the road it belongs to (-1: an area's loop)
  std::array<std::vector<Link>, 2> ends;  // the walkways reachable from each end

  Eigen::Vector2d PointAt(double s) const;
  Eigen::Vector2d NormalAt(double s) const;
  Eigen::Vector2d TangentAt(double s) const;
  double ZAt(double s) const;

 private:
  void Locate(double s, size_t& i, double& f) const;
};

struct PathSample {
  uint32_t way = 0;
  uint32_t point = 0;
};

struct WalkNetwork {
  std::vector<Walkway> ways;          // where people walk
  std::vector<Walkway> lanes;         // road centerlines where cars drive (ends unused)
  std::vector<PathSample> near_ways;  // walkway points near the route
  std::vector<PathSample> near_lanes;
};

// Falls back to walkways beside the route (offset ±3 m), then to a loop around the
// world's centre, when the world has no sidewalks, pedestrian streets or areas.
WalkNetwork BuildWalkNetwork(const WorldIndex& index, std::span<const Eigen::Vector2d> route);

}  // namespace navgraph::sim::crowd_internal
