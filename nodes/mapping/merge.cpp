#include "mapping/merge.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "mapping/mapper.hpp"
#include "mapping/pose_graph_io.hpp"
#include "mapping/voxel_grid.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::mapping {
namespace {

namespace fs = std::filesystem;

Eigen::Isometry3d Orthonormalized(const Eigen::Isometry3d& t) {
  Eigen::Isometry3d out = t;
  out.linear() = Eigen::Quaterniond(t.rotation()).normalized().toRotationMatrix();
  return out;
}

// The keyframes [first, end) at their poses as one cloud, downsampled to `voxel` [m]
// (in chunks, so that a long run never holds all its points at once).
std::vector<Eigen::Vector3f> MapPoints(const std::vector<MapBuilder::Keyframe>& keyframes,
                                       size_t first, size_t end, const Eigen::Isometry3d& frame,
                                       double voxel) {
  std::vector<Eigen::Vector3f> out;
  const auto compact = [&] {
    const std::vector<Eigen::Vector3d> d = VoxelDownsample(out, voxel);
    out.clear();
    for (const auto& p : d) out.push_back(p.cast<float>());
  };
  size_t since_compact = 0;
  for (size_t k = first; k < end; ++k) {
    const Eigen::Isometry3d t = frame * keyframes[k].pose;
    const Eigen::Matrix3f r = t.rotation().cast<float>();
    const Eigen::Vector3f o = t.translation().cast<float>();
    for (const auto& p : keyframes[k].cloud) out.push_back(r * Eigen::Vector3f(p.x, p.y, p.z) + o);
    since_compact += keyframes[k].cloud.size();
    if (since_compact > (size_t(4) << 20)) {
      compact();
      since_compact = 0;
    }
  }
  compact();
  return out;
}

std::string Describe(const IcpResult& r) {
  std::ostringstream s;
  s << ToString(r.status) << ", fitness " << r.fitness << ", rmse " << r.inlier_rmse << " m";
  return s.str();
}

}  // namespace

MapRun ReadMapRun(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw std::runtime_error(dir.string() + ": no such run directory");
  MapRun run;
  run.name =
      dir.filename().empty() ? dir.parent_path().filename().string() : dir.filename().string();
  const fs::path g2o = dir / "pose_graph.g2o";
  if (!fs::exists(g2o))
    throw std::runtime_error(g2o.string() + ": not found (is " + dir.string() +
                             " a mapping run's output?)");
  G2oFile file = ReadG2o(g2o.string());
  if (file.dimension != 3)
    throw std::runtime_error(g2o.string() + ": a 2D pose graph; a mapping run's is 3D");
  run.graph = std::move(file.graph3d);
  const fs::path kf_dir = dir / "keyframes";
  if (!fs::exists(kf_dir / "index.txt"))
    throw std::runtime_error(kf_dir.string() +
                             ": no keyframes (mapping.mapper writes them with keyframes: true)");
  run.keyframes = ReadKeyframes(kf_dir);
  if (run.keyframes.keyframes.empty())
    throw std::runtime_error((kf_dir / "index.txt").string() + ": no keyframes");
  for (auto& k : run.keyframes.keyframes) {
    if (k.id > uint64_t(std::numeric_limits<int>::max()) || !run.graph.HasVertex(int(k.id)))
      throw std::runtime_error((kf_dir / "index.txt").string() + ": keyframe " +
                               std::to_string(k.id) + " has no vertex in " + g2o.string());
    k.pose = run.graph.Estimate(int(k.id));
  }
  if (size_t(run.graph.NumVertices()) != run.keyframes.keyframes.size())
    throw std::runtime_error(g2o.string() + ": " + std::to_string(run.graph.NumVertices()) +
                             " vertices for " + std::to_string(run.keyframes.keyframes.size()) +
                             " keyframes in " + (kf_dir / "index.txt").string());
  return run;
}

MergeConfig::MergeConfig() {
  coarse_cloud.voxel_size = 0.6;
  coarse_cloud.normal_radius = 2.0;
  coarse_icp.max_correspondence_distance = 3.0;
  coarse_icp.kernel_scale = 0.5;
  coarse_icp.max_translation_change = 20.0;
  fine_cloud.voxel_size = 0.25;
  fine_icp.max_correspondence_distance = 0.5;
  link_cloud.voxel_size = 0.25;
  link_icp.max_correspondence_distance = 1.0;
}

