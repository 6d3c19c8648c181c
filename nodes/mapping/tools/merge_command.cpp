#include "merge_command.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "io/tum.hpp"
#include "json_output.hpp"
#include "mapping/keyframe_io.hpp"
#include "mapping/map_render.hpp"
#include "mapping/merge.hpp"
#include "mapping/pose_graph_io.hpp"

namespace navgraph::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace navgraph::mapping;

json IcpJson(const IcpResult& r) {
  return {{"status", ToString(r.status)},
          {"iterations", r.iterations},
          {"fitness", r.fitness},
          {"inlier_rmse_m", r.inlier_rmse},
          {"correspondences", r.correspondences}};
}

int Merge(const MergeArgs& args) {
  const auto t_start = std::chrono::steady_clock::now();
  if (args.runs.size() < 2) throw InputError("needs at least two run directories");
  if (args.out.empty()) throw InputError("--out DIR is required");
  std::vector<MapRun> runs;
  for (const auto& dir : args.runs) {
    if (!args.quiet) std::fprintf(stderr, "merge: reading %s ...\n", dir.c_str());
    try {
      runs.push_back(ReadMapRun(dir));
    } catch (const std::exception& e) {
      throw InputError(e.what());
    }
  }
  MergeConfig config;
  config.global_alignment = !args.no_global;
  MapBuilderConfig map_config;
  map_config.map.voxel_size = args.voxel_size;
  map_config.keyframe_voxel = args.voxel_size;
  map_config.map.carve = args.carve;
  map_config.tile_size = args.tile_size;
  if (const std::string e = Validate(map_config); !e.empty()) throw InputError(e);

  if (!args.quiet) std::fprintf(stderr, "merge: aligning %zu runs ...\n", runs.size());
  MergeResult merged;
  try {
    merged = MergeRuns(std::move(runs), config);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  const auto t_map = std::chrono::steady_clock::now();
  if (!args.quiet) std::fprintf(stderr, "merge: building the map ...\n");
  MapBuilder map = BuildMergedMap(merged, map_config);
  const double map_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_map).count();

  const fs::path out = args.out;
  try {
    fs::create_directories(out);
    map.Write(out / "map");
    WriteKeyframes(out / "keyframes", merged.keyframes.mount, merged.keyframes.keyframes);
    WriteG2o((out / "pose_graph.g2o").string(), merged.graph);
    const Eigen::Isometry3d base_from_sensor = merged.keyframes.mount.inverse();
    std::vector<io::TrajectoryPoint> base, lidar;
    std::vector<std::vector<io::TrajectoryPoint>> per_run(merged.runs.size());
    for (size_t i = 0; i < merged.keyframes.keyframes.size(); ++i) {
      const auto& k = merged.keyframes.keyframes[i];
      lidar.push_back(io::TrajectoryPoint::FromPose(k.stamp_ns, k.pose));
      base.push_back(io::TrajectoryPoint::FromPose(k.stamp_ns, k.pose * base_from_sensor));
      per_run[size_t(merged.run_of_keyframe[i])].push_back(base.back());
    }
    const auto by_stamp = [](const io::TrajectoryPoint& a, const io::TrajectoryPoint& b) {
      return a.stamp_ns < b.stamp_ns;
    };
    std::stable_sort(base.begin(), base.end(), by_stamp);
    std::stable_sort(lidar.begin(), lidar.end(), by_stamp);
    io::WriteTum(out / "trajectory.tum", base, "navgraph merge: every run's keyframes, robot base");
    io::WriteTum(out / "lidar_trajectory.tum", lidar,
                 "navgraph merge: every run's keyframes, sensor");
    for (size_t r = 0; r < per_run.size(); ++r)
      io::WriteTum(out / ("trajectory_" + std::to_string(r) + ".tum"), per_run[r],
                   "navgraph merge: run " + merged.runs[r].name + ", robot base, merged frame");
    if (args.png) {
      std::vector<Eigen::Vector3f> points;
      for (const auto& p : map.map().Points()) points.emplace_back(p.x, p.y, p.z);
      RenderConfig render;
      render.title = "navgraph merge: " + std::to_string(merged.runs.size()) + " runs, " +
                     std::to_string(points.size()) + " voxels";
      RenderMapTopDown(out / "map.png", points, base, {}, render);
    }
  } catch (const std::exception& e) {
    throw OutputError(e.what());
  }

  json report;
  json runs_json = json::array();
  for (size_t r = 0; r < merged.runs.size(); ++r) {
    const auto& m = merged.runs[r];
    json j = {{"name", m.name},
              {"directory", fs::absolute(args.runs[r]).string()},
              {"keyframes", m.keyframes},
              {"first_id", m.first_id},
              {"trajectory", "trajectory_" + std::to_string(r) + ".tum"},
              {"t_merged_run", PoseJson(m.t_merged_run)}};
    if (r > 0) {
      if (config.global_alignment)
        j["global"] = {{"target_keypoints", m.global.target_keypoints},
                       {"source_keypoints", m.global.source_keypoints},
                       {"correspondences", m.global.correspondences},
                       {"inliers", m.global.inliers},
                       {"hypotheses", m.global.hypotheses},
                       {"hypotheses_verified", m.global.hypotheses_verified},
                       {"overlap", m.global.overlap},
                       {"runner_up_overlap", m.global.runner_up_overlap},
                       {"seconds", m.global.seconds},
                       {"t_target_source", PoseJson(m.global.t_target_source)}};
      j["coarse_icp"] = IcpJson(m.coarse);
      j["fine_icp"] = IcpJson(m.fine);
      j["links_tried"] = m.links_tried;
      j["links_added"] = m.links_added;
    }
    runs_json.push_back(j);
  }
  report["runs"] = runs_json;
  report["global_alignment"] = config.global_alignment;
  report["graph"] = {{"vertices", merged.graph.NumVertices()},
                     {"edges", merged.graph.NumEdges()},
                     {"initial_chi2", merged.summary.initial_chi2},
                     {"final_chi2", merged.summary.final_chi2},
                     {"iterations", merged.summary.iterations},
                     {"termination", ToString(merged.summary.termination)}};
  report["map"] = {{"voxels", map.map().size()},
                   {"voxels_erased", map.map().voxels_erased()},
                   {"voxel_size_m", args.voxel_size},
                   {"carve", args.carve}};
  report["seconds"] = {
      {"merge", merged.seconds},
      {"map", map_seconds},
      {"total", std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count()}};
  if (!WriteJsonFile(out / "merge.json", report))
    throw OutputError((out / "merge.json").string() + ": cannot write");
  if (!args.quiet) {
    std::printf("navgraph merge: %zu runs -> %s\n", merged.runs.size(), out.c_str());
    for (const auto& m : merged.runs) {
      std::printf("  %-24s %5d keyframes  at (%8.2f, %8.2f, %6.2f) m, yaw %7.2f deg",
                  m.name.c_str(), m.keyframes, m.t_merged_run.translation().x(),
                  m.t_merged_run.translation().y(), m.t_merged_run.translation().z(),
                  YawDegrees(m.t_merged_run));
      if (m.first_id > 0)
        std::printf("  overlap %.2f, rmse %.3f m, links %d/%d", m.fine.fitness, m.fine.inlier_rmse,
                    m.links_added, m.links_tried);
      std::printf("\n");
    }
    std::printf("graph: %d vertices, %d edges, chi2 %.4g -> %.4g (%s)\n",
                merged.graph.NumVertices(), merged.graph.NumEdges(), merged.summary.initial_chi2,
                merged.summary.final_chi2, ToString(merged.summary.termination));
    std::printf("map: %zu voxels; %.1f s (merge %.1f s, map %.1f s)\n", map.map().size(),
                report["seconds"]["total"].get<double>(), merged.seconds, map_seconds);
  }
  return kOk;
}

}  // namespace

