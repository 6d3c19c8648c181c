// mapping.mapper: the node adapter of the mapper (paper Sec. 5); the algorithm is mapper.cpp.

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "io/tum.hpp"
#include "mapping/keyframe_io.hpp"
#include "mapping/map_render.hpp"
#include "mapping/mapper.hpp"
#include "mapping/pose_graph_io.hpp"
#include "mapping/register.hpp"
#include "navgraph/base/atomic_file.hpp"
#include "navgraph/engine/registry.hpp"
#include "navgraph/msgs/eigen.hpp"

namespace navgraph::mapping {
namespace {

using engine::Between;

// The node's parameters, flat; MapperConfig() gives the rest of the mapper's defaults.
struct MapperNodeConfig {
  double keyframe_distance = KeyframeConfig{}.min_distance;
  double keyframe_turn_deg = KeyframeConfig{}.min_rotation * 180.0 / M_PI;
  bool use_icp = true;
  bool loop_closure = true;
  double loop_radius = LoopCandidateConfig{}.search_radius;
  double loop_min_travel = LoopCandidateConfig{}.min_travel;
  double voxel_size = VoxelMapConfig{}.voxel_size;
  bool carve = VoxelMapConfig{}.carve;
  double min_range = MapBuilderConfig{}.min_range;
  double max_range = MapBuilderConfig{}.max_range;
  double tile_size = MapBuilderConfig{}.tile_size;
  // The sensor in the base frame of the odometry poses (as localization.deskew's mount).
  double mount_x = 0.0, mount_y = 0.0, mount_z = 0.0, mount_yaw = 0.0;
  std::string path;  // "" = no files
  bool png = true;
  bool keyframes = true;
  bool live_map = false;
  int resident_keyframes = 64;

  MapperConfig ToMapperConfig() const {
    MapperConfig m;
    m.keyframes.min_distance = keyframe_distance;
    m.keyframes.min_rotation = keyframe_turn_deg * M_PI / 180.0;
    m.use_icp = use_icp;
    m.loops.enabled = loop_closure;
    m.loops.candidates.search_radius = loop_radius;
    m.loops.candidates.min_travel = loop_min_travel;
    m.map.map.voxel_size = voxel_size;
    m.map.keyframe_voxel = voxel_size;
    m.map.map.carve = carve;
    m.map.min_range = min_range;
    m.map.max_range = max_range;
    m.map.tile_size = tile_size;
    m.map.incremental = live_map;
    // With a path, the keyframe clouds go to path/keyframes as they are made and only the
    // last ones stay in memory.
    if (!path.empty() && keyframes && resident_keyframes > 0) {
      m.map.spill_dir = std::filesystem::path(path) / "keyframes";
      m.map.resident_keyframes = resident_keyframes;
    }
    return m;
  }
  Eigen::Isometry3d Mount() const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.translate(Eigen::Vector3d(mount_x, mount_y, mount_z));
    t.rotate(Eigen::AngleAxisd(mount_yaw, Eigen::Vector3d::UnitZ()));
    return t;
  }
};

const engine::ConfigBinder<MapperNodeConfig>& Binder() {
  static const engine::ConfigBinder<MapperNodeConfig> binder = [] {
    engine::ConfigBinder<MapperNodeConfig> b;
    using C = MapperNodeConfig;
    b.Param("keyframe_distance", &C::keyframe_distance, "m",
            "A new keyframe (pose-graph node) after this much travel", Between(0.01, 100.0))
        .Param("keyframe_turn", &C::keyframe_turn_deg, "deg", "... or after this much rotation",
               Between(0.1, 180.0))
        .Param("use_icp", &C::use_icp, "",
               "ICP edges between consecutive keyframes (false: odometry edges only)")
        .Param("loop_closure", &C::loop_closure, "",
               "Close loops by ICP where the robot revisits a region (Sec. 5.3)")
        .Param("loop_radius", &C::loop_radius, "m",
               "Earlier keyframes this near (current estimate) are loop candidates",
               Between(0.1, 1000.0))
        .Param("loop_min_travel", &C::loop_min_travel, "m",
               "... when the robot has travelled at least this far since", Between(0.0, 1e6))
        .Param("voxel_size", &C::voxel_size, "m", "Edge of a map voxel (the map's resolution)",
               Between(0.01, 10.0))
        .Param("carve", &C::carve, "",
               "Revisit update: erase what newer scans see through (people, cars gone)")
        .Param("min_range", &C::min_range, "m", "Points nearer the sensor are not mapped",
               Between(0.0, 100.0))
        .Param("max_range", &C::max_range, "m", "Points farther from the sensor are not mapped",
               Between(1.0, 1000.0))
        .Param("tile_size", &C::tile_size, "m", "Edge of the square tiles of the tiled map",
               Between(1.0, 100000.0))
        .Param("mount_x", &C::mount_x, "m", "Sensor ahead of the pose's base", Between(-10.0, 10.0))
        .Param("mount_y", &C::mount_y, "m", "Sensor left of the base", Between(-10.0, 10.0))
        .Param("mount_z", &C::mount_z, "m", "Sensor above the base", Between(-10.0, 10.0))
        .Param("mount_yaw", &C::mount_yaw, "rad", "Sensor yaw in the base frame",
               Between(-M_PI, M_PI))
        .Param("path", &C::path, "",
               "Directory of the outputs written at the end (\"\" = none): map/ (PCD, PLY, "
               "tiles), trajectory.tum, lidar_trajectory.tum, pose_graph.g2o, keyframes/, "
               "map.png, mapping.json")
        .Param("png", &C::png, "", "Also write map.png (top-down map with the trajectory)")
        .Param("live_map", &C::live_map, "",
               "Build the map keyframe by keyframe during the run (false: once, at the end, "
               "which is all the outputs need; the map is then built at the final poses)")
        .Param("resident_keyframes", &C::resident_keyframes, "",
               "With path and keyframes: keep this many last keyframe clouds in memory, the "
               "others in path/keyframes/ as they are made (0: all in memory)",
               Between(0, 1000000))
        .Param("keyframes", &C::keyframes, "",
               "Also write keyframes/ (each keyframe's cloud and pose), which navgraph merge "
               "needs to merge this run's map with others");
    return b;
  }();
  return binder;
}

using msgs::ToIsometry;
using msgs::ToPose;

// Port indices: the order of the inputs and outputs RegisterMapperNode declares.
constexpr int kInCloud = 0, kInOdom = 1;
constexpr int kOutPose = 0, kOutPath = 1;

// Serial: the pose graph and the map are state. Inputs joined by nearest stamp: the
// static cloud (primary) and the odometry pose of the robot's base.
class MapperNode : public engine::Node {
 public:
  explicit MapperNode(const MapperNodeConfig& config)
      : config_(config), mount_(config.Mount()), mapper_(config.ToMapperConfig()) {}

