#include "sim/core/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <sstream>
#include <stdexcept>

#include "digital_map/local_frame.hpp"
#include "navgraph/base/angle.hpp"
#include "sim/core/raycast.hpp"

namespace navgraph::sim {
namespace {

RobotState Interpolate(const RobotState& a, const RobotState& b, double t) {
  if (b.t <= a.t) return b;
  const double s = std::clamp((t - a.t) / (b.t - a.t), 0.0, 1.0);
  RobotState r = a;
  r.t = t;
  r.x = a.x + s * (b.x - a.x);
  r.y = a.y + s * (b.y - a.y);
  r.theta = base::WrapAngle(a.theta + s * base::WrapAngle(b.theta - a.theta));
  r.curvature = a.curvature + s * (b.curvature - a.curvature);
  r.speed = a.speed + s * (b.speed - a.speed);
  r.distance = a.distance + s * (b.distance - a.distance);
  return r;
}

WorldDescription MakeWorld(const WorldSpec& spec) {
  WorldDescription world = spec.source == WorldSpec::Source::kProcedural ? GenerateCity(spec.city)
                                                                         : LoadOsmWorld(spec.osm);
  if (spec.props) PlaceProps(world, spec.prop_config);
  return world;
}

std::vector<Eigen::Vector2d> MakeRoute(const Scenario& s, const WorldDescription& world) {
  switch (s.route.kind) {
    case RouteSpec::Kind::kAuto:
      if (s.world.source != WorldSpec::Source::kProcedural)
        throw std::invalid_argument(
            "route: 'auto' is the procedural city's loop; give the OSM world waypoints");
      return DefaultCityRoute(world, s.route.length);
    case RouteSpec::Kind::kWaypoints:
      return StreetRoute(world, s.route.points, s.route.options);
    case RouteSpec::Kind::kPath:
      return s.route.points;
  }
  return {};
}

int64_t Stamp(const Scenario& s, double t) {
  return s.start_time_ns + static_cast<int64_t>(std::llround(t * 1e9));
}

}  // namespace

namespace {

const char* HighwayOf(RoadKind kind) {
  switch (kind) {
    case RoadKind::kPrimary:
      return "primary";
    case RoadKind::kSecondary:
      return "secondary";
    case RoadKind::kTertiary:
      return "tertiary";
    case RoadKind::kResidential:
      return "residential";
    case RoadKind::kService:
      return "service";
    case RoadKind::kPedestrian:
      return "pedestrian";
  }
  return "road";
}

}  // namespace

digital_map::DigitalMap DigitalMapOf(const WorldDescription& world) {
  digital_map::DigitalMap map;
  map.source = world.name;
  map.origin = {world.georeference.latitude, world.georeference.longitude};
  map.projection = world.georeference.projection;
  for (const Building& b : world.buildings) {
    digital_map::MapBuilding out;
    out.osm_id = b.source_id != 0 ? static_cast<int64_t>(b.source_id) : b.id;
    out.outer = b.footprint.outer;
    out.holes = b.footprint.holes;
    map.buildings.push_back(std::move(out));
  }
  for (const Road& r : world.roads) {
    digital_map::MapStreet s;
    s.osm_id = r.source_id != 0 ? static_cast<int64_t>(r.source_id) : r.id;
    s.highway = HighwayOf(r.kind);
    s.oneway = r.oneway;
    s.centerline = r.centerline;
    map.streets.push_back(std::move(s));
  }
  map.min = world.min;
  map.max = world.max;
  return map;
}

std::string Validate(const Scenario& s) {
  std::ostringstream e;
  auto add = [&e](const std::string& section, const std::string& message) {
    if (message.empty()) return;
    std::istringstream lines(message);
    for (std::string line; std::getline(lines, line);) e << section << "." << line << "\n";
  };
  if (!(s.duration >= 0.0)) e << "duration: " << s.duration << " must be ≥ 0\n";
  if (!(s.max_duration > 0.0)) e << "max_duration: " << s.max_duration << " must be > 0\n";
  if (!(s.physics_step > 0.0 && s.physics_step <= 0.05))
    e << "robot.physics_step: " << s.physics_step << " must be in (0, 0.05] s\n";
  if (!(s.dynamic_refresh > 0.0 && s.dynamic_refresh <= 0.1))
    e << "crowd.refresh: " << s.dynamic_refresh << " must be in (0, 0.1] s\n";
  if (!(s.dynamic_range > 0.0)) e << "crowd.range: must be > 0\n";
  for (auto [key, rate] :
       {std::pair{"wheels.rate_hz", s.wheel_rate_hz}, std::pair{"gyro.rate_hz", s.gyro_rate_hz},
        std::pair{"gnss.rate_hz", s.gnss.rate_hz},
        std::pair{"ground_truth.pose_rate_hz", s.truth_rate_hz},
        std::pair{"ground_truth.actors_rate_hz", s.actors_rate_hz}})
    if (!(rate > 0.0 && rate <= 1000.0)) e << key << ": " << rate << " must be in (0, 1000] Hz\n";
  if (s.route.kind != RouteSpec::Kind::kAuto && s.route.points.size() < 2)
    e << "route: needs at least 2 points\n";
  add("robot.limits", Validate(s.limits));
  add("crowd", Validate(s.crowd));
  add("lidar", Validate(s.lidar));
  add("wheels", Validate(s.wheels));
  add("gyro", Validate(s.gyro));
  add("gnss", Validate(s.gnss));
  add("world.mesh", Validate(s.world.mesh));
  add("ground_truth", velodyne::Validate(s.truth_decoder));
  add("ground_truth", velodyne::Validate(s.truth_assembler));
  if (s.world.source == WorldSpec::Source::kProcedural)
    add("world.procedural", Validate(s.world.city));
  else
    add("world.osm", Validate(s.world.osm));
  if (s.world.props) add("world.props", Validate(s.world.prop_config));
  add("world.digital_map", digital_map::Validate(s.world.map_errors));
  std::string out = e.str();
  if (!out.empty()) out.pop_back();
  return out;
}

struct Simulator::Impl {
  Scenario sc;
  WorldDescription world;
  WorldMesh mesh;
  std::unique_ptr<RayCaster> caster;
  std::vector<Eigen::Vector2d> route;
  std::unique_ptr<digital_map::LocalFrame> frame;
  digital_map::MapWithErrors downloaded;
  std::unique_ptr<Crowd> crowd;
  std::unique_ptr<KinematicRobot> robot;
  std::unique_ptr<RouteFollower> follower;
  std::unique_ptr<Hdl32eSim> lidar;
  std::unique_ptr<WheelEncoderSim> wheels;
  std::unique_ptr<GyroSim> gyro;
  std::unique_ptr<GnssSim> gnss;
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();

