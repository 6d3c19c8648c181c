#include "mapping/map_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "io/cloud_io.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::mapping {
namespace {

bool Finite(const Eigen::Isometry3d& pose) { return pose.matrix().allFinite(); }

}  // namespace

std::string Validate(const MapBuilderConfig& c) {
  std::ostringstream out;
  base::AppendPrefixed(out, "map.", Validate(c.map));
  if (!(c.keyframe_voxel >= 0))
    base::AddViolation(out, "keyframe_voxel", c.keyframe_voxel, "keyframe_voxel >= 0");
  if (!(c.min_range >= 0)) base::AddViolation(out, "min_range", c.min_range, "min_range >= 0");
  if (!(c.max_range > c.min_range))
    base::AddViolation(out, "max_range", c.max_range, "max_range > min_range");
  if (!(c.rebuild_translation >= 0))
    base::AddViolation(out, "rebuild_translation", c.rebuild_translation,
                       "rebuild_translation >= 0");
  if (!(c.rebuild_rotation >= 0))
    base::AddViolation(out, "rebuild_rotation", c.rebuild_rotation, "rebuild_rotation >= 0");
  if (!(c.tile_size > 0)) base::AddViolation(out, "tile_size", c.tile_size, "tile_size > 0");
  if (c.resident_keyframes < 1)
    base::AddViolation(out, "resident_keyframes", c.resident_keyframes, "resident_keyframes >= 1");
  return out.str();
}

namespace {
const MapBuilderConfig& Checked(const MapBuilderConfig& config) {
  if (const auto error = Validate(config); !error.empty()) throw std::invalid_argument(error);
  return config;
}
}  // namespace

MapBuilder::MapBuilder(const MapBuilderConfig& config)
    : config_(Checked(config)), map_(config.map) {}

void MapBuilder::AddKeyframe(uint64_t id, int64_t stamp_ns, const Eigen::Isometry3d& sensor_pose,
                             std::span<const msgs::Point> cloud) {
  if (!keyframes_.empty() && id <= keyframes_.back().id) {
    throw std::invalid_argument("MapBuilder::AddKeyframe: id " + std::to_string(id) +
                                " is not greater than the last keyframe's " +
                                std::to_string(keyframes_.back().id));
  }
  if (!Finite(sensor_pose)) {
    throw std::invalid_argument("MapBuilder::AddKeyframe: keyframe " + std::to_string(id) +
                                " has a non-finite pose");
  }
  Keyframe k;
  k.id = id;
  k.stamp_ns = stamp_ns;
  k.pose = sensor_pose;
  const double min2 = config_.min_range * config_.min_range;
  const double max2 = config_.max_range * config_.max_range;
  scratch_.clear();
  for (const auto& p : cloud) {
    const double r2 = double(p.x) * p.x + double(p.y) * p.y + double(p.z) * p.z;
    if (std::isfinite(r2) && r2 >= min2 && r2 <= max2) scratch_.push_back(p);
  }
  k.cloud =
      config_.keyframe_voxel > 0 ? VoxelDownsample(scratch_, config_.keyframe_voxel) : scratch_;
  if (!config_.spill_dir.empty()) {
    // Written first (a failed write leaves the builder as it was), so that a fault later
    // loses nothing; dropped from memory once it is old.
    std::error_code ec;
    std::filesystem::create_directories(config_.spill_dir, ec);
    io::WritePcd(config_.spill_dir / KeyframeFileName(id), k.cloud);
  }
  keyframes_.push_back(std::move(k));
  if (!config_.spill_dir.empty() && keyframes_.size() > size_t(config_.resident_keyframes))
    Spill(keyframes_.size() - 1 - size_t(config_.resident_keyframes));
  if (!dirty_ && config_.incremental) {
    Insert(static_cast<uint32_t>(keyframes_.size() - 1));
  } else {
    dirty_ = true;
  }
}

bool MapBuilder::SetPose(uint64_t id, const Eigen::Isometry3d& sensor_pose) {
  auto it = std::lower_bound(keyframes_.begin(), keyframes_.end(), id,
                             [](const Keyframe& k, uint64_t v) { return k.id < v; });
  if (it == keyframes_.end() || it->id != id || !Finite(sensor_pose)) return false;
  const Eigen::Isometry3d delta = it->pose.inverse() * sensor_pose;
  const double angle = Eigen::AngleAxisd(delta.rotation()).angle();
  if (delta.translation().norm() > config_.rebuild_translation ||
      angle > config_.rebuild_rotation) {
    dirty_ = true;
  }
  it->pose = sensor_pose;
  return true;
}

