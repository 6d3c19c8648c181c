#pragma once

// A mapping run's keyframes on disk, so that the map can be rebuilt and merged with other
// runs later (paper Sec. 2.3, 6.2; `navgraph merge`, docs/mapping-merge.md):
//
//   <dir>/index.txt       one line per record, '#' starts a comment
//     navgraph_keyframes 1
//     MOUNT tx ty tz qx qy qz qw            the sensor in the robot's base frame
//     KEYFRAME id stamp_ns tx ty tz qx qy qz qw file
//                                           the sensor's pose in the run's map frame
//                                           (as optimised when written) and its cloud
//   <dir>/<file>          the keyframe's static cloud in the sensor frame, binary PCD
//
// Stateless; safe to call from several threads on different directories.

#include <Eigen/Geometry>
#include <filesystem>
#include <span>
#include <vector>

#include "mapping/map_builder.hpp"

namespace navgraph::mapping {

struct KeyframeSet {
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();  // sensor in the base frame
  std::vector<MapBuilder::Keyframe> keyframes;              // ids increasing
};

// Writes index.txt (atomically, last) and one PCD per keyframe into dir (created if
// missing; keyframe files of an earlier write that are not rewritten are removed). The
// keyframes' clouds must be in memory (std::invalid_argument for a spilled one).
// Throws std::runtime_error naming the file on an I/O failure.
void WriteKeyframes(const std::filesystem::path& dir, const Eigen::Isometry3d& mount,
                    std::span<const MapBuilder::Keyframe> keyframes);
// The same for a map builder's keyframes, spilled ones included (read back, or left where
// they are when dir is the builder's spill_dir).
void WriteKeyframes(const std::filesystem::path& dir, const Eigen::Isometry3d& mount,
                    MapBuilder& builder);

// Reads what WriteKeyframes wrote. Throws std::runtime_error naming "<index>:<line>" and
// the token for a malformed index (unknown record, bad number, non-finite pose, repeated
// or decreasing id, a missing file) and the PCD file for an unreadable cloud.
KeyframeSet ReadKeyframes(const std::filesystem::path& dir);

}  // namespace navgraph::mapping
