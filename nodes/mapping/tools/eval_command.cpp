#include "eval_command.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <vector>

#include "io/tum.hpp"
#include "json_output.hpp"
#include "mapping/eval/dynamic_points.hpp"
#include "mapping/eval/map_cloud.hpp"
#include "mapping/eval/surface_distance.hpp"
#include "mapping/eval/trajectory_eval.hpp"
#include "mapping/map_render.hpp"
#include "sim/core/scenario.hpp"

namespace navgraph::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace navgraph::mapping;

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

json StatsJson(const ErrorStats& s) {
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"p95", s.p95},     {"std", s.std},   {"min", s.min},   {"max", s.max}};
}

fs::path FindMap(const fs::path& run) {
  // map/map.pcd is where mapping.mapper writes it.
  for (const char* name : {"map.pcd", "map.ply", "map/map.pcd", "map/map.ply", "map_tiles"})
    if (fs::exists(run / name)) return run / name;
  throw InputError(run.string() +
                   ": no map (looked for map.pcd, map.ply, map/map.pcd, map/map.ply, "
                   "map_tiles/); pass --map FILE|DIR or --no-map");
}

// The scenario named in summary.json: as written (relative to where the simulator ran,
// usually the repository), else relative to the truth directory.
fs::path FindScenario(const fs::path& truth) {
  const fs::path summary = truth / "summary.json";
  std::ifstream in(summary);
  if (!in)
    throw InputError(summary.string() +
                     ": cannot read (needed for the scenario; or pass --scenario)");
  json j;
  try {
    j = json::parse(in);
  } catch (const std::exception& e) {
    throw InputError(summary.string() + ": " + e.what());
  }
  if (!j.contains("scenario") || !j["scenario"].contains("file") ||
      !j["scenario"]["file"].is_string() || j["scenario"]["file"].get<std::string>().empty())
    throw InputError(summary.string() + ": no scenario.file; pass --scenario");
  const fs::path file = j["scenario"]["file"].get<std::string>();
  if (fs::exists(file)) return file;
  if (file.is_relative() && fs::exists(truth / file)) return truth / file;
  throw InputError(summary.string() + ": scenario.file '" + file.string() +
                   "' not found (from the current directory or " + truth.string() +
                   "); pass --scenario");
}

void PrintStats(const char* name, const ErrorStats& s, const char* unit, double scale = 1.0) {
  std::printf("  %-26s rmse %8.4f  mean %8.4f  median %8.4f  p95 %8.4f  max %8.4f %s\n", name,
              s.rmse * scale, s.mean * scale, s.median * scale, s.p95 * scale, s.max * scale, unit);
}

// What the steps of Evaluate share: the checked arguments, what they read and scored, and the
// report they fill.
struct Evaluation {
  explicit Evaluation(const EvalArgs& a) : args(a) {}

  const EvalArgs& args;
  fs::path run;
  std::vector<fs::path> truth_dirs;
  fs::path truth_dir;  // truth_dirs.front(): its scenario is the world
  Alignment alignment = Alignment::kNone;
  json report;

  fs::path est_path;
  std::vector<io::TrajectoryPoint> estimate;
  std::string frame;  // of the truth: base or lidar
  std::vector<io::TrajectoryPoint> truth;
  // For messages: the truth trajectory, or the first of several runs' and how many more.
  std::string truth_name;
  TrajectoryEvalConfig tconfig;
  TrajectoryEvalResult tr;

  // Empty, and the optionals unset, with --no-map.
  MapCloud map;
  std::vector<ClosestTriangle> closest;  // per map point
  std::optional<SurfaceEvalResult> surface;
  std::optional<DynamicPointsResult> dynamic;  // unset without every run's actors.csv
};