  void Open() override {
    if (config_.path.empty()) return;
    std::filesystem::create_directories(config_.path);
    // An earlier run's keyframes in the same path must not mix with this run's clouds,
    // which are written there as they are made: its index goes first, so that until this
    // run closes the directory reads as no keyframes at all.
    const std::filesystem::path kf = std::filesystem::path(config_.path) / "keyframes";
    std::error_code ec;
    std::filesystem::remove(kf / "index.txt", ec);
    for (const auto& entry : std::filesystem::directory_iterator(kf, ec))
      if (entry.path().filename().string().starts_with("kf_"))
        std::filesystem::remove(entry.path(), ec);
  }

  void Process(engine::ProcessContext& ctx) override {
    const auto cloud = ctx.Input<msgs::PointCloud>(kInCloud);
    const auto odom = ctx.Input<msgs::PoseStamped>(kInOdom);
    const Eigen::Isometry3d odom_sensor = ToIsometry(odom->pose) * mount_;
    if (!odom_sensor.matrix().allFinite()) {
      throw std::runtime_error("mapping.mapper: the odometry pose at stamp " +
                               std::to_string(odom->header.stamp_ns) + " is not finite");
    }
    const MapperStep step = mapper_.Add(cloud->header.stamp_ns, odom_sensor, cloud->points);
    auto pose = std::make_shared<msgs::PoseStamped>();
    pose->header = cloud->header;
    pose->header.frame_id = "map";
    pose->pose = ToPose(mapper_.CurrentPose() * mount_.inverse());
    ctx.Emit(kOutPose, std::move(pose));
    if (step.keyframe) {
      auto path = std::make_shared<msgs::Path>();
      path->header = cloud->header;
      path->header.frame_id = "map";
      for (const auto& k : mapper_.Trajectory()) {
        path->poses.push_back(ToPose(k.pose * mount_.inverse()));
        path->stamps_ns.push_back(k.stamp_ns);
      }
      ctx.Emit(kOutPath, std::move(path));
    }
  }

