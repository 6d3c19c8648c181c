#pragma once

// The simulation as the engine's messages: what the graphs' source nodes would emit for
// the same sensors — RawPacket per HDL-32E packet, WheelOdometry, Imu and GnssFix
// decoded from the sensor lines by the real drivers (drivers/odometry, drivers/nmea) —
// and the ground truth: PoseStamped (the robot's base in the local "map" frame),
// PointLabels per revolution (every decoded point's class and instance, in the
// decoder's order), Detections (pedestrians and cars). Shared by the log writer and the
// drivers.sim node.

#include <functional>
#include <memory>

#include "navgraph/msgs/messages.hpp"
#include "sim/core/simulator.hpp"

namespace navgraph::sim {

struct MessageOutputs {
  std::function<void(std::shared_ptr<msgs::RawPacket>)> packet;
  std::function<void(std::shared_ptr<msgs::WheelOdometry>)> odometry;
  std::function<void(std::shared_ptr<msgs::Imu>)> imu;
  std::function<void(std::shared_ptr<msgs::GnssFix>)> fix;
  std::function<void(std::shared_ptr<msgs::PoseStamped>)> pose;
  std::function<void(std::shared_ptr<msgs::PointLabels>)> labels;
  std::function<void(std::shared_ptr<msgs::Detections>)> actors;
};

// The HDL-32E's address and port in the messages and captures (the Velodyne defaults).
inline constexpr uint32_t kSimLidarAddress = 0xC0A801C9;  // 192.168.1.201
inline constexpr uint16_t kSimLidarPort = 2368;

class MessageSink : public SimSink {
 public:
  // Null outputs are skipped (and their messages not made).
  MessageSink(const Simulator& simulator, MessageOutputs outputs);
  ~MessageSink() override;

  void OnLidar(const LidarPacket& packet, int64_t stamp_ns) override;
  void OnWheel(std::string_view line, int64_t stamp_ns) override;
  void OnGyro(std::string_view line, int64_t stamp_ns) override;
  void OnGnss(std::span<const std::string> lines, int64_t stamp_ns) override;
  void OnTruth(const RobotState& robot, const Eigen::Isometry3d& sensor, int64_t stamp_ns) override;
  void OnActors(std::span<const ActorState> actors, int64_t stamp_ns) override;
  // End of the simulation: the GNSS epoch and the revolution still held.
  void Flush();

  struct Counts {
    uint64_t packets = 0, revolutions = 0, labelled_points = 0, odometry = 0, imu = 0, fixes = 0,
             poses = 0, actor_frames = 0, decode_issues = 0;
  };
  const Counts& counts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navgraph::sim
