// localization.localizer: the node adapter of the localizer (paper Sec. 3); the algorithm
// is localizer.cpp, on the digital map of nodes/digital_map/.

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>

#include "digital_map/digital_map.hpp"
#include "digital_map/model_image.hpp"
#include "io/tum.hpp"
#include "localization/localizer.hpp"
#include "localization/register.hpp"
#include "localization/render.hpp"
#include "navgraph/base/atomic_file.hpp"
#include "navgraph/engine/registry.hpp"
#include "navgraph/msgs/eigen.hpp"

namespace navgraph::localization {
namespace {

using engine::Between;
constexpr double kDeg = std::numbers::pi / 180.0;

struct LocalizerNodeConfig {
  std::string map;  // the OSM file (a robot's download; the simulator's digital_map.osm)
  double origin_lat = 0.0, origin_lon = 0.0;
  double initial_x = 0.0, initial_y = 0.0, initial_heading_deg = 0.0;
  double initial_position_sigma = LocalizerConfig{}.initial_position_sigma;
  double initial_heading_sigma_deg = LocalizerConfig{}.initial_heading_sigma_deg;
  double resolution = digital_map::ModelImageConfig{}.resolution;
  double mount_x = 0.0, mount_y = 0.0, mount_yaw = 0.0;
  double match_every = LocalizerConfig{}.match_every;
  double search = WallMatcherConfig{}.search;
  double max_range = WallMatcherConfig{}.max_range;
  double gate_sigma = LocalizerConfig{}.gate_sigma;
  double map_sigma = LocalizerConfig{}.map_sigma;
  double odometry_sigma_per_m = LocalizerConfig{}.odometry_sigma_per_m;
  double heading_sigma_deg_per_m = LocalizerConfig{}.heading_sigma_deg_per_m;
  std::string path;  // "" = no files

