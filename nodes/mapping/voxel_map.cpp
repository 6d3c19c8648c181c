#include "mapping/voxel_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/violation.hpp"

namespace navgraph::mapping {
namespace {

// 21 bits per axis, offset so that negative cells pack: ±2^20 cells (±104 km at 0.1 m).
constexpr int kBits = 21;
constexpr int64_t kOffset = int64_t{1} << (kBits - 1);
constexpr uint64_t kMask = (uint64_t{1} << kBits) - 1;
constexpr uint64_t kInvalidKey = ~uint64_t{0};

uint64_t Pack(int64_t x, int64_t y, int64_t z) {
  if (x < -kOffset || x >= kOffset || y < -kOffset || y >= kOffset || z < -kOffset ||
      z >= kOffset) {
    return kInvalidKey;
  }
  return uint64_t(x + kOffset) | (uint64_t(y + kOffset) << kBits) |
         (uint64_t(z + kOffset) << (2 * kBits));
}

bool Finite(const msgs::Point& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

}  // namespace

std::string Validate(const VoxelMapConfig& c) {
  std::ostringstream out;
  if (!(c.voxel_size >= 1e-3))
    base::AddViolation(out, "voxel_size", c.voxel_size, "voxel_size >= 0.001");
  if (c.carve_min_rays < 1)
    base::AddViolation(out, "carve_min_rays", c.carve_min_rays, "carve_min_rays >= 1");
  if (!(c.carve_margin >= 0))
    base::AddViolation(out, "carve_margin", c.carve_margin, "carve_margin >= 0");
  if (!(c.carve_clearance >= 0))
    base::AddViolation(out, "carve_clearance", c.carve_clearance, "carve_clearance >= 0");
  if (!(c.ground_below_sensor > 0))
    base::AddViolation(out, "ground_below_sensor", c.ground_below_sensor,
                       "ground_below_sensor > 0");
  if (!(c.ground_band >= 0))
    base::AddViolation(out, "ground_band", c.ground_band, "ground_band >= 0");
  if (!(c.carve_max_range > 0))
    base::AddViolation(out, "carve_max_range", c.carve_max_range, "carve_max_range > 0");
  if (!(c.carve_ray_spacing >= 0))
    base::AddViolation(out, "carve_ray_spacing", c.carve_ray_spacing, "carve_ray_spacing >= 0");
  return out.str();
}

VoxelMap::VoxelMap(const VoxelMapConfig& config) : config_(config) {
  if (const auto error = Validate(config); !error.empty()) throw std::invalid_argument(error);
  inverse_size_ = 1.0 / config.voxel_size;
}

VoxelMap::Key VoxelMap::KeyOf(const Eigen::Vector3d& p) const {
  return Pack(static_cast<int64_t>(std::floor(p.x() * inverse_size_)),
              static_cast<int64_t>(std::floor(p.y() * inverse_size_)),
              static_cast<int64_t>(std::floor(p.z() * inverse_size_)));
}

Eigen::Vector3i VoxelMap::CellOf(Key key) {
  return Eigen::Vector3i(static_cast<int>(int64_t(key & kMask) - kOffset),
                         static_cast<int>(int64_t((key >> kBits) & kMask) - kOffset),
                         static_cast<int>(int64_t((key >> (2 * kBits)) & kMask) - kOffset));
}

// Amanatides and Woo's 3D DDA: calls visit(cell, t_in, t_out) for every cell of edge
// `size` the ray origin + t·dir (|dir| = 1) passes through for t in [t0, t1], in order;
// visit returns false to stop.
template <class Visit>
void WalkCells(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t0, double t1,
               double size, Visit&& visit) {
  const Eigen::Vector3d start = (origin + t0 * dir) / size;
  Eigen::Vector3i cell(static_cast<int>(std::floor(start.x())),
                       static_cast<int>(std::floor(start.y())),
                       static_cast<int>(std::floor(start.z())));
  Eigen::Vector3i step;
  Eigen::Vector3d t_max, t_delta;
  for (int a = 0; a < 3; ++a) {
    if (dir[a] > 0) {
      step[a] = 1;
      t_delta[a] = size / dir[a];
      t_max[a] = t0 + ((cell[a] + 1) - start[a]) * size / dir[a];
    } else if (dir[a] < 0) {
      step[a] = -1;
      t_delta[a] = -size / dir[a];
      t_max[a] = t0 + (start[a] - cell[a]) * size / -dir[a];
    } else {
      step[a] = 0;
      t_delta[a] = t_max[a] = std::numeric_limits<double>::infinity();
    }
  }
  double t = t0;
  while (t < t1) {
    int a = 0;
    if (t_max[1] < t_max[a]) a = 1;
    if (t_max[2] < t_max[a]) a = 2;
    const double t_out = std::min(t_max[a], t1);
    if (!visit(cell, t, t_out)) return;
    t = t_max[a];
    t_max[a] += t_delta[a];
    cell[a] += step[a];
  }
}

// Walks the voxels a ray passes through from origin to the point carve_margin short of
// end, and counts a miss in every occupied voxel last hit by an older scan; a voxel with
// carve_min_rays misses per scan that hit it is erased. Two levels: the ray steps through
// blocks of kBlock³ voxels and walks voxel by voxel only inside blocks that hold any, so
// that the metres of air a ray crosses cost a few steps.
std::size_t VoxelMap::Carve(const Eigen::Vector3d& origin, const Eigen::Vector3d& end,
                            uint32_t scan) {
  const Eigen::Vector3d ray = end - origin;
  const double length = ray.norm();
  if (length <= config_.carve_margin || length > config_.carve_max_range) return 0;
  const Eigen::Vector3d dir = ray / length;
  double t_end = length - config_.carve_margin;
  // A ray to the ground stops where it comes within carve_clearance of its end's height.
  const double drop = origin.z() - end.z();
  if (drop > config_.ground_below_sensor - config_.ground_band) {
    if (drop <= config_.carve_clearance) return 0;
    t_end = std::min(t_end, length * (drop - config_.carve_clearance) / drop);
  }
  std::size_t erased = 0;
  const double block_size = config_.voxel_size * kBlock;
  WalkCells(origin, dir, 0.0, t_end, block_size,
            [&](const Eigen::Vector3i& block, double t_in, double t_out) {
              const Key block_key = Pack(block.x(), block.y(), block.z());
              if (block_key == kInvalidKey || !blocks_.contains(block_key)) return true;
              WalkCells(
                  origin, dir, t_in, t_out, config_.voxel_size,
                  [&](const Eigen::Vector3i& cell, double, double) {
                    // Rounding at the block's faces may step into a neighbour;
                    // its own walk counts that voxel.
                    if ((cell.x() >> kBlockBits) != block.x() ||
                        (cell.y() >> kBlockBits) != block.y() ||
                        (cell.z() >> kBlockBits) != block.z()) {
                      return true;
                    }
                    const Key key = Pack(cell.x(), cell.y(), cell.z());
                    auto it = voxels_.find(key);
                    if (it == voxels_.end() || it->second.last_scan >= scan) return true;
                    Voxel& v = it->second;
                    if (++v.misses >= static_cast<uint32_t>(config_.carve_min_rays) * v.scans) {
                      voxels_.erase(it);
                      ReleaseBlock(key);
                      ++erased;
                    }
                    return true;
                  });
              return true;
            });
  return erased;
}

VoxelMap::Key VoxelMap::BlockOf(Key key) {
  const Eigen::Vector3i cell = CellOf(key);
  return Pack(cell.x() >> kBlockBits, cell.y() >> kBlockBits, cell.z() >> kBlockBits);
}

void VoxelMap::ReleaseBlock(Key voxel_key) {
  auto it = blocks_.find(BlockOf(voxel_key));
  if (it != blocks_.end() && --it->second == 0) blocks_.erase(it);
}

std::size_t VoxelMap::Insert(std::span<const msgs::Point> points, const Eigen::Vector3d& origin,
                             uint32_t scan) {
  std::size_t erased = 0;
  if (config_.carve && !voxels_.empty() && origin.allFinite()) {
    // One ray per carve_ray_spacing cell: the first point that falls into it.
    std::unordered_map<uint64_t, Eigen::Vector3d> rays;
    const double inverse_spacing =
        config_.carve_ray_spacing > 0 ? 1.0 / config_.carve_ray_spacing : inverse_size_;
    rays.reserve(points.size() / 4 + 1);
    for (const auto& p : points) {
      if (!Finite(p)) continue;
      const Eigen::Vector3d q(p.x, p.y, p.z);
      const Key key = Pack(static_cast<int64_t>(std::floor(q.x() * inverse_spacing)),
                           static_cast<int64_t>(std::floor(q.y() * inverse_spacing)),
                           static_cast<int64_t>(std::floor(q.z() * inverse_spacing)));
      if (key != kInvalidKey) rays.try_emplace(key, q);
    }
    // Trace in key order: the result must not depend on the hash table's iteration order.
    std::vector<std::pair<uint64_t, Eigen::Vector3d>> ordered(rays.begin(), rays.end());
    std::sort(ordered.begin(), ordered.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [key, end] : ordered) erased += Carve(origin, end, scan);
  }
  for (const auto& p : points) {
    if (!Finite(p)) continue;
    const Key key = KeyOf(Eigen::Vector3d(p.x, p.y, p.z));
    if (key == kInvalidKey) continue;
    auto [it, inserted] = voxels_.try_emplace(key);
    if (inserted) ++blocks_[BlockOf(key)];
    Voxel& v = it->second;
    if (v.count == 0 || v.last_scan != scan) {
      ++v.scans;
      v.misses = 0;  // seen again: the misses are stale
    }
    v.sum[0] += p.x;
    v.sum[1] += p.y;
    v.sum[2] += p.z;
    v.intensity += p.intensity;
    ++v.count;
    v.last_scan = std::max(v.last_scan, scan);
    if (v.label_count[0] == 0 || v.label[0] == p.label) {
      v.label[0] = p.label;
      ++v.label_count[0];
    } else if (v.label_count[1] == 0 || v.label[1] == p.label) {
      v.label[1] = p.label;
      if (++v.label_count[1] > v.label_count[0]) {
        std::swap(v.label[0], v.label[1]);
        std::swap(v.label_count[0], v.label_count[1]);
      }
    }
    ++points_inserted_;
  }
  voxels_erased_ += erased;
  return erased;
}

msgs::Point VoxelMap::Centroid(const Voxel& v) {
  msgs::Point p;
  const double n = v.count;
  p.x = static_cast<float>(v.sum[0] / n);
  p.y = static_cast<float>(v.sum[1] / n);
  p.z = static_cast<float>(v.sum[2] / n);
  p.intensity = static_cast<float>(v.intensity / n);
  p.label = v.label[0];
  if (v.label_count[1] == v.label_count[0] && v.label[1] < v.label[0]) p.label = v.label[1];
  return p;
}

std::vector<msgs::Point> VoxelMap::Points() const {
  std::vector<std::pair<Key, const Voxel*>> order;
  order.reserve(voxels_.size());
  for (const auto& [key, v] : voxels_) order.emplace_back(key, &v);
  std::sort(order.begin(), order.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<msgs::Point> out;
  out.reserve(order.size());
  for (const auto& [key, v] : order) out.push_back(Centroid(*v));
  return out;
}

std::vector<Tile> SplitIntoTiles(std::span<const msgs::Point> points, double tile_size) {
  if (!(tile_size > 0)) throw std::invalid_argument("tile_size must be > 0");
  std::map<std::pair<int32_t, int32_t>, std::vector<msgs::Point>> tiles;
  for (const auto& p : points) {
    if (!Finite(p)) continue;
    tiles[{static_cast<int32_t>(std::floor(p.x / tile_size)),
           static_cast<int32_t>(std::floor(p.y / tile_size))}]
        .push_back(p);
  }
  std::vector<Tile> out;
  out.reserve(tiles.size());
  for (auto& [key, tile_points] : tiles)
    out.push_back({key.first, key.second, std::move(tile_points)});
  return out;
}

std::vector<msgs::Point> VoxelDownsample(std::span<const msgs::Point> points, double size) {
  VoxelMapConfig config;
  config.voxel_size = size;
  config.carve = false;
  VoxelMap map(config);
  map.Insert(points, Eigen::Vector3d::Zero(), 0);
  return map.Points();
}

}  // namespace navgraph::mapping
