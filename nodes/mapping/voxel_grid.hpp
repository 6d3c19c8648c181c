#pragma once

// Voxel-grid downsampling for registration (docs/mapping-icp.md, "Design choices"): one
// point per occupied voxel, the centroid of the points that fell in it. The centroid
// averages the range noise of the points it replaces (a 0.25 m voxel on a wall holds ~10
// HDL-32E returns), which a "first point" or "nearest to the centre" representative would
// not; the price is that a voxel straddling an edge yields a point slightly off both
// surfaces, which the robust kernel of the ICP tolerates.
//
// Stateless; safe to call from several threads.

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

namespace navgraph::mapping {

struct VoxelDownsampleStats {
  size_t input = 0;         // points given
  size_t non_finite = 0;    // skipped: a NaN or infinite coordinate
  size_t out_of_range = 0;  // skipped: a voxel index beyond ±2^31 (coordinate / voxel size)
  size_t output = 0;        // occupied voxels = points returned
};

// Returns the centroid of every occupied voxel of edge `voxel_size` [m] (voxels are
// aligned with the origin: voxel (i, j, k) spans [i·s, (i+1)·s) on x, and so on). Output
// order is the order in which the voxels were first hit, so the result is deterministic for
// a given input order. voxel_size <= 0 keeps every finite point (converted to double).
// Non-finite points are skipped and counted in `stats` (may be null).
std::vector<Eigen::Vector3d> VoxelDownsample(std::span<const Eigen::Vector3f> points,
                                             double voxel_size,
                                             VoxelDownsampleStats* stats = nullptr);

}  // namespace navgraph::mapping
