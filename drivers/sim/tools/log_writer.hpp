#pragma once

// `navgraph sim SCENARIO --out DIR`: the simulation written as a robot's log would be,
// plus its ground truth (docs/simulator.md, "Outputs"):
//
//   DIR/sensors.mcap   the sensors as the graphs' source nodes emit them — lidar.packets
//                      (RawPacket), odom.odom (WheelOdometry), gyro.imu (Imu), gnss.fix
//                      (GnssFix) — so `navgraph run GRAPH --replay DIR/sensors.mcap`
//                      replays them into graphs/robot_sensors.yaml, hdl32e_live.yaml, ...;
//                      and the ground truth: ground_truth.pose (PoseStamped, the robot's
//                      base in the local frame), ground_truth.labels (PointLabels: every
//                      decoded point's class and instance, in the decoder's order),
//                      ground_truth.actors (Detections: pedestrians and cars).
//   DIR/lidar.pcap     the HDL-32E packets as a capture (Ethernet/IPv4/UDP 2368).
//   DIR/ground_truth/  trajectory.tum (base), lidar.tum (sensor), actors.csv (tracks),
//                      world.json (georeference, buildings, roads and kerbs, areas,
//                      crossings, props: for map scoring).
//   DIR/world.png      top-down picture: world, route, the robot's path, the tracks.
//   DIR/summary.json   scenario, georeference, counts, timings.
// The sensor lines go through the real drivers' decoders (drivers/odometry, drivers/nmea)
// on their way into the log, so a replay sees what a live run would.

#include <filesystem>
#include <memory>
#include <string>

#include "sim/core/messages.hpp"
#include "sim/core/simulator.hpp"

namespace navgraph::sim {

struct LogWriterOptions {
  std::filesystem::path directory;
  bool pcap = true;
  bool png = true;
  std::string compression = "zstd";  // of the MCAP chunks: zstd, lz4, none
};

class LogWriter final : public SimSink {
 public:
  // Creates the directory. Throws std::runtime_error naming the path on I/O errors.
  LogWriter(const Simulator& simulator, LogWriterOptions options);
  ~LogWriter() override;

  void OnLidar(const LidarPacket& packet, int64_t stamp_ns) override;
  void OnWheel(std::string_view line, int64_t stamp_ns) override;
  void OnGyro(std::string_view line, int64_t stamp_ns) override;
  void OnGnss(std::span<const std::string> lines, int64_t stamp_ns) override;
  void OnTruth(const RobotState& robot, const Eigen::Isometry3d& sensor, int64_t stamp_ns) override;
  void OnActors(std::span<const ActorState> actors, int64_t stamp_ns) override;

  // Flushes and closes every file, writes world.png and summary.json. `wall_seconds`:
  // the run's duration, for the real-time factor. Idempotent.
  void Finish(double wall_seconds);

  const MessageSink::Counts& counts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navgraph::sim
