#pragma once

// `navgraph sim SCENARIO --live`: the simulated sensors served at real time over the
// network as the robot's are (docs/simulator.md, "Live"): HDL-32E packets to UDP 2368,
// the wheel and gyro lines to UDP (graphs/robot_sensors.yaml's ports), NMEA to every
// client of a TCP server, so a graph with live drivers runs unchanged against it. A
// planner may drive the robot with $CMD lines (sim/robot/command.hpp) on a UDP port.

#include <atomic>
#include <chrono>
#include <memory>
#include <string>

#include "sim/core/simulator.hpp"

namespace navgraph::sim {

struct LiveOptions {
  std::string lidar_url = "udp://127.0.0.1:2368";
  std::string wheel_url = "udp://127.0.0.1:5601";
  std::string gyro_url = "udp://127.0.0.1:5602";
  std::string gnss_listen = "tcp-listen://127.0.0.1:5017";  // "" = no GNSS
  std::string command_url;  // "udp://0.0.0.0:5610" to accept $CMD lines; "" = none
  double rate = 1.0;        // × real time
};

struct LiveStats {
  uint64_t packets = 0, wheel_lines = 0, gyro_lines = 0, gnss_lines = 0, commands = 0;
  uint64_t gnss_clients = 0;
  double max_lag_s = 0.0;  // worst lateness of a send behind its schedule
};

class LiveServer final : public SimSink {
 public:
  // Opens the sockets. Throws std::runtime_error naming the URL.
  LiveServer(Simulator& simulator, const LiveOptions& options);
  ~LiveServer() override;

  // Runs the simulation at `rate` × real time until it ends or *stop is set.
  void Run(const std::atomic<bool>* stop);
  const LiveStats& stats() const;

  void OnLidar(const LidarPacket& packet, int64_t stamp_ns) override;
  void OnWheel(std::string_view line, int64_t stamp_ns) override;
  void OnGyro(std::string_view line, int64_t stamp_ns) override;
  void OnGnss(std::span<const std::string> lines, int64_t stamp_ns) override;
  void OnTruth(const RobotState& robot, const Eigen::Isometry3d& sensor, int64_t stamp_ns) override;
  void OnActors(std::span<const ActorState> actors, int64_t stamp_ns) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navgraph::sim
