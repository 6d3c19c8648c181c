#pragma once

// The simulated Velodyne HDL-32E (docs/simulator.md, "HDL-32E"): the real sensor's
// laser table, firing order and timing (User's Manual App. E: 32 lasers 1.152 µs apart
// in a 46.08 µs cycle, 12 cycles per packet, 1808 packets/s at 10 Hz), each laser
// ray-cast at its firing time from the sensor pose at that time (the robot moves during
// a revolution), with a range noise, range limits, an echo-strength model for
// drop-outs on dark or grazing surfaces and an intensity from the material and the
// incidence angle. The output is the real 1206-byte packet (velodyne/hdl32e_encoder.hpp)
// and the ground truth of every slot (class, instance).

#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/core/raycast.hpp"
#include "velodyne/calibration.hpp"
#include "velodyne/hdl32e.hpp"

namespace navgraph::sim {

struct LidarConfig {
  std::string calibration;    // db.xml / ROS YAML; "" = the built-in nominal table
  double rotation_hz = 10.0;  // 5–20 Hz
  double min_range = 0.4;     // [m] nearer hits give no echo
  double max_range = 100.0;   // [m] the rated range
  double range_noise = 0.02;  // σ [m] (the manual: < 2 cm accuracy)
  // Echo strength s = ρ·cos θ / r² (Lambertian target, ρ the albedo plus
  // retro-reflection); a return is detected with probability 1 / (1 + (s50 / s)^(1/k)):
  // half the time at s = s50, steeper for smaller k.
  double detection_s50 = 1.0e-6;
  double detection_softness = 0.5;
  double max_incidence_deg = 87.0;  // beyond: no echo
  double intensity_noise = 2.0;     // σ [counts]
  double intensity_gain = 200.0;    // counts for an albedo of 1 at normal incidence
  // The sensor on the robot: position [m] and yaw [rad] in the robot frame (x forward,
  // z up from the ground under the robot's reference point).
  Eigen::Vector3d mount = Eigen::Vector3d(0.3, 0.0, 1.5);
  double mount_yaw = 0.0;
  uint64_t seed = 1;
};

std::string Validate(const LidarConfig& config);

inline constexpr int kSlotsPerPacket = velodyne::kBlocksPerPacket * velodyne::kHdl32eLasers;

struct LidarPacket {
  std::array<uint8_t, velodyne::kPacketBytes> data{};
  double first_firing = 0.0;  // [s] of simulation time
  double last_firing = 0.0;   // [s]: the packet's timestamp
  // Ground truth per slot (block × 32 + laser): 0 where no echo.
  std::array<uint16_t, kSlotsPerPacket> label{};
  std::array<uint32_t, kSlotsPerPacket> instance{};
  int returns = 0;
};

class Hdl32eSim {
 public:
  // sensor_pose(t): the sensor frame (x forward, y left, z up at the beam origin) in the
  // world at simulation time t [s]. `epoch_ns`: UTC of t = 0, for the µs-past-the-hour
  // stamps. Throws std::invalid_argument on an invalid config, std::runtime_error if
  // the calibration cannot be read.
  Hdl32eSim(const LidarConfig& config, int64_t epoch_ns);

  // The first firing of the next packet [s].
  double next_time() const;
  // Simulates the next packet.
  void Next(const RayCaster& world, const std::function<Eigen::Isometry3d(double)>& sensor_pose,
            LidarPacket* out);

  const velodyne::Calibration& calibration() const { return calibration_; }
  const LidarConfig& config() const { return config_; }
  uint64_t packets() const { return packet_index_; }

 private:
  struct Laser {
    double cos_vert, sin_vert, vert_offset, horiz_offset, distance_correction, rotation_rad;
    double cos_rotation, sin_rotation;
  };
  LidarConfig config_;
  velodyne::Calibration calibration_;
  std::array<Laser, velodyne::kHdl32eLasers> lasers_{};
  int64_t epoch_ns_;
  uint64_t packet_index_ = 0;
  std::vector<double> cos_azimuth_, sin_azimuth_;  // of the 36000 encoder steps
};

}  // namespace navgraph::sim