  std::deque<RobotState> history;  // physics states, oldest first
  RobotState last_wheel_state;
  double next_wheel = 0, next_gyro = 0, next_gnss = 0, next_truth = 0, next_actors = 0;
  double next_refresh = 0;
  double end_time = 0;  // once known (route finished), else the hard limit
  bool ended = false;
  double now = 0;
  std::optional<Command> command;
  double command_until = 0;
  std::vector<BodyPart> parts, near_parts;
  std::vector<ActorState> actors;
  LidarPacket packet;
  SimStats stats;

  const RobotState& Latest() const { return history.back(); }

  void StepPhysics() {
    const RobotState& s = robot->state();
    Command c;
    if (command && s.t < command_until) {
      c = *command;
    } else {
      command.reset();
      c = follower->Next(s);
    }
    robot->Step(sc.physics_step, c);
    history.push_back(robot->state());
    if (sc.duration == 0.0 && follower->finished() && !command &&
        std::abs(robot->state().speed) < 1e-9 && end_time > robot->state().t + 1.0)
      end_time = robot->state().t + 1.0;  // a second at rest after the end of the route
  }

  void EnsurePhysics(double t) {
    while (Latest().t < t) StepPhysics();
    // Keep what the next packet (≥ lidar.next_time()) and the slower streams may ask for.
    const double keep =
        std::min({lidar->next_time(), next_wheel, next_gyro, next_gnss, next_truth, next_actors}) -
        0.05;
    while (history.size() > 2 && history[1].t < keep) history.pop_front();
  }

