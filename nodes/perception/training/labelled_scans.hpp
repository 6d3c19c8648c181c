#pragma once

// Labelled LIDAR revolutions read back from a simulated log (`navgraph sim`, see
// docs/simulator.md): the HDL-32E packets through the real decoder, each revolution
// paired with its per-point ground truth (/ground_truth/labels: class and instance of
// every point, in the decoder's order) and the sensor's true pose. This is what the
// perception scores (docs/perception.md) and `navgraph train-svm` read: the same
// points the graphs see, with the answer attached.

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::perception {

struct LabelledScanConfig {
  std::string packets_topic = "/lidar/packets";
  std::string labels_topic = "/ground_truth/labels";
  std::string pose_topic = "/ground_truth/pose";  // the robot's base in the world
  std::string odometry_topic = "/odom/odom";
  std::string imu_topic = "/gyro/imu";
  // Motion-compensate each revolution to its first firing from the logged wheel speeds
  // and gyro, as graphs/perception.yaml's localization.deskew does.
  bool deskew = true;
  double track_width = 0.5;  // [m], of the simulated robot
  // The sensor in the robot's base frame (the simulator's lidar.mount and mount_yaw).
  Eigen::Vector3d mount = Eigen::Vector3d(0.3, 0.0, 1.5);
  double mount_yaw = 0.0;  // [rad]
  // Revolutions to skip from the start [count]; then every `every`-th one is delivered.
  int skip = 0;
  int every = 1;
  int max_scans = -1;  // stop after this many (-1 = all)
};

struct LabelledScan {
  msgs::PointCloud cloud;           // sensor frame at the first firing (deskewed if asked)
  std::vector<uint16_t> labels;     // PointLabel per point
  std::vector<uint32_t> instances;  // object id per point (0 = none)
  Eigen::Isometry3d sensor_to_world = Eigen::Isometry3d::Identity();
  bool has_pose = false;  // false when the log has no pose around the stamp
  uint64_t index = 0;     // revolution number in the log
};

struct LabelledScanStats {
  uint64_t revolutions = 0;  // whole revolutions decoded
  uint64_t delivered = 0;
  uint64_t unlabelled = 0;  // revolutions without labels of the same stamp and size
};

// The ground truth of one cluster: its majority class and object.
struct ClusterTruth {
  uint16_t label = 0;     // PointLabel held by most of its points
  float purity = 0.f;     // share of its points with that label
  uint32_t instance = 0;  // object holding most of its points (0 = none)
  float instance_share = 0.f;
  uint32_t points = 0;
  uint32_t pedestrian_points = 0;
};

// `cluster` holds indices into `index_map`, which maps them to the scan's points (e.g.
// the ground removal's obstacle_indices); an empty map means they index the scan.
ClusterTruth TruthOf(const LabelledScan& scan, std::span<const uint32_t> index_map,
                     std::span<const uint32_t> cluster);

// Calls `fn` for each labelled revolution in time order until it returns false.
// Throws std::runtime_error naming the file when it is not a log with both topics.
LabelledScanStats ReadLabelledScans(const std::filesystem::path& log,
                                    const LabelledScanConfig& config,
                                    const std::function<bool(LabelledScan&)>& fn);

}  // namespace navgraph::perception
