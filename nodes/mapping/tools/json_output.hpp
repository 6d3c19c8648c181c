#pragma once

// What the mapping commands (eval, merge) write the same way: poses as JSON, and JSON
// reports replaced whole.

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "navgraph/base/atomic_file.hpp"

namespace navgraph::cli {

// Heading about z [deg], the yaw of a ground robot's pose.
inline double YawDegrees(const Eigen::Isometry3d& t) {
  return std::atan2(t.linear()(1, 0), t.linear()(0, 0)) * 180.0 / M_PI;
}

inline nlohmann::json PoseJson(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return {{"translation", {t.translation().x(), t.translation().y(), t.translation().z()}},
          {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}},
          {"yaw_deg", YawDegrees(t)}};
}

// Writes the report whole (base::WriteFileAtomically), so a reader never sees half of it.
// Returns false (and leaves no temporary) when it cannot.
inline bool WriteJsonFile(const std::filesystem::path& path, const nlohmann::json& j) {
  return !base::WriteFileAtomically(path, j.dump(2) + '\n');
}

}  // namespace navgraph::cli
