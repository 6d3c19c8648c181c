#pragma once

// What the mapping commands (eval, merge) write the same way: poses as JSON, and JSON
// reports replaced whole.

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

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

// Writes "<path>.tmp" and renames it over path, so a reader never sees half a report.
// Returns false (and leaves no temporary) when it cannot.
inline bool WriteJsonFile(const std::filesystem::path& path, const nlohmann::json& j) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  std::ofstream out(tmp);
  out << j.dump(2) << '\n';
  out.close();
  std::error_code ec;
  if (!out || (std::filesystem::rename(tmp, path, ec), ec)) {
    std::filesystem::remove(tmp, ec);
    return false;
  }
  return true;
}

}  // namespace navgraph::cli
