// The mapper on a simulated log, library only: each revolution deskewed as the graph does,
// the pedestrians' points taken out by the truth labels (a perfect human remover) or kept,
// and an odometry made from the truth with a chosen drift (scale error and heading drift
// per metre), so that the mapper's own errors can be told apart from the perception's.
//   build/tools/mapping_mapper_replay out/default/sim --duration 300 --out /tmp/mapper
// Prints the per-keyframe costs and the trajectory's errors against the truth.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "io/tum.hpp"
#include "mapping/eval/trajectory_eval.hpp"
#include "mapping/mapper.hpp"
#include "perception/training/labelled_scans.hpp"

using namespace navgraph;

int main(int argc, char** argv) {
  CLI::App app{"The mapper alone on a simulated log"};
  std::string sim_dir, out_dir;
  double duration = 0, scale_error = 0.0, yaw_drift_deg_per_m = 0.0;
  bool keep_people = false, no_icp = false, no_loops = false, no_carve = false;
  bool point_to_point = false, no_deskew = false;
  double icp_voxel = 0.25, keyframe_distance = 2.0;
  std::string kernel = "gm";
  app.add_option("sim", sim_dir, "Directory of navgraph sim's output")->required();
  app.add_option("--duration", duration, "Seconds of the log (0 = all)");
  app.add_option("--scale-error", scale_error, "Odometry distance scale error (0.01 = 1 %)");
  app.add_option("--yaw-drift", yaw_drift_deg_per_m, "Odometry heading drift [deg/m]");
  app.add_flag("--keep-people", keep_people, "Keep the pedestrians' points");
  app.add_flag("--no-icp", no_icp, "Odometry edges only");
  app.add_flag("--no-loops", no_loops, "No loop closure");
  app.add_flag("--no-carve", no_carve, "No revisit update of the map");
  app.add_flag("--point-to-point", point_to_point, "Point-to-point ICP");
  app.add_flag("--no-deskew", no_deskew, "Do not motion-compensate the revolutions");
  app.add_option("--icp-voxel", icp_voxel, "ICP downsampling voxel [m]");
  app.add_option("--keyframe-distance", keyframe_distance, "Keyframe spacing [m]");
  app.add_option("--kernel", kernel, "ICP kernel: none, huber, cauchy, gm, tukey");
  app.add_option("--out", out_dir, "Write trajectory.tum and the map here");
  CLI11_PARSE(app, argc, argv);

  mapping::MapperConfig config;
  config.use_icp = !no_icp;
  config.loops.enabled = !no_loops;
  config.map.map.carve = !no_carve;
  if (point_to_point) config.icp_edges.icp.metric = mapping::IcpMetric::kPointToPoint;
  config.icp_edges.cloud.voxel_size = icp_voxel;
  config.keyframes.min_distance = keyframe_distance;
  using K = mapping::IcpKernel;
  config.icp_edges.icp.kernel = kernel == "none"     ? K::kNone
                                : kernel == "huber"  ? K::kHuber
                                : kernel == "cauchy" ? K::kCauchy
                                : kernel == "tukey"  ? K::kTukey
                                                     : K::kGemanMcClure;
  mapping::Mapper mapper(config);
  perception::LabelledScanConfig scans;
  scans.deskew = !no_deskew;
  std::vector<io::TrajectoryPoint> truth;
  Eigen::Isometry3d odometry = Eigen::Isometry3d::Identity(), last_truth;
  bool first = true;
  int64_t start = 0;
  std::vector<double> keyframe_ms;
  std::vector<msgs::Point> cloud;
  const auto t0 = std::chrono::steady_clock::now();
  perception::ReadLabelledScans(
      std::filesystem::path(sim_dir) / "sensors.mcap", scans, [&](perception::LabelledScan& s) {
        if (!s.has_pose) return true;
        if (first) start = s.cloud.header.stamp_ns;
        if (duration > 0 && double(s.cloud.header.stamp_ns - start) * 1e-9 > duration) return false;
        const Eigen::Isometry3d t = s.sensor_to_world;
        if (first) {
          odometry = t;
          first = false;
        } else {
          Eigen::Isometry3d delta = last_truth.inverse() * t;
          const double d = delta.translation().norm();
          delta.translation() *= 1.0 + scale_error;
          delta.rotate(
              Eigen::AngleAxisd(yaw_drift_deg_per_m * M_PI / 180 * d, Eigen::Vector3d::UnitZ()));
          odometry = odometry * delta;
        }
        last_truth = t;
        cloud.clear();
        for (size_t i = 0; i < s.cloud.points.size(); ++i) {
          if (!keep_people && s.labels[i] == uint16_t(msgs::PointLabel::kPedestrian)) continue;
          cloud.push_back(s.cloud.points[i]);
        }
        const auto k0 = std::chrono::steady_clock::now();
        const auto step = mapper.Add(s.cloud.header.stamp_ns, odometry, cloud);
        if (step.keyframe) {
          keyframe_ms.push_back(
              std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - k0)
                  .count());
          truth.push_back(io::TrajectoryPoint::FromPose(s.cloud.header.stamp_ns, t));
        }
        return true;
      });
  const auto f0 = std::chrono::steady_clock::now();
  mapper.Finish();
  const double finish_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count();
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<io::TrajectoryPoint> estimate;
  // The map frame starts at the first keyframe's odometry = the truth's sensor pose.
  for (const auto& k : mapper.Trajectory())
    estimate.push_back(io::TrajectoryPoint::FromPose(k.stamp_ns, k.pose));
  std::sort(keyframe_ms.begin(), keyframe_ms.end());
  const auto& st = mapper.stats();
  std::printf(
      "revolutions %d keyframes %d icp edges %d odometry-only %d loops %d/%d (rejected %d)\n",
      st.revolutions, st.keyframes, st.icp_edges, st.odometry_only, st.loops_added,
      st.loop_candidates, st.loops_rejected);
  std::printf(
      "per keyframe [ms]: median %.1f p95 %.1f max %.1f; totals [s]: icp %.1f loops %.1f "
      "optimize %.2f map %.1f finish %.1f all %.1f\n",
      keyframe_ms[keyframe_ms.size() / 2], keyframe_ms[keyframe_ms.size() * 95 / 100],
      keyframe_ms.back(), st.icp_seconds, st.loop_seconds, st.optimize_seconds, st.map_seconds,
      finish_s, total_s);
  mapping::TrajectoryEvalConfig eval;
  const auto r = mapping::EvaluateTrajectory(estimate, truth, eval);
  std::printf("ATE rmse %.3f m (%.3f %% of %.1f m), max %.3f m; rotation rmse %.3f deg\n",
              r.ate_translation.rmse, r.ate_rmse_percent, r.matched_path_length,
              r.ate_translation.max, r.ate_rotation.rmse);
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    io::WriteTum(std::filesystem::path(out_dir) / "lidar_trajectory.tum", estimate);
    mapper.map_builder().Write(std::filesystem::path(out_dir) / "map");
  }
  return 0;
}