  // The end of the run (or a stop): the final optimisation, then every output, each file
  // written whole (PCD/PLY by rename, the rest in one write).
  void Close(engine::Emitter& out) override {
    (void)out;
    if (mapper_.stats().keyframes == 0) return;
    const auto t0 = std::chrono::steady_clock::now();
    const Summary summary = mapper_.Finish();
    if (config_.path.empty()) return;
    const std::filesystem::path dir = config_.path;
    std::filesystem::create_directories(dir);
    mapper_.map_builder().Write(dir / "map");
    std::vector<io::TrajectoryPoint> base, lidar;
    for (const auto& k : mapper_.Trajectory()) {
      lidar.push_back(io::TrajectoryPoint::FromPose(k.stamp_ns, k.pose));
      base.push_back(io::TrajectoryPoint::FromPose(k.stamp_ns, k.pose * mount_.inverse()));
    }
    io::WriteTum(dir / "trajectory.tum", base, "mapping.mapper: keyframes, robot base, map frame");
    io::WriteTum(dir / "lidar_trajectory.tum", lidar,
                 "mapping.mapper: keyframes, sensor, map frame");
    WriteG2o((dir / "pose_graph.g2o").string(), mapper_.graph());
    if (config_.keyframes) WriteKeyframes(dir / "keyframes", mount_, mapper_.map_builder());
    if (config_.png) {
      std::vector<Eigen::Vector3f> points;
      std::vector<float> intensity;
      for (const auto& p : mapper_.map_builder().map().Points()) {
        points.emplace_back(p.x, p.y, p.z);
        intensity.push_back(p.intensity);
      }
      RenderConfig render;
      render.title = "navgraph map: " + std::to_string(points.size()) + " voxels, " +
                     std::to_string(base.size()) + " keyframes";
      RenderMapTopDown(dir / "map.png", points, base, {}, render);
    }
    const MapperStats& s = mapper_.stats();
    nlohmann::json j;
    j["revolutions"] = s.revolutions;
    j["keyframes"] = s.keyframes;
    j["icp_edges"] = s.icp_edges;
    j["odometry_only_edges"] = s.odometry_only;
    j["loop_candidates"] = s.loop_candidates;
    j["loops_added"] = s.loops_added;
    j["loops_rejected"] = s.loops_rejected;
    j["optimizations"] = s.optimizations;
    j["seconds"] = {
        {"icp", s.icp_seconds},
        {"loops", s.loop_seconds},
        {"optimize", s.optimize_seconds},
        {"map", s.map_seconds},
        {"close", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
    j["final_optimization"] = {{"iterations", summary.iterations},
                               {"initial_chi2", summary.initial_chi2},
                               {"final_chi2", summary.final_chi2},
                               {"termination", ToString(summary.termination)}};
    j["map"] = {{"voxels", mapper_.map_builder().map().size()},
                {"voxels_erased", mapper_.map_builder().map().voxels_erased()},
                {"rebuilds", mapper_.map_builder().rebuilds()},
                {"memory_bytes", mapper_.map_builder().memory_bytes()}};
    if (const auto failure = base::WriteFileAtomically(dir / "mapping.json", j.dump(2) + '\n'))
      throw std::runtime_error((dir / "mapping.json").string() + ": " + failure->message());
  }

 private:
  MapperNodeConfig config_;
  Eigen::Isometry3d mount_;
  Mapper mapper_;
};

}  // namespace

void RegisterMapperNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "mapping.mapper";
  t.summary = "Automatic 3D map: keyframes, ICP edges, loop closure, pose graph, map (Sec. 5)";
  t.description =
      "Makes a keyframe every keyframe_distance of odometry travel, links it to the previous "
      "one by an odometry edge and an ICP edge (odometry as the initial guess, Sec. 5.2), "
      "closes loops by coarse-to-fine ICP against earlier keyframes near it that the robot "
      "left long ago (Sec. 5.3, Cauchy kernel), optimises the SE(3) pose graph by "
      "Gauss-Newton on CHOLMOD after each loop (Sec. 5.1), and accumulates the static "
      "(human-free) clouds at the optimised poses in a voxel map that newer scans update "
      "(docs/mapping.md). Emits the robot's pose in the map frame per revolution and the "
      "keyframe path per keyframe; writes the map, trajectories, pose graph, PNG and a JSON "
      "summary into path at the end.";
  t.inputs = {engine::Port<msgs::PointCloud>("cloud", "Static cloud (human_remover.static)"),
              engine::Port<msgs::PoseStamped>("odom", "The robot's base pose by odometry")};
  t.outputs = {engine::Port<msgs::PoseStamped>("pose", "The base in the map frame"),
               engine::Port<msgs::Path>("path", "The keyframes' base poses, per keyframe")};
  t.params = Binder().specs();
  t.parallel_safe = false;
  t.join = engine::JoinPolicy::kNearestStamp;
  t.check = [](const engine::ParamValues& v) {
    return Validate(Binder().Build(v).ToMapperConfig());
  };
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<MapperNode>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::mapping
