#pragma once

// The map builder of paper Sec. 2.3 and 5: the human-free static clouds of the keyframes
// (perception.human_remover's output) accumulated at their optimised poses in a voxel
// map (voxel_map.hpp), rebuilt when a loop closure moves the poses, and written as PCD
// and PLY, whole and in tiles. docs/mapping-map.md.
//
// Thread-compatible.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "mapping/voxel_map.hpp"
#include "navgraph/msgs/messages.hpp"

namespace navgraph::mapping {

struct MapBuilderConfig {
  VoxelMapConfig map;
  // Keyframe clouds are kept voxel-downsampled at this edge [m], in the sensor frame, so
  // that the map can be rebuilt at new poses; 0 keeps every point.
  double keyframe_voxel = 0.1;
  // Points nearer or farther than these ranges from the sensor are not mapped [m]: the
  // near ones are the robot itself, the far ones carry the pose's angular error.
  double min_range = 1.0;
  double max_range = 50.0;
  // A pose change below both of these does not trigger a rebuild [m], [rad].
  double rebuild_translation = 0.005;
  double rebuild_rotation = 0.0005;
  // Edge of the square tiles of the tiled output [m].
  double tile_size = 50.0;
  // true: each keyframe goes into the map as it is added, so the map is up to date at
  // every keyframe. false: the map is built once, when it is asked for (map(), Write()):
  // a replay that writes the map only at the end then does the work once, instead of once
  // during the run and again after a loop closure moves the poses.
  bool incremental = true;
  // Keyframe clouds older than the last resident_keyframes are written to spill_dir, one
  // binary PCD each under the names of keyframe_io.hpp, and dropped from memory; they are
  // read back when needed (a loop closure's submap, a rebuild). "" keeps every cloud in
  // memory. With it, memory grows with the mapped area (the voxel map), not with the time
  // driven, and the clouds are on disk as soon as they are made.
  std::filesystem::path spill_dir;
  int resident_keyframes = 64;
};

// The file name of keyframe `id`'s cloud in a keyframes directory: kf_NNNNNN.pcd.
std::string KeyframeFileName(uint64_t id);

std::string Validate(const MapBuilderConfig& config);

struct MapWriteOptions {
  bool pcd = true;    // <dir>/map.pcd
  bool ply = true;    // <dir>/map.ply
  bool tiles = true;  // <dir>/tiles/tile_<x>_<y>.pcd, x and y in tile_size units
  bool binary = true;
};

class MapBuilder {
 public:
  explicit MapBuilder(const MapBuilderConfig& config = {});  // throws std::invalid_argument

  // Adds a keyframe: its static cloud in the sensor frame and the sensor's pose in the
  // map frame. ids must increase (they order the revisit update: newer keyframes replace
  // what older ones saw). The cloud is inserted at once when the builder is incremental
  // and no rebuild is pending.
  // Throws std::invalid_argument on a repeated or decreasing id or a non-finite pose.
  void AddKeyframe(uint64_t id, int64_t stamp_ns, const Eigen::Isometry3d& sensor_pose,
                   std::span<const msgs::Point> cloud);

  // Moves a keyframe (after an optimisation). Returns false for an unknown id. A change
  // beyond rebuild_translation/rotation marks the map for a rebuild.
  bool SetPose(uint64_t id, const Eigen::Isometry3d& sensor_pose);

  // Brings the map up to date: a full rebuild from every keyframe at its current pose when
  // a pose changed, else nothing (added keyframes are already in). Returns whether it
  // rebuilt.
  bool Update();

  // The map, up to date (calls Update()).
  const VoxelMap& map();

  // Writes the map (up to date) into dir (created if missing); returns the files written.
  // Throws std::runtime_error naming the file on an I/O failure.
  std::vector<std::filesystem::path> Write(const std::filesystem::path& dir,
                                           const MapWriteOptions& options = {});

  struct Keyframe {
    uint64_t id = 0;
    int64_t stamp_ns = 0;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    std::vector<msgs::Point> cloud;  // sensor frame, downsampled; empty when spilled
    bool spilled = false;            // the cloud is in spill_dir (use Cloud())
  };
  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  // The cloud of keyframes()[index], from memory or read back from its spill file. The
  // reference is valid until the next non-const call (another Cloud(), AddKeyframe,
  // Update, map, Write). Throws std::out_of_range for a bad index and std::runtime_error
  // naming the file when a spilled cloud cannot be read.
  const std::vector<msgs::Point>& Cloud(size_t index);
  const MapBuilderConfig& config() const { return config_; }
  std::size_t rebuilds() const { return rebuilds_; }
  // Bytes held by keyframe clouds in memory and map voxels (an estimate for the memory
  // report).
  std::size_t memory_bytes() const;

 private:
  void Insert(uint32_t index);

  MapBuilderConfig config_;
  VoxelMap map_;
  std::vector<Keyframe> keyframes_;
  void Spill(size_t index);

  std::vector<msgs::Point> scratch_;
  std::vector<msgs::Point> loaded_;  // the last spilled cloud read back
  size_t loaded_index_ = SIZE_MAX;
  bool dirty_ = false;
  std::size_t rebuilds_ = 0;
};

}  // namespace navgraph::mapping
