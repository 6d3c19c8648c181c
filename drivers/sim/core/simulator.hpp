#pragma once

// The simulator loop (docs/simulator.md): a scenario's world, crowd, robot and sensors
// advanced together in simulation time, every output handed to a SimSink in time order
// — a log writer (`navgraph sim --out`), a live server (`--live`) or the drivers.sim
// node. Time t [s] counts from the scenario's start; stamps are UTC nanoseconds
// (start_time_ns + t).

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "digital_map/digital_map.hpp"
#include "digital_map/local_frame.hpp"
#include "digital_map/map_errors.hpp"
#include "sim/core/lidar.hpp"
#include "sim/crowd/crowd.hpp"
#include "sim/mesh/mesh_builder.hpp"
#include "sim/osm/osm_world.hpp"
#include "sim/robot/robot.hpp"
#include "sim/robot/sensors.hpp"
#include "sim/world/procedural_city.hpp"
#include "sim/world/props.hpp"
#include "sim/world/route.hpp"
#include "sim/world/world.hpp"

namespace navgraph::sim {

struct WorldSpec {
  enum class Source { kProcedural, kOsm };
  Source source = Source::kProcedural;
  CityConfig city;
  OsmConfig osm;
  bool props = true;
  PropConfig prop_config;
  MeshConfig mesh;
  // The digital map the robot downloads (digital_map.osm): the world's buildings and
  // streets through this error model; the buildings it marks gone leave the world.
  digital_map::MapErrorConfig map_errors = digital_map::ExactMap();
};

struct RouteSpec {
  enum class Kind {
    kAuto,       // the procedural city's default loop (DefaultCityRoute)
    kWaypoints,  // along the streets through these points (StreetRoute)
    kPath,       // exactly these points
  };
  Kind kind = Kind::kAuto;
  double length = 1500.0;  // [m], kAuto
  std::vector<Eigen::Vector2d> points;
  RouteOptions options;
};

struct Scenario {
  std::string name = "scenario";
  std::string description;
  std::string file;              // where it was read from, for messages
  int64_t start_time_ns = 0;     // UTC of t = 0
  double duration = 0.0;         // [s]; 0 = until the robot stops at the route's end
  double max_duration = 3600.0;  // [s] hard limit
  WorldSpec world;
  RouteSpec route;
  RobotLimits limits;
  FollowerConfig follower;
  double physics_step = 0.005;  // [s] of the robot model
  CrowdConfig crowd;
  bool crowd_enabled = true;
  double dynamic_refresh = 0.005;  // [s] between updates of the moving geometry
  double dynamic_range = 80.0;     // [m] actors farther from the sensor are not cast
  LidarConfig lidar;
  WheelEncoderConfig wheels;
  double wheel_rate_hz = 50.0;
  GyroConfig gyro;
  double gyro_rate_hz = 100.0;
  GnssConfig gnss;
  double gnss_antenna_height = 1.9;  // [m] above the ground
  double ground_altitude = 40.0;     // [m] of the local ground above the ellipsoid
  SkyConfig sky;
  // The per-point labels are cut and gated as a velodyne.decoder with these settings
  // would: they must match the graph's decoder for the clouds to pair point for point.
  velodyne::DecoderConfig truth_decoder;
  velodyne::AssemblerConfig truth_assembler;
  double truth_rate_hz = 100.0;  // robot poses
  double actors_rate_hz = 10.0;  // pedestrians' and cars' states
};

// "" or one message per violated constraint, naming the key.
std::string Validate(const Scenario& scenario);

// The world's buildings and streets as a digital map in its own frame, exact.
digital_map::DigitalMap DigitalMapOf(const WorldDescription& world);

// Everything the simulation sends, in time order. Stamps: UTC [ns].
class SimSink {
 public:
  virtual ~SimSink() = default;
  virtual void OnLidar(const LidarPacket& packet, int64_t stamp_ns) = 0;
  virtual void OnWheel(std::string_view line, int64_t stamp_ns) = 0;
  virtual void OnGyro(std::string_view line, int64_t stamp_ns) = 0;
  virtual void OnGnss(std::span<const std::string> lines, int64_t stamp_ns) = 0;
  // The robot's true state and the sensor's true pose in the world.
  virtual void OnTruth(const RobotState& robot, const Eigen::Isometry3d& sensor,
                       int64_t stamp_ns) = 0;
  virtual void OnActors(std::span<const ActorState> actors, int64_t stamp_ns) = 0;
};

struct SimStats {
  uint64_t packets = 0;
  uint64_t returns = 0;
  uint64_t wheel_samples = 0, gyro_samples = 0, gnss_fixes = 0;
  double distance = 0.0;       // [m] driven
  size_t triangles = 0;        // static mesh
  double setup_seconds = 0.0;  // wall time to build the world
};

class Simulator {
 public:
  // Builds the world (description, mesh, BVH), the route, the crowd and the sensors.
  // Throws std::invalid_argument / std::runtime_error naming the scenario file and key.
  explicit Simulator(Scenario scenario);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  const Scenario& scenario() const;
  const WorldDescription& world() const;
  const WorldMesh& mesh() const;
  const std::vector<Eigen::Vector2d>& route() const;
  const digital_map::LocalFrame& frame() const;
  // What a robot would download of this world (WorldSpec::map_errors applied), and which
  // of the world's buildings it leaves out (missing) and shows though they are gone.
  const digital_map::MapWithErrors& downloaded_map() const;
  const Hdl32eSim& lidar() const;

  // Simulates until simulation time t [s] or the end, whichever first; false once ended.
  bool RunUntil(double t, SimSink& sink);
  // Simulates to the end.
  void Run(SimSink& sink);
  double time() const;  // [s] simulated so far
  bool ended() const;
  const RobotState& robot() const;
  const SimStats& stats() const;

  // A planner's command: replaces the route follower from now until `hold` seconds
  // without a new one pass (then the robot brakes to a stop).
  void SetCommand(const Command& command, double hold = 0.5);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navgraph::sim