  LocalizerConfig ToLocalizerConfig() const {
    LocalizerConfig c;
    c.initial = {initial_x, initial_y, initial_heading_deg * kDeg};
    c.initial_position_sigma = initial_position_sigma;
    c.initial_heading_sigma_deg = initial_heading_sigma_deg;
    c.mount_x = mount_x;
    c.mount_y = mount_y;
    c.mount_yaw = mount_yaw;
    c.match_every = match_every;
    c.matcher.search = search;
    c.matcher.max_range = max_range;
    c.azimuth.max_range = max_range;
    c.gate_sigma = gate_sigma;
    c.map_sigma = map_sigma;
    c.odometry_sigma_per_m = odometry_sigma_per_m;
    c.heading_sigma_deg_per_m = heading_sigma_deg_per_m;
    return c;
  }
  digital_map::DigitalMapConfig ToMapConfig() const {
    digital_map::DigitalMapConfig c;
    c.file = map;
    c.origin = digital_map::LatLon{origin_lat, origin_lon};
    return c;
  }
};

const engine::ConfigBinder<LocalizerNodeConfig>& Binder() {
  static const engine::ConfigBinder<LocalizerNodeConfig> binder = [] {
    engine::ConfigBinder<LocalizerNodeConfig> b;
    using C = LocalizerNodeConfig;
    b.Required("map", &C::map,
               "The digital map: an OpenStreetMap file (.osm, .osm.pbf, .osm.bz2) with the "
               "buildings (navgraph sim writes digital_map.osm)")
        .Param("origin_lat", &C::origin_lat, "deg", "Latitude of the map frame's origin",
               Between(-90.0, 90.0))
        .Param("origin_lon", &C::origin_lon, "deg", "Longitude of the map frame's origin",
               Between(-180.0, 180.0))
        .Param("initial_x", &C::initial_x, "m", "Start: the base's x in the map frame (east)")
        .Param("initial_y", &C::initial_y, "m", "Start: y (north)")
        .Param("initial_heading", &C::initial_heading_deg, "deg",
               "Start: heading, counter-clockwise from east", Between(-360.0, 360.0))
        .Param("initial_position_sigma", &C::initial_position_sigma, "m",
               "Start: its position's uncertainty (1 sigma)", Between(0.001, 1000.0))
        .Param("initial_heading_sigma", &C::initial_heading_sigma_deg, "deg",
               "Start: its heading's uncertainty (1 sigma)", Between(0.001, 180.0))
        .Param("resolution", &C::resolution, "m",
               "Pixel of the model image of the map's walls (Sec. 3.2: 0.238)", Between(0.02, 2.0))
        .Param("mount_x", &C::mount_x, "m", "Sensor ahead of the base", Between(-10.0, 10.0))
        .Param("mount_y", &C::mount_y, "m", "Sensor left of the base", Between(-10.0, 10.0))
        .Param("mount_yaw", &C::mount_yaw, "rad", "Sensor yaw in the base frame",
               Between(-M_PI, M_PI))
        .Param("match_every", &C::match_every, "m", "A wall match every this much travel",
               Between(0.1, 1000.0))
        .Param("search", &C::search, "m", "Wall match: the search window, +- on each axis",
               Between(0.5, 100.0))
        .Param("max_range", &C::max_range, "m", "Walls within this of the sensor are used",
               Between(1.0, 200.0))
        .Param("gate_sigma", &C::gate_sigma, "",
               "Updates farther than this many sigma from the prediction are refused",
               Between(0.5, 100.0))
        .Param("map_sigma", &C::map_sigma, "m",
               "The map's own error, added to every wall match (a downloaded map's buildings "
               "are each a little off; 0 for a map that is exact)",
               Between(0.0, 10.0))
        .Param("odometry_sigma_per_m", &C::odometry_sigma_per_m, "",
               "Dead reckoning's position error growth, 1 sigma per metre", Between(0.0, 1.0))
        .Param("heading_sigma_per_m", &C::heading_sigma_deg_per_m, "deg",
               "Dead reckoning's heading error growth, 1 sigma per metre", Between(0.0, 10.0))
        .Param("path", &C::path, "",
               "Directory of the outputs written at the end (\"\" = none): localization.tum "
               "(the base in the map frame per revolution), dead_reckoning.tum (dead "
               "reckoning alone from the same start), updates.csv, localization.json, "
               "localization.png (the map's walls with both paths and the wall matches)");
    return b;
  }();
  return binder;
}

// Port indices: the order of the inputs and outputs RegisterLocalizerNode declares.
constexpr int kInCloud = 0, kInOdom = 1;
constexpr int kOutPose = 0;

const char* KindName(LocalizerUpdate::Kind kind) {
  return kind == LocalizerUpdate::Kind::kAzimuth ? "azimuth" : "walls";
}

// Serial: the filter is state. Inputs joined by nearest stamp: the static cloud (primary)
// and the dead-reckoned pose of the base.
class LocalizerNode : public engine::Node {
 public:
  explicit LocalizerNode(const LocalizerNodeConfig& config)
      : config_(config),
        map_(digital_map::LoadDigitalMap(config.ToMapConfig())),
        localizer_(map_, RasterizeWalls(map_, config.resolution), config.ToLocalizerConfig()),
        start_(localizer_.pose()) {}