// The checks that need no file read; the run and the truths in the report's inputs.
Evaluation CheckArgs(const EvalArgs& args) {
  Evaluation e(args);
  e.run = args.run_dir;
  if (!fs::is_directory(e.run)) throw InputError(e.run.string() + ": no such run directory");
  if (args.truth_dirs.empty()) throw InputError("--truth DIR is required");
  e.truth_dirs.assign(args.truth_dirs.begin(), args.truth_dirs.end());
  for (const auto& dir : e.truth_dirs)
    if (!fs::is_directory(dir / "ground_truth"))
      throw InputError(dir.string() +
                       ": not a simulator output (no ground_truth/; the directory of navgraph "
                       "sim --out)");
  e.truth_dir = e.truth_dirs.front();
  const auto alignment = ParseAlignment(args.align);
  if (!alignment) throw InputError("--align " + args.align + ": expected none, se3 or first");
  e.alignment = *alignment;
  if (args.truth_frame != "base" && args.truth_frame != "lidar" && args.truth_frame != "auto")
    throw InputError("--truth-frame " + args.truth_frame + ": expected base, lidar or auto");

  json& inputs = e.report["inputs"];
  inputs["run_dir"] = fs::absolute(e.run).string();
  inputs["truth_dir"] = fs::absolute(e.truth_dir).string();
  if (e.truth_dirs.size() > 1) {
    json all = json::array();
    for (const auto& dir : e.truth_dirs) all.push_back(fs::absolute(dir).string());
    inputs["truth_dirs"] = all;
  }
  return e;
}

// The estimated trajectory: --trajectory, else RUN/trajectory.tum.
void ReadEstimate(Evaluation* e) {
  e->est_path =
      e->args.trajectory.empty() ? e->run / "trajectory.tum" : fs::path(e->args.trajectory);
  if (!fs::exists(e->est_path))
    throw InputError(e->est_path.string() + ": no such trajectory (pass --trajectory FILE)");
  e->estimate = io::ReadTum(e->est_path);
  if (e->estimate.empty()) throw InputError(e->est_path.string() + ": the trajectory has no poses");
}

// One truth trajectory (ground_truth/<name>), or the truths of several runs joined in time
// order; *run_starts gets the stamps where a new run starts a new stretch of the trajectory
// (no RPE pair or segment spans two runs).
std::vector<io::TrajectoryPoint> ReadTruth(const std::vector<fs::path>& truth_dirs,
                                           const char* name, std::vector<int64_t>* run_starts) {
  std::vector<std::pair<int64_t, int64_t>> spans;
  std::vector<io::TrajectoryPoint> all;
  for (const auto& dir : truth_dirs) {
    std::vector<io::TrajectoryPoint> one = io::ReadTum(dir / "ground_truth" / name);
    if (one.empty())
      throw InputError((dir / "ground_truth" / name).string() + ": the trajectory has no poses");
    spans.emplace_back(one.front().stamp_ns, one.back().stamp_ns);
    all.insert(all.end(), one.begin(), one.end());
  }
  std::vector<size_t> order(spans.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return spans[a] < spans[b]; });
  run_starts->clear();
  for (size_t k = 1; k < order.size(); ++k) {
    if (spans[order[k]].first <= spans[order[k - 1]].second)
      throw InputError(truth_dirs[order[k - 1]].string() + " and " + truth_dirs[order[k]].string() +
                       ": the runs overlap in time (a merged map's runs must not)");
    run_starts->push_back(spans[order[k]].first);
  }
  std::stable_sort(all.begin(), all.end(),
                   [](const io::TrajectoryPoint& a, const io::TrajectoryPoint& b) {
                     return a.stamp_ns < b.stamp_ns;
                   });
  return all;
}