  RobotState StateAt(double t) const {
    if (t <= history.front().t) return history.front();
    auto it = std::lower_bound(history.begin(), history.end(), t,
                               [](const RobotState& s, double v) { return s.t < v; });
    if (it == history.end()) return history.back();
    if (it == history.begin()) return *it;
    return Interpolate(*(it - 1), *it, t);
  }

  Eigen::Isometry3d SensorPose(double t) const {
    const RobotState s = StateAt(t);
    Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
    base.translation() = Eigen::Vector3d(s.x, s.y, 0.0);
    base.linear() = Eigen::AngleAxisd(s.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return base * mount;
  }

  void RefreshDynamic(double t) {
    if (!crowd) return;
    // An actors event may have moved the crowd a little past this packet's first firing.
    crowd->AdvanceTo(std::max(t, crowd->time()));
    parts.clear();
    crowd->Parts(parts);
    const Eigen::Vector3f sensor = SensorPose(t).translation().cast<float>();
    const float range2 = static_cast<float>(sc.dynamic_range * sc.dynamic_range);
    near_parts.clear();
    for (const BodyPart& p : parts)
      if ((p.transform.col(3) - sensor).head<2>().squaredNorm() < range2) near_parts.push_back(p);
    caster->SetDynamic(near_parts);
  }
};

Simulator::Simulator(Scenario scenario) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  const auto started = std::chrono::steady_clock::now();
  const std::string where = scenario.file.empty() ? scenario.name : scenario.file;
  if (const std::string e = Validate(scenario); !e.empty())
    throw std::invalid_argument(where + ": " + e);
  m.sc = std::move(scenario);
  try {
    m.world = MakeWorld(m.sc.world);
    m.route = MakeRoute(m.sc, m.world);
  } catch (const std::exception& e) {
    throw std::runtime_error(where + ": " + e.what());
  }
  if (m.route.size() < 2) throw std::runtime_error(where + ": route: fewer than 2 points");
  m.frame = std::make_unique<digital_map::LocalFrame>(m.world.georeference.latitude,
                                                      m.world.georeference.longitude);
  // The map the robot downloads; what it shows though gone leaves the world.
  m.downloaded = digital_map::ApplyMapErrors(DigitalMapOf(m.world), m.sc.world.map_errors);
  for (auto g = m.downloaded.gone.rbegin(); g != m.downloaded.gone.rend(); ++g)
    m.world.buildings.erase(m.world.buildings.begin() + static_cast<std::ptrdiff_t>(*g));
  m.mesh = BuildWorldMesh(m.world, m.sc.world.mesh);
  m.caster = std::make_unique<RayCaster>(m.mesh);
  m.stats.triangles = m.mesh.size();
  if (m.sc.crowd_enabled) m.crowd = std::make_unique<Crowd>(m.world, m.route, m.sc.crowd);

  RobotState start;
  start.x = m.route[0].x();
  start.y = m.route[0].y();
  const Eigen::Vector2d d = m.route[1] - m.route[0];
  start.theta = std::atan2(d.y(), d.x());
  m.robot = std::make_unique<KinematicRobot>(m.sc.limits, start);
  m.follower = std::make_unique<RouteFollower>(m.route, m.sc.follower, m.sc.limits);
  m.history.push_back(start);
  m.last_wheel_state = start;