std::string Validate(const MergeConfig& c) {
  std::ostringstream out;
  base::AppendPrefixed(out, "global.", Validate(c.global));
  base::AppendPrefixed(out, "coarse_cloud.", Validate(c.coarse_cloud));
  base::AppendPrefixed(out, "coarse_icp.", Validate(c.coarse_icp));
  base::AppendPrefixed(out, "fine_cloud.", Validate(c.fine_cloud));
  base::AppendPrefixed(out, "fine_icp.", Validate(c.fine_icp));
  base::AppendPrefixed(out, "link_cloud.", Validate(c.link_cloud));
  base::AppendPrefixed(out, "link_icp.", Validate(c.link_icp));
  base::AppendPrefixed(out, "optimizer.", c.optimizer.Validate());
  if (!(c.map_voxel > 0)) base::AddViolation(out, "map_voxel", c.map_voxel, "map_voxel > 0");
  if (!(c.min_overlap >= 0 && c.min_overlap <= 1))
    base::AddViolation(out, "min_overlap", c.min_overlap, "0 <= min_overlap <= 1");
  if (c.link_every < 1) base::AddViolation(out, "link_every", c.link_every, "link_every >= 1");
  if (!(c.link_radius > 0))
    base::AddViolation(out, "link_radius", c.link_radius, "link_radius > 0");
  if (c.submap_neighbours < 0)
    base::AddViolation(out, "submap_neighbours", c.submap_neighbours, "submap_neighbours >= 0");
  if (!(c.link_min_fitness >= 0 && c.link_min_fitness <= 1))
    base::AddViolation(out, "link_min_fitness", c.link_min_fitness, "0 <= link_min_fitness <= 1");
  if (!(c.link_max_rmse > 0)) base::AddViolation(out, "link_max_rmse", c.link_max_rmse, "> 0");
  if (!(c.link_max_correction > 0))
    base::AddViolation(out, "link_max_correction", c.link_max_correction, "> 0");
  if (!(c.effective_correspondences > 0))
    base::AddViolation(out, "effective_correspondences", c.effective_correspondences, "> 0");
  if (!(c.kernel_delta > 0)) base::AddViolation(out, "kernel_delta", c.kernel_delta, "> 0");
  return out.str();
}

