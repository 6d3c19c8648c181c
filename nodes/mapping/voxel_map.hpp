#pragma once

// The 3D map of paper Sec. 5: static (human-free) scans accumulated at their poses in a
// sparse voxel grid, one centroid per voxel, kept up to date when the robot revisits a
// place (what a newer scan sees through is erased: "what has changed replaces what was
// there"). docs/mapping-map.md defines the update.
//
// Thread-compatible: one writer at a time; const members may be called concurrently.

#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::mapping {

struct VoxelMapConfig {
  // Edge of a map voxel [m]. A voxel keeps the centroid (and mean intensity) of the
  // points that fell into it: the map's resolution.
  double voxel_size = 0.1;
  // Revisit update by free space: a voxel is erased when rays of scans newer than its
  // newest hit have passed through it carve_min_rays times per scan that hit it (a voxel
  // that one scan saw goes after 2 rays; a wall that 20 keyframes saw needs 40 rays with no
  // hit in between, which grazing rays do not add up to). Off: the map only grows.
  bool carve = true;
  // Rays per hitting scan [rays]. More than one, so that a single noisy return does not
  // bore holes.
  int carve_min_rays = 2;
  // A ray carves only up to this distance short of its end point [m] (the surface it hit,
  // and its range noise, are never carved).
  double carve_margin = 0.3;
  // A ray that ends on the ground carves a voxel only where it passes at least this much
  // above its end point [m]: the rays that reach the road 20 m away pass 1–3 cm above it
  // just before their end points and would otherwise erode it as the robot drives on.
  double carve_clearance = 0.25;
  // Which end points are the ground: those lower than the sensor by more than
  // ground_below_sensor − ground_band [m] (the HDL-32E is 1.5 m above the road).
  double ground_below_sensor = 1.5;
  double ground_band = 0.5;
  // Rays longer than this do not carve [m]: their angular error at the far end is larger
  // than a voxel.
  double carve_max_range = 30.0;
  // The rays that carve are one per cell of this edge [m] (the first end point in the
  // cell); 0 = every point. 0.2 m traces a quarter of a 0.1 m keyframe's rays.
  double carve_ray_spacing = 0.2;
};

// "" when valid, else one "field = value. Violated constraint: ..." line per violation.
std::string Validate(const VoxelMapConfig& config);

class VoxelMap {
 public:
  explicit VoxelMap(const VoxelMapConfig& config = {});  // throws std::invalid_argument

  // Adds one scan: points already in the map frame, seen from origin (the sensor's
  // position in the map frame). scan orders the revisit update: a scan erases what it
  // sees through only in voxels last hit by smaller scan numbers. Non-finite points are
  // skipped. Returns the number of voxels this scan erased.
  std::size_t Insert(std::span<const msgs::Point> points, const Eigen::Vector3d& origin,
                     uint32_t scan);

  void Clear() {
    voxels_.clear();
    blocks_.clear();
  }
  std::size_t size() const { return voxels_.size(); }
  bool empty() const { return voxels_.empty(); }
  const VoxelMapConfig& config() const { return config_; }

  // One point per voxel: the centroid and the mean intensity of its points; label = the
  // label most of its points carried (ties: the smaller). Order: by voxel key, so the
  // output does not depend on the hash table's history.
  std::vector<msgs::Point> Points() const;

  // Points that fell into voxels of the map since it was made (including erased ones).
  uint64_t points_inserted() const { return points_inserted_; }
  uint64_t voxels_erased() const { return voxels_erased_; }

 private:
  struct Voxel {
    double sum[3] = {0, 0, 0};
    double intensity = 0;
    uint32_t count = 0;
    uint32_t last_scan = 0;  // newest scan that hit it
    uint32_t misses = 0;     // rays of newer scans through it since last_scan
    uint32_t scans = 0;      // distinct scans that hit it
    // The two most frequent labels and their counts (a cheap majority for our few classes).
    uint16_t label[2] = {0, 0};
    uint32_t label_count[2] = {0, 0};
  };
  using Key = uint64_t;
  Key KeyOf(const Eigen::Vector3d& p) const;
  static Eigen::Vector3i CellOf(Key key);
  static msgs::Point Centroid(const Voxel& v);
  std::size_t Carve(const Eigen::Vector3d& origin, const Eigen::Vector3d& end, uint32_t scan);
  // Blocks of kBlock³ voxels with their count of occupied voxels: the carving walk skips
  // empty blocks.
  static constexpr int kBlockBits = 3;
  static constexpr int kBlock = 1 << kBlockBits;
  static Key BlockOf(Key voxel_key);
  void ReleaseBlock(Key voxel_key);

  VoxelMapConfig config_;
  double inverse_size_ = 10.0;
  std::unordered_map<Key, Voxel> voxels_;
  std::unordered_map<Key, uint32_t> blocks_;
  uint64_t points_inserted_ = 0;
  uint64_t voxels_erased_ = 0;
};

// A large map cut into square tiles of edge tile_size [m] in x and y, for writing:
// tile (x, y) holds the points with x in [x·tile_size, (x+1)·tile_size), y likewise.
// Tiles in (x, y) order, points in their input order; throws std::invalid_argument when
// tile_size <= 0.
struct Tile {
  int32_t x = 0, y = 0;
  std::vector<msgs::Point> points;
};
std::vector<Tile> SplitIntoTiles(std::span<const msgs::Point> points, double tile_size);

// Voxel downsampling without a map's history: the centroid of each voxel of edge size [m],
// ordered by voxel key. Non-finite points are dropped.
std::vector<msgs::Point> VoxelDownsample(std::span<const msgs::Point> points, double size);

}  // namespace navgraph::mapping