std::string KeyframeFileName(uint64_t id) {
  char name[32];
  std::snprintf(name, sizeof(name), "kf_%06llu.pcd", static_cast<unsigned long long>(id));
  return name;
}

void MapBuilder::Spill(size_t index) {
  Keyframe& k = keyframes_[index];
  if (k.spilled) return;
  std::vector<msgs::Point>().swap(k.cloud);
  k.spilled = true;
}

const std::vector<msgs::Point>& MapBuilder::Cloud(size_t index) {
  const Keyframe& k = keyframes_.at(index);
  if (!k.spilled) return k.cloud;
  if (loaded_index_ != index) {
    loaded_index_ = SIZE_MAX;
    loaded_ = io::ReadPcd(config_.spill_dir / KeyframeFileName(k.id));
    loaded_index_ = index;
  }
  return loaded_;
}

void MapBuilder::Insert(uint32_t index) {
  const std::vector<msgs::Point>& cloud = Cloud(index);
  const Keyframe& k = keyframes_[index];
  scratch_.resize(cloud.size());
  const Eigen::Matrix3f r = k.pose.rotation().cast<float>();
  const Eigen::Vector3f t = k.pose.translation().cast<float>();
  for (size_t i = 0; i < cloud.size(); ++i) {
    msgs::Point p = cloud[i];
    const Eigen::Vector3f q = r * Eigen::Vector3f(p.x, p.y, p.z) + t;
    p.x = q.x();
    p.y = q.y();
    p.z = q.z();
    scratch_[i] = p;
  }
  // Scan numbers start at 1: 0 is "never hit" for the revisit update.
  map_.Insert(scratch_, k.pose.translation(), index + 1);
}

bool MapBuilder::Update() {
  if (!dirty_) return false;
  map_.Clear();
  for (uint32_t i = 0; i < keyframes_.size(); ++i) Insert(i);
  dirty_ = false;
  ++rebuilds_;
  return true;
}

const VoxelMap& MapBuilder::map() {
  Update();
  return map_;
}

std::vector<std::filesystem::path> MapBuilder::Write(const std::filesystem::path& dir,
                                                     const MapWriteOptions& options) {
  Update();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create the directory: " + ec.message());
  const std::vector<msgs::Point> points = map_.Points();
  std::vector<std::filesystem::path> written;
  if (options.pcd) {
    written.push_back(dir / "map.pcd");
    io::WritePcd(written.back(), points, options.binary);
  }
  if (options.ply) {
    written.push_back(dir / "map.ply");
    io::WritePly(written.back(), points, options.binary);
  }
  if (options.tiles) {
    const auto tiles_dir = dir / "tiles";
    std::filesystem::create_directories(tiles_dir, ec);
    if (ec) {
      throw std::runtime_error(tiles_dir.string() +
                               ": cannot create the directory: " + ec.message());
    }
    // Tiles of an earlier write that the map no longer reaches must not stay behind.
    for (const auto& entry : std::filesystem::directory_iterator(tiles_dir)) {
      const std::string name = entry.path().filename().string();
      if (name.starts_with("tile_") && entry.path().extension() == ".pcd") {
        std::filesystem::remove(entry.path(), ec);
      }
    }
    for (const auto& tile : SplitIntoTiles(points, config_.tile_size)) {
      written.push_back(tiles_dir /
                        ("tile_" + std::to_string(tile.x) + "_" + std::to_string(tile.y) + ".pcd"));
      io::WritePcd(written.back(), tile.points, options.binary);
    }
  }
  return written;
}

std::size_t MapBuilder::memory_bytes() const {
  std::size_t bytes = keyframes_.capacity() * sizeof(Keyframe);
  for (const auto& k : keyframes_) bytes += k.cloud.capacity() * sizeof(msgs::Point);
  bytes += loaded_.capacity() * sizeof(msgs::Point);
  // A hash node of the voxel map: key, voxel, next pointer and the bucket pointer.
  bytes += map_.size() * (sizeof(uint64_t) + 64 + 2 * sizeof(void*));
  return bytes;
}

}  // namespace navgraph::mapping
