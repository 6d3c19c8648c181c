#pragma once

// Map-to-surface error (docs/mapping-eval.md, "Map to surface"): for every point of a
// mapping run's 3D map (paper Sec. 5) the distance to the nearest triangle of the true
// static world — the simulator's WorldMesh, built from the run's scenario — and which
// triangle that is (its class says whether the error is on walls, ground or props).
//
// The closest-point query is Embree's rtcPointQuery over a triangle BVH with a
// closest-point-on-triangle callback (Ericson, Real-Time Collision Detection, 5.1.5). Why
// Embree and not a voxel hash of triangles: the simulator's mesh has long merged ground
// rectangles and wall runs (tens of metres), which a hash would have to enter into
// thousands of cells each, while a BVH holds each once and prunes by the query radius;
// Embree is already the simulator's ray caster, so the triangles are indexed the same
// way. The query radius is the caller's cut-off (1 m by default), so a point far from
// every surface costs a few node visits. Points are queried in parallel (oneTBB
// parallel_for, one result slot per point, so results do not depend on the threads).
//
// Thread-safety: Query is const and may run from several threads at once.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mapping/eval/eval_stats.hpp"

namespace navgraph::mapping {

inline constexpr uint32_t kNoTriangle = std::numeric_limits<uint32_t>::max();

struct ClosestTriangle {
  float distance = std::numeric_limits<float>::infinity();  // [m]; inf if none in reach
  uint32_t triangle = kNoTriangle;                          // index into the mesh
};

class SurfaceDistance {
 public:
  // Indexes the triangles (copied into Embree's buffers). Throws std::invalid_argument for
  // an index past the vertices and std::runtime_error with Embree's error if it fails.
  SurfaceDistance(std::span<const Eigen::Vector3f> vertices,
                  std::span<const std::array<uint32_t, 3>> triangles);
  ~SurfaceDistance();
  SurfaceDistance(const SurfaceDistance&) = delete;
  SurfaceDistance& operator=(const SurfaceDistance&) = delete;

  // The nearest triangle within max_distance [m] of each point (out.size() ==
  // points.size()); non-finite points get the default (inf, kNoTriangle).
  void Query(std::span<const Eigen::Vector3f> points, float max_distance,
             std::span<ClosestTriangle> out) const;
  ClosestTriangle Query(const Eigen::Vector3f& point, float max_distance) const;

  size_t triangles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The closest point to p on triangle (a, b, c), degenerate triangles included.
Eigen::Vector3f ClosestPointOnTriangle(const Eigen::Vector3f& p, const Eigen::Vector3f& a,
                                       const Eigen::Vector3f& b, const Eigen::Vector3f& c);

struct SurfaceEvalConfig {
  // [m] points farther than this from every static surface are "off-surface" (people,
  // moving cars, ghosts, badly registered scans): counted apart and left out of the
  // statistics, which would otherwise measure the crowd and not the map's accuracy.
  float off_surface_distance = 1.0f;
  // [m] the shares of points within these distances are reported.
  std::vector<float> within = {0.05f, 0.10f};
};

// "" if usable, else one "<field> = <value>. Violated constraint: <constraint>" per line.
std::string Validate(const SurfaceEvalConfig& config);

struct ShareWithin {
  float distance = 0.f;        // [m]
  double of_on_surface = 0.0;  // share of the on-surface points with d <= distance
  double of_all = 0.0;         // share of all (finite) map points
};

// Distances of the points whose nearest triangle has one class (msgs::PointLabel).
struct ClassSurfaceStats {
  uint16_t label = 0;
  std::string name;
  ErrorStats distance;  // [m]
};

struct SurfaceEvalResult {
  size_t points = 0;               // map points given
  size_t non_finite = 0;           // skipped
  size_t on_surface = 0;           // within off_surface_distance
  size_t off_surface = 0;          // farther
  double off_surface_share = 0.0;  // of the finite points
  ErrorStats distance;             // [m] over the on-surface points
  std::vector<ShareWithin> within;
  std::vector<ClassSurfaceStats> per_class;  // by label, classes with points only
};

// Statistics of Query's results. `triangle_labels` (one per mesh triangle, may be empty)
// gives the per-class figures; `non_finite` counts points the caller knows were invalid
// (they have the default ClosestTriangle and are not counted off-surface).
SurfaceEvalResult SummariseSurfaceDistances(std::span<const ClosestTriangle> closest,
                                            std::span<const uint16_t> triangle_labels,
                                            size_t non_finite, const SurfaceEvalConfig& config);

// A name for a msgs::PointLabel ("building", "road", ...; "label_<n>" if unknown).
std::string LabelName(uint16_t label);

}  // namespace navgraph::mapping