// The truth to score against — --truth-frame's, or for auto the one nearer the estimate at
// its first associated stamp — and the association settings; both in the report's inputs.
void ChooseTruth(Evaluation* e) {
  const fs::path base_path = e->truth_dir / "ground_truth" / "trajectory.tum";
  const fs::path lidar_path = e->truth_dir / "ground_truth" / "lidar.tum";
  std::vector<int64_t> run_starts;
  e->frame = e->args.truth_frame;
  TrajectoryEvalConfig& tconfig = e->tconfig;
  tconfig.alignment = e->alignment;
  tconfig.max_time_difference = e->args.max_time_difference;
  if (const std::string error = Validate(tconfig); !error.empty()) throw InputError(error);
  if (e->frame == "auto") {
    // The ground truth whose pose at the estimate's first associated stamp is nearer.
    const auto base = ReadTruth(e->truth_dirs, "trajectory.tum", &run_starts),
               lidar = ReadTruth(e->truth_dirs, "lidar.tum", &run_starts);
    double d_base = INFINITY, d_lidar = INFINITY;
    for (const auto& p : e->estimate) {
      const auto b = TruthAt(base, p.stamp_ns, tconfig), l = TruthAt(lidar, p.stamp_ns, tconfig);
      if (!b || !l) continue;
      d_base = (b->position - p.position).norm();
      d_lidar = (l->position - p.position).norm();
      break;
    }
    e->frame = d_lidar < d_base ? "lidar" : "base";
    e->truth = e->frame == "lidar" ? lidar : base;
  } else {
    e->truth =
        ReadTruth(e->truth_dirs, e->frame == "lidar" ? "lidar.tum" : "trajectory.tum", &run_starts);
  }
  const fs::path truth_path = e->frame == "lidar" ? lidar_path : base_path;
  e->truth_name = e->truth_dirs.size() == 1
                      ? truth_path.string()
                      : truth_path.string() + " and the " +
                            std::to_string(e->truth_dirs.size() - 1) + " other runs' truths";
  if (e->truth.empty()) throw InputError(truth_path.string() + ": the trajectory has no poses");
  json& inputs = e->report["inputs"];
  inputs["trajectory"] = fs::absolute(e->est_path).string();
  inputs["truth_trajectory"] = fs::absolute(truth_path).string();
  inputs["truth_frame"] = e->frame;
  inputs["align"] = AlignmentName(e->alignment);
  inputs["max_time_difference_s"] = tconfig.max_time_difference;
  inputs["interpolate"] = tconfig.interpolate;
  inputs["max_interpolation_gap_s"] = tconfig.max_interpolation_gap;
  tconfig.run_starts_ns = run_starts;
}

json TrajectoryJson(const TrajectoryEvalResult& tr) {
  json j;
  j["estimate_poses"] = tr.estimate_poses;
  j["truth_poses"] = tr.truth_poses;
  j["associated"] = tr.associated;
  j["interpolated"] = tr.interpolated;
  j["unmatched"] = tr.unmatched;
  j["duration_s"] = tr.duration;
  j["truth_path_length_m"] = tr.truth_path_length;
  j["matched_path_length_m"] = tr.matched_path_length;
  j["alignment"] = PoseJson(tr.alignment_transform);
  j["alignment_degenerate"] = tr.alignment_degenerate;
  j["ate_translation_m"] = StatsJson(tr.ate_translation);
  j["ate_rmse_percent_of_path"] = tr.ate_rmse_percent;
  j["ate_rotation_deg"] = StatsJson(tr.ate_rotation);
  j["lost"] = {{"threshold_m", tr.lost_threshold},
               {"seconds", tr.lost_seconds},
               {"longest_seconds", tr.longest_lost_seconds}};
  j["rpe_per_frame_translation_m"] = StatsJson(tr.rpe_translation);
  j["rpe_per_frame_rotation_deg"] = StatsJson(tr.rpe_rotation);
  json segs = json::array();
  for (const auto& s : tr.rpe_segments)
    segs.push_back({{"distance_m", s.distance},
                    {"segments", s.segments},
                    {"translation_percent", s.segments ? json(s.translation_percent) : json()},
                    {"rotation_deg_per_m", s.segments ? json(s.rotation_deg_per_m) : json()},
                    {"translation_m", StatsJson(s.translation)}});
  j["rpe_segments"] = segs;
  return j;
}