namespace {

cli::CommandAction SetupMerge(CLI::App& cmd) {
  auto args = std::make_shared<MergeArgs>();
  cmd.add_option("runs", args->runs,
                 "Mapping run directories (mapping.mapper's path: pose_graph.g2o, keyframes/); "
                 "the first one's frame is the merged map's")
      ->required();
  cmd.add_option("-o,--out", args->out, "Output directory")->required();
  cmd.add_flag("--no-global", args->no_global,
               "The runs are in one frame already (GNSS, the digital map): skip the feature "
               "alignment, refine by ICP from where they are");
  cmd.add_option("--voxel-size", args->voxel_size, "Map voxel edge [m] (default 0.1)")
      ->check(CLI::Range(0.01, 10.0));
  cmd.add_option("--tile-size", args->tile_size, "Tile edge [m] (default 50)")
      ->check(CLI::Range(1.0, 100000.0));
  cmd.add_flag("!--no-carve", args->carve, "No revisit update (keep what later runs see through)");
  cmd.add_flag("!--no-png", args->png, "Do not write map.png");
  cmd.add_flag("-q,--quiet", args->quiet, "No table and no progress");
  return [args](const cli::CommandContext&) { return RunMerge(*args); };
}

}  // namespace

cli::CommandSpec MergeCommand() {
  return {"merge",
          "Merge the maps of several mapping runs into one (paper Sec. 2.3, 6.2): align each run "
          "to the ones before it by their common territory (FPFH + RANSAC, then ICP), link their "
          "keyframes, optimise the joined pose graph, rebuild one map (docs/mapping-merge.md)",
          SetupMerge};
}

int RunMerge(const MergeArgs& args) {
  try {
    return Merge(args);
  } catch (const InputError& e) {
    std::fprintf(stderr, "navgraph merge: %s\n", e.what());
    return kUsage;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "navgraph merge: %s\n", e.what());
    return kOutputFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "navgraph merge: %s\n", e.what());
    return kRunFailed;
  }
}

}  // namespace navgraph::cli
