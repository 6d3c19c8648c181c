#pragma once

// Reading a mapping run's map for scoring (docs/mapping-eval.md): one PCD or PLY file, or
// a directory of tiles (every *.pcd and *.ply in it, in name order, not recursive). PCD
// goes through io::ReadPcd; PLY through PCL's reader, which stays in map_cloud.cpp.
//
// Thread-compatible: the function keeps no state.

#include <Eigen/Core>
#include <filesystem>
#include <vector>

namespace navgraph::mapping {

struct MapCloud {
  std::vector<Eigen::Vector3f> points;       // [m] in the map frame
  std::vector<float> intensity;              // one per point (0 where the file has none)
  std::vector<std::filesystem::path> files;  // read, in order
  size_t non_finite = 0;                     // points dropped for a NaN/inf coordinate
};

// Throws std::runtime_error naming the path for a missing path, an unreadable or
// malformed file, an extension other than .pcd/.ply, or a directory without such files.
// An empty cloud is returned empty (the caller decides).
MapCloud ReadMapCloud(const std::filesystem::path& file_or_directory);

}  // namespace navgraph::mapping
