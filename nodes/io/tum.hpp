#pragma once

// TUM RGB-D trajectory files (the format of evo and of the TUM benchmark tools): one pose a
// line, `timestamp tx ty tz qx qy qz qw`, the timestamp in seconds, the position in metres,
// the orientation a unit quaternion (Hamilton, x y z w), the pose mapping the body into
// the world (p_world = R p_body + t). Lines starting with '#' and blank lines are comments.
//
// The simulator's ground truth (drivers/sim, ground_truth/trajectory.tum and lidar.tum), the
// mapping's optimised trajectory and `navgraph eval` (docs/mapping-eval.md) all go through
// these functions. Stamps are kept as integer nanoseconds: a double of seconds since the
// epoch resolves only ~0.2 µs, and a file written and read back must give the same stamps.
//
// Thread-compatible: the functions keep no state.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace navgraph::io {

// One pose of a trajectory.
struct TrajectoryPoint {
  int64_t stamp_ns = 0;                                             // [ns], any epoch
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // [m] in the world frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body to world, unit

  double seconds() const { return static_cast<double>(stamp_ns) * 1e-9; }
  Eigen::Isometry3d pose() const;
  static TrajectoryPoint FromPose(int64_t stamp_ns, const Eigen::Isometry3d& pose);
};

// One line "sec.nnnnnnnnn x y z qx qy qz qw\n": nine decimals of the stamp (exact ns),
// micrometres of the position, nine decimals of the quaternion. The simulator writes its
// ground truth with it.
std::string FormatTumLine(int64_t stamp_ns, const Eigen::Vector3d& position,
                          const Eigen::Quaterniond& orientation);

// Parses a TUM file's text. Throws std::runtime_error "<source>:<line>: <problem>" for a
// line without exactly 8 numbers, a non-finite value, a stamp out of int64 ns range, a
// quaternion of norm < 1e-6 (others are normalised, as evo does) and a stamp not greater
// than the line before's (association needs them sorted and unique).
std::vector<TrajectoryPoint> ParseTum(std::string_view text, const std::string& source);

// Reads a file with ParseTum; a missing or unreadable file throws "<path>: cannot read".
// An empty trajectory (only comments) is returned empty; callers decide whether that is
// an error.
std::vector<TrajectoryPoint> ReadTum(const std::filesystem::path& path);

// Writes the poses (FormatTumLine each), after `comment` as '#' lines if not empty. Written
// to "<path>.tmp" and renamed over path, so a crash never leaves a partial file. Throws
// std::runtime_error naming the file when it cannot write.
void WriteTum(const std::filesystem::path& path, std::span<const TrajectoryPoint> poses,
              const std::string& comment = "");

}  // namespace navgraph::io