// ATE and RPE of the estimate against the truth: the report's "trajectory".
void ScoreTrajectory(Evaluation* e) {
  const auto t_traj = std::chrono::steady_clock::now();
  e->tr = EvaluateTrajectory(e->estimate, e->truth, e->tconfig);
  if (!e->tr.ok)
    throw InputError(e->est_path.string() + " against " + e->truth_name + ": " + e->tr.message);
  e->report["trajectory"] = TrajectoryJson(e->tr);
  e->report["timing_s"]["trajectory"] = Since(t_traj);
}

// The map: --map, else the one in RUN. It is in the estimate's frame: --align moves it with
// the trajectory.
void ReadMap(Evaluation* e) {
  const auto t_map = std::chrono::steady_clock::now();
  const fs::path map_path = e->args.map.empty() ? FindMap(e->run) : fs::path(e->args.map);
  try {
    e->map = ReadMapCloud(map_path);
  } catch (const std::runtime_error& error) {
    throw InputError(error.what());
  }
  if (e->map.points.empty())
    throw InputError(map_path.string() + ": the map has no (finite) points");
  json& inputs = e->report["inputs"];
  if (e->alignment != Alignment::kNone) {
    const Eigen::Isometry3f t = e->tr.alignment_transform.cast<float>();
    for (auto& p : e->map.points) p = t * p;
    inputs["map_aligned"] = true;
  }
  json files = json::array();
  for (const auto& f : e->map.files) files.push_back(fs::absolute(f).string());
  inputs["map"] = fs::absolute(map_path).string();
  inputs["map_files"] = files;
  e->report["timing_s"]["read_map"] = Since(t_map);
}

// The world of the truth's scenario (--scenario, else the one in summary.json). The Simulator
// builds it exactly as the run that made the truth did (same description, same mesh config);
// its static mesh has no pedestrians or moving cars.
std::unique_ptr<const sim::Simulator> BuildWorld(Evaluation* e) {
  const auto t_world = std::chrono::steady_clock::now();
  const fs::path scenario_path =
      e->args.scenario.empty() ? FindScenario(e->truth_dir) : fs::path(e->args.scenario);
  if (!e->args.quiet)
    std::fprintf(stderr, "eval: building the world of %s ...\n", scenario_path.c_str());
  sim::Scenario scenario;
  try {
    scenario = sim::LoadScenario(scenario_path.string());
  } catch (const std::exception& error) {
    throw InputError(error.what());
  }
  auto simulator = std::make_unique<const sim::Simulator>(scenario);
  json& inputs = e->report["inputs"];
  inputs["scenario"] = fs::absolute(scenario_path).string();
  inputs["scenario_name"] = scenario.name;
  inputs["world_triangles"] = simulator->mesh().size();
  e->report["timing_s"]["build_world"] = Since(t_world);
  return simulator;
}

json SurfaceJson(const MapCloud& map, const SurfaceEvalResult& surface) {
  json j;
  j["points"] = map.points.size();
  j["non_finite_dropped"] = map.non_finite;
  j["on_surface"] = surface.on_surface;
  j["off_surface"] = surface.off_surface;
  j["off_surface_share"] = surface.off_surface_share;
  j["surface_distance_m"] = StatsJson(surface.distance);
  json within = json::array();
  for (const auto& w : surface.within)
    within.push_back({{"distance_m", w.distance},
                      {"share_of_on_surface", w.of_on_surface},
                      {"share_of_all", w.of_all}});
  j["within"] = within;
  json classes = json::array();
  for (const auto& c : surface.per_class)
    classes.push_back(
        {{"label", c.label}, {"name", c.name}, {"distance_m", StatsJson(c.distance)}});
  j["per_class"] = classes;
  return j;
}