MergeResult MergeRuns(std::vector<MapRun> runs, const MergeConfig& config) {
  if (const std::string e = Validate(config); !e.empty())
    throw std::invalid_argument("MergeConfig: " + e);
  if (runs.empty()) throw std::invalid_argument("MergeRuns: no runs");
  const auto t0 = std::chrono::steady_clock::now();
  MergeResult result;
  PoseGraph3D& graph = result.graph;
  std::vector<MapBuilder::Keyframe>& kfs = result.keyframes.keyframes;
  result.keyframes.mount = runs.front().keyframes.mount;
  std::vector<size_t> run_first;  // merged index of each run's first keyframe

  for (size_t r = 0; r < runs.size(); ++r) {
    MapRun& run = runs[r];
    auto& own = run.keyframes.keyframes;
    if (own.empty()) throw std::runtime_error(run.name + ": no keyframes");
    MergeRunReport report;
    report.name = run.name;
    report.keyframes = int(own.size());
    report.first_id = int(kfs.size());
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();

    if (r > 0) {
      // Steps 1–2: the run's map against the maps placed so far.
      for (size_t k = 0; k < kfs.size(); ++k) kfs[k].pose = graph.Estimate(int(k));
      const std::vector<Eigen::Vector3f> target =
          MapPoints(kfs, 0, kfs.size(), Eigen::Isometry3d::Identity(), config.map_voxel);
      const std::vector<Eigen::Vector3f> source =
          MapPoints(own, 0, own.size(), Eigen::Isometry3d::Identity(), config.map_voxel);
      if (config.global_alignment) {
        report.global = GlobalRegister(target, source, config.global);
        if (!report.global.ok)
          throw std::runtime_error(run.name +
                                   ": cannot align its map to the runs before it by their "
                                   "features: " +
                                   report.global.message);
        t = report.global.t_target_source;
      }
      const PreparedCloud target_coarse(target, config.coarse_cloud, Prepare::kTreeAndNormals);
      const PreparedCloud source_coarse(source, config.coarse_cloud, Prepare::kPointsOnly);
      report.coarse = Align(target_coarse, source_coarse, t, config.coarse_icp);
      if (!report.coarse.usable())
        throw std::runtime_error(run.name + ": the coarse ICP of its map failed (" +
                                 Describe(report.coarse) + ")");
      const PreparedCloud target_fine(target, config.fine_cloud, Prepare::kTreeAndNormals);
      const PreparedCloud source_fine(source, config.fine_cloud, Prepare::kPointsOnly);
      report.fine = Align(target_fine, source_fine, report.coarse.t_target_source, config.fine_icp);
      if (!report.fine.usable() || report.fine.fitness < config.min_overlap) {
        std::ostringstream m;
        m << run.name << ": shares too little territory with the runs before it (fine ICP: "
          << Describe(report.fine) << "; min_overlap " << config.min_overlap << ")";
        throw std::runtime_error(m.str());
      }
      t = report.fine.t_target_source;
    }
    report.t_merged_run = t;

    // The run's keyframes and edges, into the joined graph.
    std::unordered_map<int, int> merged_id;
    run_first.push_back(kfs.size());
    for (size_t k = 0; k < own.size(); ++k) {
      MapBuilder::Keyframe m = std::move(own[k]);  // the run's clouds move into the result
      const int id = int(kfs.size());
      merged_id[int(m.id)] = id;
      m.id = uint64_t(id);
      m.pose = t * m.pose;
      graph.AddVertex(id, m.pose, /*fixed=*/r == 0 && k == 0);
      kfs.push_back(std::move(m));
      result.run_of_keyframe.push_back(int(r));
    }
    for (const auto& e : run.graph.edges()) {
      const auto from = merged_id.find(e.from), to = merged_id.find(e.to);
      if (from == merged_id.end() || to == merged_id.end())
        throw std::runtime_error(run.name + ": edge " + std::to_string(e.from) + " -> " +
                                 std::to_string(e.to) + " names a vertex with no keyframe");
      // Not between consecutive keyframes: a loop edge, whose kernel the g2o file lost.
      const bool loop = std::abs(to->second - from->second) > 1;
      graph.AddEdge(from->second, to->second, e.measurement, e.information,
                    loop ? RobustKernel::Cauchy(config.kernel_delta) : e.kernel);
    }

    if (r > 0) {
      // Step 3: links to the nearest earlier-run keyframes.
      const size_t placed = run_first.back();
      const size_t end = kfs.size();
      const auto run_end = [&](size_t index) {
        return index + 1 < run_first.size() ? run_first[index + 1] : end;
      };
      for (size_t q = placed; q < end; q += size_t(config.link_every)) {
        const Eigen::Vector3d pq = kfs[q].pose.translation();
        size_t c = placed;
        double best = config.link_radius;
        for (size_t i = 0; i < placed; ++i) {
          const double d = (kfs[i].pose.translation() - pq).norm();
          if (d <= best) {
            best = d;
            c = i;
          }
        }
        if (c == placed) continue;
        ++report.links_tried;
        const size_t cr = size_t(result.run_of_keyframe[c]);
        const int n = config.submap_neighbours;
        const int lo = int(run_first[cr]), hi = int(run_end(cr)) - 1;
        const std::vector<msgs::Point> submap =
            KeyframeSubmap(graph, kfs, std::max(lo, int(c) - n), std::min(hi, int(c) + n), int(c));
        const Eigen::Isometry3d guess = kfs[c].pose.inverse() * kfs[q].pose;
        const PreparedCloud target(submap, config.link_cloud, Prepare::kTreeAndNormals);
        const PreparedCloud source(kfs[q].cloud, config.link_cloud, Prepare::kPointsOnly);
        const IcpResult link = Align(target, source, guess, config.link_icp);
        if (!VerifiedMatch(link, guess, config.link_min_fitness, config.link_max_rmse,
                           config.link_max_correction))
          continue;
        graph.AddEdge(int(c), int(q), Orthonormalized(link.t_target_source),
                      IcpEdgeInformation(link, config.effective_correspondences),
                      RobustKernel::Cauchy(config.kernel_delta));
        ++report.links_added;
      }
      if (report.links_added == 0)
        throw std::runtime_error(run.name + ": its map aligns (fine ICP " + Describe(report.fine) +
                                 ") but none of its " + std::to_string(report.links_tried) +
                                 " keyframes near the earlier runs could be linked by ICP");
    }
    // Step 4: the joined graph, optimised with this run in it.
    result.summary = graph.Optimize(config.optimizer);
    if (result.summary.termination == Termination::kLinearSolverFailed ||
        result.summary.termination == Termination::kDiverged ||
        result.summary.termination == Termination::kInvalidOptions)
      throw std::runtime_error(run.name + ": the joined pose graph cannot be optimised (" +
                               ToString(result.summary.termination) + ")");
    result.runs.push_back(std::move(report));
  }
  for (size_t k = 0; k < kfs.size(); ++k) kfs[k].pose = graph.Estimate(int(k));
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

MapBuilder BuildMergedMap(const MergeResult& result, const MapBuilderConfig& config) {
  MapBuilder map(config);
  for (const auto& k : result.keyframes.keyframes)
    map.AddKeyframe(k.id, k.stamp_ns, k.pose, k.cloud);
  map.Update();
  return map;
}

}  // namespace navgraph::mapping
