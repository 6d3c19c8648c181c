#pragma once

// Azimuth from a Gaussian map (paper Sec. 3.1). The static cloud of a revolution (ground
// and people removed) gives surface normals by PCA over neighbours; the normals of
// vertical surfaces lie on the Gaussian sphere's equator, where walls pile up into a few
// dominant normals. Each dominant normal has its rate (its share of the wall points) and
// its variance. Matched with the directions of the digital map's walls within 30 m of the
// predicted pose, they correct the heading; where no building is in range, or nothing
// matches, there is no correction and the gyro carries the heading alone.
//
// Angles of normals are taken modulo π (a wall seen from either side is the same line).

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::localization {

struct GaussianAzimuthConfig {
  // Points farther than this from the sensor are not used [m] (the paper's 30 m).
  double max_range = 30.0;
  // Voxels of this edge hold the moments the normals come from [m]; a normal is the PCA of
  // a voxel and its 26 neighbours.
  double voxel = 0.4;
  // A voxel neighbourhood needs this many points for a normal.
  int min_points = 10;
  // A normal counts as a wall's when it is within this of horizontal [deg].
  double vertical_tolerance_deg = 10.0;
  // ... and the neighbourhood is a plane: smallest eigenvalue / middle one at most this.
  double max_flatness = 0.05;
  // The Gaussian map's equator is binned at this width [deg] to find peaks.
  double bin_deg = 1.0;
  // A dominant normal gathers the wall normals within this of its peak [deg].
  double peak_window_deg = 6.0;
  // Dominant normals below this share of the wall points are dropped.
  double min_rate = 0.05;
  int max_dominant = 4;
};

// "" or one line per violated constraint.
std::string Validate(const GaussianAzimuthConfig& config);

struct DominantNormal {
  double angle = 0.0;     // in the sensor frame, [0, π) [rad]
  double rate = 0.0;      // share of the wall voxels' points
  double variance = 0.0;  // of the angles gathered [rad²]
  size_t points = 0;
};

struct GaussianMap {
  std::vector<DominantNormal> dominant;  // strongest first
  size_t points_used = 0;                // within max_range
  size_t wall_points = 0;                // in voxels with a wall normal
  // The wall voxels' centroids (x, y in the sensor frame), one per voxel in key order:
  // the wall matcher's query points (Sec. 3.2: static, non-ground, vertical surfaces).
  std::vector<Eigen::Vector2d> walls;
};

// The dominant wall normals of a cloud in the sensor frame (x, y horizontal, z up).
// Non-finite points are skipped. Throws std::invalid_argument for an invalid config.
GaussianMap DominantNormals(std::span<const msgs::Point> cloud,
                            const GaussianAzimuthConfig& config);

// A direction of the digital map's walls near the robot, in the map frame.
struct MapDirection {
  double angle = 0.0;   // of the wall's normal, [0, π) [rad]
  double length = 0.0;  // [m] of wall with this direction in range
};

struct AzimuthMatchConfig {
  // A dominant normal pairs with a map direction within this of it [deg], after turning
  // it by the predicted heading.
  double match_window_deg = 8.0;
  // A map direction needs this much wall in range to be matched [m].
  double min_map_length = 5.0;
  // The corrections of the pairs must agree within this [deg], or none is given.
  double max_disagreement_deg = 3.0;
  // The variance of a pair's correction is its dominant normal's variance over its
  // point count, inflated by this factor over its rate (low rates weigh less), plus this
  // floor for the map's own error [deg²].
  double map_variance_deg2 = 0.25;
};

std::string Validate(const AzimuthMatchConfig& config);

struct AzimuthCorrection {
  bool valid = false;
  std::string reason;       // why not, when not valid
  double correction = 0.0;  // to add to the predicted heading [rad]
  double variance = 0.0;    // of the correction [rad²]
  int pairs = 0;            // dominant normals matched
};

// The map's wall directions modulo π, from (angle of outward normal, length) pairs:
// binned at bin_deg and merged into peaks as the dominant normals are.
std::vector<MapDirection> MapDirections(std::span<const std::pair<double, double>> walls,
                                        const GaussianAzimuthConfig& config);

// Matches the dominant normals, turned by `predicted_heading`, with the map directions.
AzimuthCorrection MatchAzimuth(const GaussianMap& observed, double predicted_heading,
                               std::span<const MapDirection> map, const AzimuthMatchConfig& config);

}  // namespace navgraph::localization