// The distance of every map point from the world's surface: the report's "map".
void ScoreSurface(const sim::WorldMesh& mesh, Evaluation* e) {
  const auto t_query = std::chrono::steady_clock::now();
  SurfaceEvalConfig sconfig;
  sconfig.off_surface_distance = e->args.off_surface;
  if (const std::string error = Validate(sconfig); !error.empty()) throw InputError(error);
  const SurfaceDistance index(mesh.vertices, mesh.triangles);
  e->closest.resize(e->map.points.size());
  // The reach of the query covers the dynamic points' test too (min_surface_distance).
  index.Query(e->map.points, sconfig.off_surface_distance, e->closest);
  e->surface = SummariseSurfaceDistances(e->closest, mesh.label, 0, sconfig);
  e->report["timing_s"]["surface_distance"] = Since(t_query);
  e->report["inputs"]["off_surface_distance_m"] = sconfig.off_surface_distance;
  e->report["map"] = SurfaceJson(e->map, *e->surface);
}

json DynamicPointsJson(const DynamicPointsConfig& dconfig, const DynamicPointsResult& dynamic) {
  json d;
  d["definition"] =
      "map points inside an actor's box (footprint width x max(width, pedestrian_depth), "
      "cars width x car_length_ratio*width, base_z..base_z+height, all grown by margin) at "
      "any recorded time, and farther than min_surface_distance from the static world";
  d["margin_m"] = dconfig.margin;
  d["min_surface_distance_m"] = dconfig.min_surface_distance;
  d["pedestrian_depth_m"] = dconfig.pedestrian_depth;
  d["car_length_ratio"] = dconfig.car_length_ratio;
  d["candidates"] = dynamic.candidates;
  d["pedestrian_points"] = dynamic.pedestrian_points;
  d["pedestrian_share"] = dynamic.pedestrian_share;
  d["pedestrians_with_points"] = dynamic.pedestrians_hit;
  d["pedestrians_in_truth"] = dynamic.pedestrians_in_truth;
  d["car_points"] = dynamic.car_points;
  d["car_share"] = dynamic.car_share;
  d["cars_with_points"] = dynamic.cars_hit;
  d["cars_in_truth"] = dynamic.cars_in_truth;
  return d;
}

// The map points the pedestrians and cars of every run's actors.csv left: the report's
// "dynamic_points", null when a run has no actors.csv.
void CountDynamicPoints(Evaluation* e) {
  fs::path actors_path = e->truth_dir / "ground_truth" / "actors.csv";
  bool have_actors = true;
  for (const auto& dir : e->truth_dirs) {
    if (!fs::exists(dir / "ground_truth" / "actors.csv")) {
      have_actors = false;
      actors_path = dir / "ground_truth" / "actors.csv";  // the one that is missing
      break;
    }
  }
  if (!have_actors) {
    e->report["dynamic_points"] = nullptr;
    if (!e->args.quiet)
      std::fprintf(stderr, "eval: %s: not found; pedestrian points not counted\n",
                   actors_path.c_str());
    return;
  }
  const auto t_dyn = std::chrono::steady_clock::now();
  // Every run's actors; ids made unique across runs (their crowds are different people).
  std::vector<ActorSample> actors;
  for (size_t r = 0; r < e->truth_dirs.size(); ++r) {
    auto one = ReadActorsCsv(e->truth_dirs[r] / "ground_truth" / "actors.csv");
    for (auto& a : one) a.id += uint32_t(r) * 1'000'000u;
    actors.insert(actors.end(), one.begin(), one.end());
  }
  std::vector<float> dist(e->closest.size());
  for (size_t i = 0; i < e->closest.size(); ++i) dist[i] = e->closest[i].distance;
  const DynamicPointsConfig dconfig;
  e->dynamic = FindDynamicPoints(e->map.points, dist, actors, dconfig);
  e->report["timing_s"]["dynamic_points"] = Since(t_dyn);
  e->report["inputs"]["actors"] = fs::absolute(actors_path).string();
  e->report["dynamic_points"] = DynamicPointsJson(dconfig, *e->dynamic);
}