  void Process(engine::ProcessContext& ctx) override {
    const auto cloud = ctx.Input<msgs::PointCloud>(kInCloud);
    const auto odom = ctx.Input<msgs::PoseStamped>(kInOdom);
    const Eigen::Isometry3d o = msgs::ToIsometry(odom->pose);
    const base::Pose2 odometry{o.translation().x(), o.translation().y(),
                               std::atan2(o.linear()(1, 0), o.linear()(0, 0))};
    if (!std::isfinite(odometry.x) || !std::isfinite(odometry.y) || !std::isfinite(odometry.theta))
      throw std::runtime_error("localization.localizer: the odometry pose at stamp " +
                               std::to_string(odom->header.stamp_ns) + " is not finite");
    localizer_.Predict(odom->header.stamp_ns, odometry);
    // Dead reckoning alone from the same start, for comparison (dead_reckoning.tum).
    if (!first_odometry_) first_odometry_ = odometry;
    const base::Pose2 dead =
        base::Compose(start_, base::Compose(base::Inverse(*first_odometry_), odometry));
    Eigen::Isometry3d d = Eigen::Isometry3d::Identity();
    d.translate(Eigen::Vector3d(dead.x, dead.y, 0.0));
    d.rotate(Eigen::AngleAxisd(dead.theta, Eigen::Vector3d::UnitZ()));
    dead_reckoning_.push_back(io::TrajectoryPoint::FromPose(cloud->header.stamp_ns, d));
    for (const LocalizerUpdate& u : localizer_.Correct(cloud->header.stamp_ns, cloud->points)) {
      updates_.push_back(u);
      if (u.accepted && u.kind == LocalizerUpdate::Kind::kWalls)
        matches_.emplace_back(localizer_.pose().x, localizer_.pose().y);
      ++(u.accepted ? accepted_ : refused_)[static_cast<int>(u.kind)];
    }
    const base::Pose2& p = localizer_.pose();
    auto pose = std::make_shared<msgs::PoseStamped>();
    pose->header = cloud->header;
    pose->header.frame_id = "map";
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translate(Eigen::Vector3d(p.x, p.y, 0.0));
    t.rotate(Eigen::AngleAxisd(p.theta, Eigen::Vector3d::UnitZ()));
    pose->pose = msgs::ToPose(t);
    // x y z roll pitch yaw: the filter's x, y, yaw; z, roll and pitch unknown.
    const Eigen::Matrix4d& c = localizer_.covariance();
    const int index[3] = {0, 1, 5};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) pose->covariance[index[i] * 6 + index[j]] = c(i, j);
    for (const int k : {2, 3, 4}) pose->covariance[k * 6 + k] = 1e6;
    trajectory_.push_back(io::TrajectoryPoint::FromPose(cloud->header.stamp_ns, t));
    ctx.Emit(kOutPose, std::move(pose));
  }

  void Close(engine::Emitter& out) override {
    (void)out;
    if (config_.path.empty()) return;
    const std::filesystem::path dir = config_.path;
    std::filesystem::create_directories(dir);
    io::WriteTum(dir / "localization.tum", trajectory_,
                 "localization.localizer: the robot base in the digital map's frame");
    io::WriteTum(dir / "dead_reckoning.tum", dead_reckoning_,
                 "localization.localizer: dead reckoning alone from the same start");
    std::ostringstream csv;
    csv << "stamp_ns,kind,accepted,reason,score,dx,dy,dtheta_deg,mahalanobis\n";
    for (const LocalizerUpdate& u : updates_) {
      std::string reason = u.reason;
      for (char& ch : reason)
        if (ch == ',' || ch == '"' || ch == '\n') ch = ';';
      csv << u.stamp_ns << ',' << KindName(u.kind) << ',' << (u.accepted ? 1 : 0) << ',' << reason
          << ',' << u.score << ',' << u.correction.x() << ',' << u.correction.y() << ','
          << u.correction.z() / kDeg << ',' << u.mahalanobis << '\n';
    }
    if (const auto failure = base::WriteFileAtomically(dir / "updates.csv", csv.str()))
      throw std::runtime_error((dir / "updates.csv").string() + ": " + failure->message());
    nlohmann::json j;
    j["map"] = {{"file", config_.map},
                {"buildings", map_.buildings.size()},
                {"origin", {config_.origin_lat, config_.origin_lon}}};
    j["revolutions"] = trajectory_.size();
    j["distance_m"] = localizer_.distance();
    j["gyro_bias_deg_s"] = localizer_.gyro_bias() / kDeg;
    for (int k = 0; k < 2; ++k) {
      j["updates"][KindName(static_cast<LocalizerUpdate::Kind>(k))] = {{"accepted", accepted_[k]},
                                                                       {"refused", refused_[k]}};
    }
    if (const auto failure = base::WriteFileAtomically(dir / "localization.json", j.dump(2) + '\n'))
      throw std::runtime_error((dir / "localization.json").string() + ": " + failure->message());
    // The picture: the map's walls, dead reckoning, the localized path, the wall matches.
    auto xy = [](const std::vector<io::TrajectoryPoint>& t) {
      std::vector<Eigen::Vector2d> points;
      for (const auto& p : t) points.push_back(p.position.head<2>());
      return points;
    };
    const std::vector<PicturePath> paths = {{xy(dead_reckoning_), {220, 40, 40}, "dead reckoning"},
                                            {xy(trajectory_), {30, 90, 220}, "localization"},
                                            {matches_, {20, 160, 60}, "wall matches", true}};
    RenderLocalization(dir / "localization.png", localizer_.model(), paths,
                       "navgraph localization: " + std::to_string(trajectory_.size()) + " poses, " +
                           std::to_string(accepted_[1]) + " wall matches, " +
                           std::to_string(accepted_[0]) + " azimuth updates");
  }

