// A map of a simulated log built from its scans posed by the ground truth — the best map a
// mapping run could make from these scans — and the sensor's true trajectory, as a mapping
// run writes them (map.pcd, trajectory.tum). `navgraph eval` on it measures what the scans
// themselves leave: range noise, the deskew from odometry, and the people, who are in the
// scans (--drop-pedestrians takes the points labelled pedestrian out: a perfect human
// remover). docs/mapping-eval.md, "Example".
//
//   build/tools/mapping_truth_map /tmp/small/sensors.mcap --out /tmp/small_run [--voxel 0.05]
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unordered_map>
#include <vector>

#include "io/cloud_io.hpp"
#include "io/tum.hpp"
#include "navgraph/msgs/messages.hpp"
#include "perception/training/labelled_scans.hpp"

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  using namespace navgraph;
  CLI::App app("Truth-posed map and trajectory of a simulated log");
  std::string log, out;
  double voxel = 0.05;
  bool drop_pedestrians = false;
  int every = 1;
  app.add_option("log", log, "sensors.mcap of navgraph sim")->required();
  app.add_option("--out", out, "Output directory (map.pcd, trajectory.tum)")->required();
  app.add_option("--voxel", voxel, "Keep one point per voxel of this edge [m] (0 = all)");
  app.add_option("--every", every, "Use every n-th revolution");
  app.add_flag("--drop-pedestrians", drop_pedestrians, "Leave out points labelled pedestrian");
  CLI11_PARSE(app, argc, argv);

  fs::create_directories(out);
  perception::LabelledScanConfig config;
  config.every = every;
  std::vector<msgs::Point> map;
  std::vector<io::TrajectoryPoint> trajectory;
  std::unordered_map<uint64_t, char> voxels;
  const auto key = [&](const Eigen::Vector3d& p) {
    const auto c = [&](double v) {
      return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v / voxel)) + (1 << 20)) &
             0x1FFFFF;
    };
    return (c(p.x()) << 42) | (c(p.y()) << 21) | c(p.z());
  };
  try {
    const auto stats = perception::ReadLabelledScans(log, config, [&](perception::LabelledScan& s) {
      if (!s.has_pose) return true;
      trajectory.push_back(
          io::TrajectoryPoint::FromPose(s.cloud.header.stamp_ns, s.sensor_to_world));
      for (size_t i = 0; i < s.cloud.points.size(); ++i) {
        const msgs::Point& p = s.cloud.points[i];
        if (!std::isfinite(p.x)) continue;
        if (drop_pedestrians && s.labels[i] == uint16_t(msgs::PointLabel::kPedestrian)) continue;
        const Eigen::Vector3d w = s.sensor_to_world * Eigen::Vector3d(p.x, p.y, p.z);
        if (voxel > 0 && !voxels.emplace(key(w), 1).second) continue;
        msgs::Point q = p;
        q.x = static_cast<float>(w.x());
        q.y = static_cast<float>(w.y());
        q.z = static_cast<float>(w.z());
        q.label = s.labels[i];
        map.push_back(q);
      }
      return true;
    });
    io::WritePcd(fs::path(out) / "map.pcd", map);
    io::WriteTum(fs::path(out) / "trajectory.tum", trajectory,
                 "truth-posed sensor (velodyne) poses, one per revolution; " + log);
    std::printf("%llu revolutions, %zu poses, %zu map points -> %s\n",
                static_cast<unsigned long long>(stats.delivered), trajectory.size(), map.size(),
                out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mapping_truth_map: %s\n", e.what());
    return 1;
  }
  return 0;
}