// The top-down picture (--png), drawn in the truth's frame: the estimate moved by the
// alignment, as the map was. false: it could not be written (the message is printed).
bool WritePicture(const Evaluation& e) {
  RenderConfig rc;
  rc.title = "navgraph eval: " + e.run.filename().string();
  RenderLayers layers;
  if (e.dynamic) layers.flagged = e.dynamic->pedestrian_indices;
  std::vector<io::TrajectoryPoint> aligned = e.estimate;
  for (auto& p : aligned)
    p = io::TrajectoryPoint::FromPose(p.stamp_ns, e.tr.alignment_transform * p.pose());
  try {
    RenderMapTopDown(e.args.png, e.map.points, aligned, e.truth, rc, layers);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "navgraph eval: %s\n", error.what());
    return false;
  }
  return true;
}

// The table on stdout.
void PrintTable(const Evaluation& e, const fs::path& report_path) {
  const TrajectoryEvalResult& tr = e.tr;
  std::printf("navgraph eval: %s against %s (%s frame, align %s)\n", e.est_path.c_str(),
              e.truth_name.c_str(), e.frame.c_str(), AlignmentName(e.alignment));
  std::printf(
      "trajectory: %zu poses, %zu associated (%zu interpolated), %zu unmatched; "
      "%.1f s, truth path %.1f m (matched %.1f m)\n",
      tr.estimate_poses, tr.associated, tr.interpolated, tr.unmatched, tr.duration,
      tr.truth_path_length, tr.matched_path_length);
  PrintStats("ATE translation [m]", tr.ate_translation, "m");
  std::printf("  %-26s %.3f %% of the path\n", "ATE rmse", tr.ate_rmse_percent);
  PrintStats("ATE rotation [deg]", tr.ate_rotation, "deg");
  PrintStats("RPE per frame [m]", tr.rpe_translation, "m");
  PrintStats("RPE per frame [deg]", tr.rpe_rotation, "deg");
  for (const auto& s : tr.rpe_segments) {
    if (s.segments == 0) {
      std::printf("  RPE over %6.0f m            (trajectory shorter)\n", s.distance);
    } else {
      std::printf("  RPE over %6.0f m            %8.3f %%  %8.5f deg/m  (%zu segments)\n",
                  s.distance, s.translation_percent, s.rotation_deg_per_m, s.segments);
    }
  }
  if (e.surface) {
    const SurfaceEvalResult& surface = *e.surface;
    std::printf("map: %zu points, %zu on-surface, %zu off-surface (> %.2f m, %.2f %%)\n",
                e.map.points.size(), surface.on_surface, surface.off_surface, e.args.off_surface,
                100.0 * surface.off_surface_share);
    PrintStats("surface distance [m]", surface.distance, "m");
    for (const auto& w : surface.within)
      std::printf("  within %.2f m               %6.2f %% of on-surface, %6.2f %% of all\n",
                  w.distance, 100.0 * w.of_on_surface, 100.0 * w.of_all);
    for (const auto& c : surface.per_class)
      std::printf("    %-12s %9zu pts  rmse %7.4f  median %7.4f  p95 %7.4f m\n", c.name.c_str(),
                  c.distance.count, c.distance.rmse, c.distance.median, c.distance.p95);
  }
  if (e.dynamic)
    std::printf(
        "dynamic points: %zu pedestrian (%.4f %%, from %zu of %zu pedestrians), %zu car "
        "(%.4f %%, %zu of %zu cars)\n",
        e.dynamic->pedestrian_points, 100.0 * e.dynamic->pedestrian_share,
        e.dynamic->pedestrians_hit, e.dynamic->pedestrians_in_truth, e.dynamic->car_points,
        100.0 * e.dynamic->car_share, e.dynamic->cars_hit, e.dynamic->cars_in_truth);
  std::printf("report: %s%s%s\n", report_path.c_str(),
              e.args.png.empty() ? "" : ", picture: ", e.args.png.c_str());
}

