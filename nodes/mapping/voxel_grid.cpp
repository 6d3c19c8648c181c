#include "mapping/voxel_grid.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <unordered_map>

namespace navgraph::mapping {
namespace {

struct VoxelKey {
  int32_t x, y, z;
  bool operator==(const VoxelKey&) const = default;
};

struct VoxelKeyHash {
  size_t operator()(const VoxelKey& k) const {
    // The spatial hash of Teschner et al. 2003 (large primes, xor): cheap and spreads the
    // neighbouring keys of a scan well over the buckets.
    return static_cast<size_t>(static_cast<uint32_t>(k.x) * 73856093u ^
                               static_cast<uint32_t>(k.y) * 19349663u ^
                               static_cast<uint32_t>(k.z) * 83492791u);
  }
};

struct Accumulator {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
};

}  // namespace

std::vector<Eigen::Vector3d> VoxelDownsample(std::span<const Eigen::Vector3f> points,
                                             double voxel_size, VoxelDownsampleStats* stats) {
  VoxelDownsampleStats local;
  local.input = points.size();
  std::vector<Eigen::Vector3d> out;
  if (!(voxel_size > 0.0)) {
    out.reserve(points.size());
    for (const Eigen::Vector3f& p : points) {
      if (!p.allFinite()) {
        ++local.non_finite;
        continue;
      }
      out.push_back(p.cast<double>());
    }
  } else {
    const double inv = 1.0 / voxel_size;
    constexpr double kLimit = static_cast<double>(std::numeric_limits<int32_t>::max());
    // Index of each voxel's accumulator in first-hit order; the accumulators sit in a
    // vector so that the output order does not depend on the hash map's bucket order.
    std::unordered_map<VoxelKey, uint32_t, VoxelKeyHash> index;
    index.reserve(points.size() / 4 + 16);
    std::vector<Accumulator> voxels;
    voxels.reserve(points.size() / 4 + 16);
    for (const Eigen::Vector3f& p : points) {
      if (!p.allFinite()) {
        ++local.non_finite;
        continue;
      }
      const Eigen::Vector3d q = p.cast<double>();
      const Eigen::Vector3d c = (q * inv).array().floor();
      if ((c.array().abs() >= kLimit).any()) {
        ++local.out_of_range;
        continue;
      }
      const VoxelKey key{static_cast<int32_t>(c.x()), static_cast<int32_t>(c.y()),
                         static_cast<int32_t>(c.z())};
      const auto [it, inserted] = index.try_emplace(key, static_cast<uint32_t>(voxels.size()));
      if (inserted) voxels.emplace_back();
      Accumulator& a = voxels[it->second];
      a.sum += q;
      ++a.count;
    }
    out.reserve(voxels.size());
    for (const Accumulator& a : voxels) out.push_back(a.sum / a.count);
  }
  local.output = out.size();
  if (stats != nullptr) *stats = local;
  return out;
}

}  // namespace navgraph::mapping