  m.mount.translation() = m.sc.lidar.mount;
  m.mount.linear() =
      Eigen::AngleAxisd(m.sc.lidar.mount_yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m.lidar = std::make_unique<Hdl32eSim>(m.sc.lidar, m.sc.start_time_ns);
  m.wheels = std::make_unique<WheelEncoderSim>(m.sc.wheels);
  m.gyro = std::make_unique<GyroSim>(m.sc.gyro);
  m.gnss = std::make_unique<GnssSim>(m.sc.gnss);
  m.end_time = m.sc.duration > 0.0 ? std::min(m.sc.duration, m.sc.max_duration) : m.sc.max_duration;
  m.stats.setup_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

Simulator::~Simulator() = default;

const Scenario& Simulator::scenario() const { return impl_->sc; }
const WorldDescription& Simulator::world() const { return impl_->world; }
const WorldMesh& Simulator::mesh() const { return impl_->mesh; }
const std::vector<Eigen::Vector2d>& Simulator::route() const { return impl_->route; }
const digital_map::LocalFrame& Simulator::frame() const { return *impl_->frame; }
const digital_map::MapWithErrors& Simulator::downloaded_map() const { return impl_->downloaded; }
const Hdl32eSim& Simulator::lidar() const { return *impl_->lidar; }
double Simulator::time() const { return impl_->now; }
bool Simulator::ended() const { return impl_->ended; }
const RobotState& Simulator::robot() const { return impl_->robot->state(); }
const SimStats& Simulator::stats() const { return impl_->stats; }

void Simulator::SetCommand(const Command& command, double hold) {
  impl_->command = command;
  impl_->command_until = impl_->Latest().t + hold;
}

bool Simulator::RunUntil(double t_target, SimSink& sink) {
  Impl& m = *impl_;
  constexpr double kPacketSpan = 542.592e-6;  // first to last firing of a packet
  while (!m.ended) {
    const double lidar_stamp = m.lidar->next_time() + kPacketSpan;
    const double t = std::min(
        {lidar_stamp, m.next_wheel, m.next_gyro, m.next_gnss, m.next_truth, m.next_actors});
    if (t > m.end_time) {
      m.ended = true;
      m.now = m.end_time;
      break;
    }
    if (t > t_target) {
      m.now = t_target;
      return true;
    }
    m.EnsurePhysics(t + 0.001);
    m.now = t;
    const int64_t stamp = Stamp(m.sc, t);
    if (t == lidar_stamp) {
      const double first = m.lidar->next_time();
      if (first >= m.next_refresh) {
        m.RefreshDynamic(first);
        while (m.next_refresh <= first) m.next_refresh += m.sc.dynamic_refresh;
      }
      m.lidar->Next(
          *m.caster, [&m](double tf) { return m.SensorPose(tf); }, &m.packet);
      ++m.stats.packets;
      m.stats.returns += static_cast<uint64_t>(m.packet.returns);
      sink.OnLidar(m.packet, stamp);
    } else if (t == m.next_wheel) {
      const RobotState s = m.StateAt(t);
      const std::string line = m.wheels->Sample(m.last_wheel_state, s, stamp);
      m.last_wheel_state = s;
      ++m.stats.wheel_samples;
      sink.OnWheel(line, stamp);
      m.next_wheel += 1.0 / m.sc.wheel_rate_hz;
    } else if (t == m.next_gyro) {
      const std::string line = m.gyro->Sample(m.StateAt(t), stamp);
      ++m.stats.gyro_samples;
      sink.OnGyro(line, stamp);
      m.next_gyro += 1.0 / m.sc.gyro_rate_hz;
    } else if (t == m.next_gnss) {
      const RobotState s = m.StateAt(t);
      const Eigen::Vector2d ll = m.frame->Inverse({s.x, s.y});
      const double course =
          std::fmod(std::fmod(90.0 - s.theta * 180.0 / M_PI, 360.0) + 360.0, 360.0);
      const double blocked = SkyBlocked(m.world, {s.x, s.y}, m.sc.gnss_antenna_height, m.sc.sky);
      const std::vector<std::string> lines =
          m.gnss->Sample(ll.x(), ll.y(), m.sc.ground_altitude + m.sc.gnss_antenna_height,
                         std::abs(s.speed), course, stamp, blocked);
      ++m.stats.gnss_fixes;
      sink.OnGnss(lines, stamp);
      m.next_gnss += 1.0 / m.sc.gnss.rate_hz;
    } else if (t == m.next_truth) {
      const RobotState s = m.StateAt(t);
      m.stats.distance = s.distance;
      sink.OnTruth(s, m.SensorPose(t), stamp);
      m.next_truth += 1.0 / m.sc.truth_rate_hz;
    } else {
      m.actors.clear();
      if (m.crowd) {
        m.crowd->AdvanceTo(std::max(t, m.crowd->time()));
        m.crowd->States(m.actors);
      }
      sink.OnActors(m.actors, stamp);
      m.next_actors += 1.0 / m.sc.actors_rate_hz;
    }
  }
  return false;
}

void Simulator::Run(SimSink& sink) {
  while (RunUntil(impl_->now + 1.0, sink)) {
  }
}

}  // namespace navgraph::sim