int Evaluate(const EvalArgs& args) {
  const auto t_start = std::chrono::steady_clock::now();
  Evaluation e = CheckArgs(args);
  ReadEstimate(&e);
  ChooseTruth(&e);
  ScoreTrajectory(&e);
  if (!args.no_map) {
    ReadMap(&e);
    const std::unique_ptr<const sim::Simulator> world = BuildWorld(&e);
    ScoreSurface(world->mesh(), &e);
    CountDynamicPoints(&e);
  }
  e.report["timing_s"]["total"] = Since(t_start);

  const fs::path report_path = args.report.empty() ? e.run / "eval.json" : fs::path(args.report);
  if (!WriteJsonFile(report_path, e.report)) {
    std::fprintf(stderr, "navgraph eval: %s: cannot write the report\n", report_path.c_str());
    return kOutputFailed;
  }
  if (!args.png.empty() && !WritePicture(e)) return kOutputFailed;
  if (!args.quiet) PrintTable(e, report_path);
  return kOk;
}

}  // namespace

int RunEval(const EvalArgs& args) {
  try {
    return Evaluate(args);
  } catch (const std::exception& e) {
    // Input problems (files, formats, the scenario) and anything else the libraries throw
    // name their file or key; all are the user's inputs.
    std::fprintf(stderr, "navgraph eval: %s\n", e.what());
    return kUsage;
  }
}

namespace {

cli::CommandAction SetupEval(CLI::App& cmd) {
  auto args = std::make_shared<EvalArgs>();
  cmd.add_option("run", args->run_dir, "Mapping run directory (map, trajectory.tum)")->required();
  cmd.add_option("--truth", args->truth_dirs,
                 "Simulator output directory (navgraph sim --out); several for a merged map "
                 "(navgraph merge) of several runs")
      ->required();
  cmd.add_option("--map", args->map,
                 "Map: PCD/PLY file or directory of tiles (default RUN/map.pcd, map.ply, "
                 "map_tiles/)");
  cmd.add_flag("--no-map", args->no_map, "Trajectory metrics only");
  cmd.add_option("--trajectory", args->trajectory,
                 "Estimated trajectory, TUM (default RUN/trajectory.tum)");
  cmd.add_option("--truth-frame", args->truth_frame,
                 "Compare with the base (trajectory.tum), the lidar (lidar.tum) or auto")
      ->check(CLI::IsMember({"base", "lidar", "auto"}));
  cmd.add_option("--scenario", args->scenario,
                 "Scenario YAML of the world (default: from TRUTH/summary.json)");
  cmd.add_option("--align", args->align, "Alignment: none (default), se3 or first")
      ->check(CLI::IsMember({"none", "se3", "first"}));
  cmd.add_option("--max-time-difference", args->max_time_difference,
                 "Association tolerance [s] (default 0.01)");
  cmd.add_option("--off-surface", args->off_surface,
                 "Points farther from the world are off-surface [m] (default 1)");
  cmd.add_option("--report", args->report, "JSON report (default RUN/eval.json)");
  cmd.add_option("--png", args->png, "Top-down picture of the map and trajectories");
  cmd.add_flag("-q,--quiet", args->quiet, "No table and no progress");

  return [args](const cli::CommandContext&) { return RunEval(*args); };
}

}  // namespace

cli::CommandSpec EvalCommand() {
  return {"eval",
          "Score a mapping run against the simulator's ground truth: ATE/RPE, map-to-surface "
          "error, pedestrian points left in the map (docs/mapping-eval.md)",
          SetupEval};
}

}  // namespace navgraph::cli
