#include "sim/tools/log_writer.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "digital_map/local_frame.hpp"
#include "digital_map/osm_writer.hpp"
#include "io/tum.hpp"
#include "navgraph/engine/node.hpp"
#include "navgraph/log/recorder.hpp"
#include "net/pcap_file.hpp"
#include "sim/core/messages.hpp"
#include "sim/world/render.hpp"

namespace navgraph::sim {
namespace {

using nlohmann::json;

constexpr uint32_t kBroadcast = 0xFFFFFFFF;  // the HDL-32E broadcasts its packets

// The TUM lines of the ground truth, in the format the mapping reads back (io/tum.hpp).
std::string Tum(int64_t stamp_ns, const Eigen::Isometry3d& pose) {
  return io::FormatTumLine(stamp_ns, pose.translation(), Eigen::Quaterniond(pose.linear()));
}

const char* ActivityName(Activity a) {
  switch (a) {
    case Activity::kWalking:
      return "walking";
    case Activity::kCrossing:
      return "crossing";
    case Activity::kStanding:
      return "standing";
    case Activity::kNextToWall:
      return "next_to_object";
    case Activity::kDriving:
      return "driving";
  }
  return "?";
}

json Ring(const std::vector<Eigen::Vector2d>& ring) {
  json r = json::array();
  for (const auto& p : ring)
    r.push_back({std::round(p.x() * 1000) / 1000, std::round(p.y() * 1000) / 1000});
  return r;
}

json PolygonJson(const Polygon& p) {
  json rings = json::array({Ring(p.outer)});
  for (const auto& h : p.holes) rings.push_back(Ring(h));
  return rings;
}

json WorldJson(const WorldDescription& w) {
  json j;
  j["name"] = w.name;
  j["georeference"] = {{"latitude", w.georeference.latitude},
                       {"longitude", w.georeference.longitude},
                       {"projection", w.georeference.projection},
                       {"attribution", w.georeference.attribution}};
  j["frame"] = "local: x east, y north, z up [m]; the ground at z = 0";
  j["bounds"] = {{w.min.x(), w.min.y()}, {w.max.x(), w.max.y()}};
  json buildings = json::array();
  for (const auto& b : w.buildings)
    buildings.push_back({{"id", b.id},
                         {"source_id", b.source_id},
                         {"height", b.height},
                         {"height_from_tags", b.height_from_tags},
                         {"footprint", PolygonJson(b.footprint)}});
  j["buildings"] = std::move(buildings);
  json roads = json::array();
  for (const auto& r : w.roads) {
    json centerline = json::array();
    for (const auto& p : r.centerline) centerline.push_back({p.x(), p.y()});
    roads.push_back({{"id", r.id},
                     {"source_id", r.source_id},
                     {"kind", static_cast<int>(r.kind)},
                     {"lanes", r.lanes},
                     {"lane_width", r.lane_width},
                     {"carriageway_width", r.carriageway_width()},
                     {"sidewalk_width", r.sidewalk_width},
                     {"kerb_height", r.kerb_height},
                     {"oneway", r.oneway},
                     {"centerline", std::move(centerline)}});
  }
  j["roads"] = std::move(roads);
  j["roads_note"] =
      "kerbs run at carriageway_width / 2 each side of a centerline with a sidewalk, "
      "kerb_height high (dropped at crossings)";
  json areas = json::array();
  for (const auto& a : w.areas)
    areas.push_back({{"id", a.id},
                     {"surface", static_cast<int>(a.surface)},
                     {"elevation", a.elevation},
                     {"polygon", PolygonJson(a.polygon)}});
  j["areas"] = std::move(areas);
  json crossings = json::array();
  for (const auto& c : w.crossings)
    crossings.push_back({{"id", c.id},
                         {"center", {c.center.x(), c.center.y()}},
                         {"along", {c.along.x(), c.along.y()}},
                         {"length", c.length},
                         {"width", c.width}});
  j["crossings"] = std::move(crossings);
  json props = json::array();
  static const char* kKinds[] = {"tree", "pole", "bollard", "bench", "parked_car"};
  for (const auto& p : w.props)
    props.push_back({{"id", p.id},
                     {"kind", kKinds[static_cast<int>(p.kind)]},
                     {"position", {p.position.x(), p.position.y()}},
                     {"heading", p.heading},
                     {"base_z", p.base_z},
                     {"size", p.size}});
  j["props"] = std::move(props);
  return j;
}

}  // namespace

struct LogWriter::Impl {
  const Simulator& sim;
  LogWriterOptions options;
  std::unique_ptr<log::Recorder> recorder;
  std::vector<engine::PortTap> taps;  // lidar, odom, gyro, gnss, pose, labels, actors
  std::unique_ptr<MessageSink> messages;
  std::unique_ptr<net::PcapWriter> pcap;
  std::ofstream trajectory, lidar_trajectory, actors_csv;
  // Per actor, its track as polylines (a car that jumps back to its road's start begins
  // a new one).
  std::map<uint32_t, std::vector<std::vector<Eigen::Vector2d>>> pedestrian_tracks, car_tracks;
  std::vector<Eigen::Vector2d> path;
  bool finished = false;