 private:
  static digital_map::ModelImage RasterizeWalls(const digital_map::DigitalMap& map,
                                                double resolution) {
    digital_map::ModelImageConfig c;
    c.resolution = resolution;
    return digital_map::RasterizeWalls(map, c);
  }

  LocalizerNodeConfig config_;
  digital_map::DigitalMap map_;
  Localizer localizer_;
  std::vector<io::TrajectoryPoint> trajectory_, dead_reckoning_;
  base::Pose2 start_;  // the initial pose, where dead reckoning alone starts
  std::optional<base::Pose2> first_odometry_;
  std::vector<Eigen::Vector2d> matches_;  // the pose after each accepted wall match
  std::vector<LocalizerUpdate> updates_;
  int accepted_[2] = {0, 0}, refused_[2] = {0, 0};
};

}  // namespace

void RegisterLocalizerNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "localization.localizer";
  t.summary = "The map-frame pose: dead reckoning corrected by the digital map's walls (Sec. 3)";
  t.description =
      "A Kalman filter over (x, y, heading) in the frame of the digital map (an OpenStreetMap "
      "file, origin_lat/origin_lon): predicts with the dead-reckoned motion, corrects the "
      "heading every revolution from the dominant wall normals of the static cloud on a "
      "Gaussian map matched with the map's walls within max_range (Sec. 3.1), and the position "
      "every match_every metres by matching the cloud's wall points against the model image "
      "of the map (Eq. 1, Sec. 3.2), each update gated. Emits the base's pose with its "
      "covariance per revolution; writes localization.tum, updates.csv (every update: kind, "
      "accepted or why not, score, correction), localization.json and localization.png into "
      "path at the end. "
      "docs/localization.md.";
  t.inputs = {engine::Port<msgs::PointCloud>("cloud", "Static cloud (human_remover.static)"),
              engine::Port<msgs::PoseStamped>("odom", "The base's dead-reckoned pose")};
  t.outputs = {engine::Port<msgs::PoseStamped>("pose", "The base in the map frame")};
  t.params = Binder().specs();
  t.parallel_safe = false;
  t.join = engine::JoinPolicy::kNearestStamp;
  t.check = [](const engine::ParamValues& v) {
    const LocalizerNodeConfig c = Binder().Build(v);
    std::string e = Validate(c.ToLocalizerConfig());
    const std::string m = digital_map::Validate(c.ToMapConfig());
    if (!m.empty()) e += (e.empty() ? "" : "\n") + m;
    return e;
  };
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<LocalizerNode>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::localization