  Impl(const Simulator& s, LogWriterOptions o) : sim(s), options(std::move(o)) {}

  template <class T>
  std::function<void(std::shared_ptr<T>)> To(size_t channel) {
    return [this, channel](std::shared_ptr<T> m) {
      taps[channel].on_message(engine::TypedMessage{std::move(m), &engine::TypeOf<T>()});
    };
  }
};

LogWriter::LogWriter(const Simulator& simulator, LogWriterOptions options)
    : impl_(std::make_unique<Impl>(simulator, std::move(options))) {
  Impl& m = *impl_;
  const auto& dir = m.options.directory;
  std::error_code ec;
  std::filesystem::create_directories(dir / "ground_truth", ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create: " + ec.message());
  const Scenario& sc = simulator.scenario();
  const WorldDescription& world = simulator.world();
  // The map a robot would download: the only thing of the world a localizer may read.
  digital_map::WriteOsmFile(simulator.downloaded_map().map, (dir / "digital_map.osm").string());

  log::RecorderOptions ro;
  ro.writer.compression = log::ParseCompression(m.options.compression);
  ro.metadata = {{"source", "navgraph sim"},
                 {"scenario", sc.name},
                 {"scenario_file", sc.file},
                 {"origin_latitude", std::to_string(world.georeference.latitude)},
                 {"origin_longitude", std::to_string(world.georeference.longitude)},
                 {"projection", world.georeference.projection},
                 {"attribution", world.georeference.attribution},
                 {"frame", "map: x east, y north, z up [m]"}};
  std::vector<log::RecordedPort> ports = {
      {"lidar", "packets", &engine::TypeOf<msgs::RawPacket>()},
      {"odom", "odom", &engine::TypeOf<msgs::WheelOdometry>()},
      {"gyro", "imu", &engine::TypeOf<msgs::Imu>()},
      {"gnss", "fix", &engine::TypeOf<msgs::GnssFix>()},
      {"ground_truth", "pose", &engine::TypeOf<msgs::PoseStamped>()},
      {"ground_truth", "labels", &engine::TypeOf<msgs::PointLabels>()},
      {"ground_truth", "actors", &engine::TypeOf<msgs::Detections>()},
  };
  m.recorder = std::make_unique<log::Recorder>(dir / "sensors.mcap", ports, ro);
  m.taps = m.recorder->Taps();
  if (m.options.pcap) m.pcap = std::make_unique<net::PcapWriter>((dir / "lidar.pcap").string());
  MessageOutputs outputs;
  outputs.packet = [&m](std::shared_ptr<msgs::RawPacket> p) {
    if (m.pcap) {
      net::UdpDatagram d;
      d.stamp_ns = p->header.stamp_ns;
      d.source_address = p->source_address;
      d.destination_address = kBroadcast;
      d.source_port = p->source_port;
      d.destination_port = p->destination_port;
      d.payload = p->data;
      m.pcap->Write(d);
    }
    p->header.frame_id = "velodyne";
    m.taps[0].on_message(engine::TypedMessage{std::move(p), &engine::TypeOf<msgs::RawPacket>()});
  };
  outputs.odometry = m.To<msgs::WheelOdometry>(1);
  outputs.imu = m.To<msgs::Imu>(2);
  outputs.fix = m.To<msgs::GnssFix>(3);
  outputs.pose = m.To<msgs::PoseStamped>(4);
  outputs.labels = m.To<msgs::PointLabels>(5);
  outputs.actors = m.To<msgs::Detections>(6);
  m.messages = std::make_unique<MessageSink>(simulator, std::move(outputs));
  auto open = [&dir](std::ofstream& f, const char* name) {
    f.open(dir / "ground_truth" / name);
    if (!f) throw std::runtime_error((dir / "ground_truth" / name).string() + ": cannot create");
  };
  open(m.trajectory, "trajectory.tum");
  open(m.lidar_trajectory, "lidar.tum");
  open(m.actors_csv, "actors.csv");
  m.trajectory << "# navgraph sim ground truth: the robot's base in the local frame (" +
                      world.georeference.projection + "); TUM: t x y z qx qy qz qw\n";
  m.lidar_trajectory << "# navgraph sim ground truth: the HDL-32E (velodyne frame) in the local "
                        "frame; TUM: t x y z qx qy qz qw\n";
  m.actors_csv << "stamp_ns,id,kind,activity,group,x,y,z,heading,vx,vy,height,width\n";
  std::ofstream wj(dir / "ground_truth" / "world.json");
  wj << WorldJson(world).dump(1) << "\n";
  if (!wj)
    throw std::runtime_error((dir / "ground_truth" / "world.json").string() + ": write failed");
}

LogWriter::~LogWriter() {
  try {
    Finish(0.0);
  } catch (...) {  // a destructor must not throw; Finish reports to callers
  }
}

const MessageSink::Counts& LogWriter::counts() const { return impl_->messages->counts(); }

void LogWriter::OnLidar(const LidarPacket& packet, int64_t stamp_ns) {
  impl_->messages->OnLidar(packet, stamp_ns);
}

void LogWriter::OnWheel(std::string_view line, int64_t stamp_ns) {
  impl_->messages->OnWheel(line, stamp_ns);
}

void LogWriter::OnGyro(std::string_view line, int64_t stamp_ns) {
  impl_->messages->OnGyro(line, stamp_ns);
}

void LogWriter::OnGnss(std::span<const std::string> lines, int64_t stamp_ns) {
  impl_->messages->OnGnss(lines, stamp_ns);
}

void LogWriter::OnTruth(const RobotState& robot, const Eigen::Isometry3d& sensor,
                        int64_t stamp_ns) {
  Impl& m = *impl_;
  m.messages->OnTruth(robot, sensor, stamp_ns);
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(robot.x, robot.y, 0.0);
  base.linear() = Eigen::AngleAxisd(robot.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  m.trajectory << Tum(stamp_ns, base);
  m.lidar_trajectory << Tum(stamp_ns, sensor);
  if (m.path.empty() || (m.path.back() - Eigen::Vector2d(robot.x, robot.y)).norm() > 0.5)
    m.path.emplace_back(robot.x, robot.y);
}

void LogWriter::OnActors(std::span<const ActorState> actors, int64_t stamp_ns) {
  Impl& m = *impl_;
  m.messages->OnActors(actors, stamp_ns);
  char buf[320];
  for (const ActorState& a : actors) {
    const bool person = a.kind == ActorKind::kPedestrian;
    std::snprintf(buf, sizeof buf, "%lld,%u,%s,%s,%d,%.3f,%.3f,%.3f,%.4f,%.3f,%.3f,%.3f,%.3f\n",
                  static_cast<long long>(stamp_ns), a.instance, person ? "pedestrian" : "car",
                  ActivityName(a.activity), a.group, a.position.x(), a.position.y(), a.base_z,
                  a.heading, a.velocity.x(), a.velocity.y(), a.height, a.width);
    m.actors_csv << buf;
    auto& pieces = (person ? m.pedestrian_tracks : m.car_tracks)[a.instance];
    if (pieces.empty() || (pieces.back().back() - a.position).norm() > 20.0) pieces.emplace_back();
    auto& track = pieces.back();
    if (track.empty() || (track.back() - a.position).norm() > 0.5) track.push_back(a.position);
  }
}

void LogWriter::Finish(double wall_seconds) {
  Impl& m = *impl_;
  if (m.finished) return;
  m.finished = true;
  m.messages->Flush();
  for (auto& tap : m.taps)
    if (tap.on_end) tap.on_end();
  m.recorder->Close();
  if (m.pcap) m.pcap->Close();
  m.trajectory.close();
  m.lidar_trajectory.close();
  m.actors_csv.close();
  const auto& dir = m.options.directory;
  const WorldDescription& world = m.sim.world();
  if (m.options.png) {
    RenderOptions ro;
    ro.route = m.sim.route();
    ro.trajectory = m.path;
    for (auto& [id, pieces] : m.pedestrian_tracks)
      for (auto& t : pieces) ro.pedestrian_tracks.push_back(t);
    for (auto& [id, pieces] : m.car_tracks)
      for (auto& t : pieces) ro.car_tracks.push_back(t);
    ro.title = m.sim.scenario().name + ": " + std::to_string(world.buildings.size()) +
               " buildings, " + std::to_string(m.pedestrian_tracks.size()) + " pedestrians";
    RenderTopDown(world, ro, (dir / "world.png").string());
  }
  const SimStats& s = m.sim.stats();
  const MessageSink::Counts& c = m.messages->counts();
  const double simulated = m.sim.time();
  json j;
  j["scenario"] = {{"name", m.sim.scenario().name}, {"file", m.sim.scenario().file}};
  j["georeference"] = {{"latitude", world.georeference.latitude},
                       {"longitude", world.georeference.longitude},
                       {"projection", world.georeference.projection},
                       {"attribution", world.georeference.attribution}};
  j["world"] = {{"buildings", world.buildings.size()}, {"roads", world.roads.size()},
                {"areas", world.areas.size()},         {"crossings", world.crossings.size()},
                {"props", world.props.size()},         {"triangles", s.triangles}};
  const digital_map::MapWithErrors& downloaded = m.sim.downloaded_map();
  const digital_map::MapErrorConfig& errors = m.sim.scenario().world.map_errors;
  j["digital_map"] = {{"file", "digital_map.osm"},
                      {"buildings", downloaded.map.buildings.size()},
                      {"streets", downloaded.map.streets.size()},
                      {"missing", downloaded.missing.size()},
                      {"gone", downloaded.gone.size()},
                      {"errors",
                       {{"offset_sigma", errors.offset_sigma},
                        {"rotation_sigma_deg", errors.rotation_sigma_deg},
                        {"simplify", errors.simplify},
                        {"missing_share", errors.missing_share},
                        {"gone_share", errors.gone_share},
                        {"seed", errors.seed}}}};
  j["route_length_m"] = [&] {
    double l = 0;
    for (size_t i = 1; i < m.sim.route().size(); ++i)
      l += (m.sim.route()[i] - m.sim.route()[i - 1]).norm();
    return l;
  }();
  j["simulated_s"] = simulated;
  j["driven_m"] = s.distance;
  j["setup_s"] = s.setup_seconds;
  j["wall_s"] = wall_seconds;
  j["real_time_factor"] = wall_seconds > 0 ? simulated / wall_seconds : 0.0;
  j["counts"] = {{"packets", c.packets},           {"lidar_returns", s.returns},
                 {"revolutions", c.revolutions},   {"labelled_points", c.labelled_points},
                 {"odometry", c.odometry},         {"imu", c.imu},
                 {"gnss_fixes", c.fixes},          {"poses", c.poses},
                 {"actor_frames", c.actor_frames}, {"pedestrians", m.pedestrian_tracks.size()},
                 {"cars", m.car_tracks.size()},    {"decode_issues", c.decode_issues}};
  std::ofstream out(dir / "summary.json");
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error((dir / "summary.json").string() + ": write failed");
}

}  // namespace navgraph::sim
