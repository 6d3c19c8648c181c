// ICP head to head (docs/mapping-icp.md): navgraph's mapping_icp next to PCL's
// IterativeClosestPoint and GeneralizedIterativeClosestPoint and Open3D's point-to-plane
// RegistrationICP, on the real HDL-32E pair (koide3/fast_gicp data, scored against
// small_gicp's T_target_source) and on KITTI 00 pairs 0-1 … 4-5 (scored against the median
// of the methods; the listed poses disagree with every method by ≈0.15 m, see the data
// README).
//
// Same input for every method: both clouds voxel-downsampled once (0.25 m, centroids, not
// timed), the same max correspondence distance (1 m), the same initial guess (identity),
// at most 50 iterations, normals / covariances from the same k = 10 neighbours. Timed per
// method, median of `--runs` runs, from the downsampled clouds to the final pose:
// including each method's KD-tree builds and normal (covariance) estimation. One thread:
// run with OMP_NUM_THREADS=1; the bench also calls omp_set_num_threads(1).
//
// Usage: mapping_icp_bench [--runs N] [--data DIR]

#include <omp.h>
#include <open3d/geometry/KDTreeSearchParam.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/Registration.h>
#include <open3d/pipelines/registration/RobustKernel.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>
#include <open3d/utility/Logging.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "io/cloud_io.hpp"
#include "mapping/icp.hpp"
#include "mapping/voxel_grid.hpp"

namespace {

using navgraph::mapping::Align;
using navgraph::mapping::CloudConfig;
using navgraph::mapping::IcpConfig;
using navgraph::mapping::IcpMetric;
using navgraph::mapping::IcpResult;
using navgraph::mapping::Prepare;
using navgraph::mapping::PreparedCloud;
using Cloud = std::vector<Eigen::Vector3d>;

constexpr double kVoxel = 0.25;
constexpr double kMaxDistance = 1.0;
constexpr int kMaxIterations = 50;
constexpr int kNeighbors = 10;

struct Estimate {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  int iterations = -1;  // -1: the method does not say
  bool converged = true;
};

struct Method {
  std::string name;
  std::function<Estimate(const Cloud& target, const Cloud& source)> run;
};

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

Cloud Downsample(const std::vector<navgraph::msgs::Point>& points, double voxel) {
  const auto v = navgraph::mapping::ToVectors(points);
  return navgraph::mapping::VoxelDownsample(v, voxel);
}

std::vector<Eigen::Vector3f> ToFloat(const Cloud& c) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(c.size());
  for (const auto& p : c) out.push_back(p.cast<float>());
  return out;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const Cloud& c) {
  auto out = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  out->reserve(c.size());
  for (const auto& p : c)
    out->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                 static_cast<float>(p.z())));
  return out;
}

// PCL keeps the iteration count protected.
template <class Base>
struct Exposed : Base {
  int iterations() const { return this->nr_iterations_; }
};

Estimate Ours(const Cloud& target, const Cloud& source, IcpConfig config) {
  CloudConfig cc;
  cc.voxel_size = 0.0;  // already downsampled
  cc.normal_neighbors = kNeighbors;
  config.max_correspondence_distance = kMaxDistance;
  config.max_iterations = kMaxIterations;
  const auto tf = ToFloat(target), sf = ToFloat(source);
  const PreparedCloud t(
      tf, cc,
      config.metric == IcpMetric::kPointToPlane ? Prepare::kTreeAndNormals : Prepare::kTree);
  const PreparedCloud s(sf, cc, Prepare::kPointsOnly);
  const IcpResult r = Align(t, s, Eigen::Isometry3d::Identity(), config);
  return {r.t_target_source, r.iterations, r.converged};
}

// Coarse to fine: 1 m voxels of the 0.25 m clouds first, then the 0.25 m clouds.
Estimate OursCoarseToFine(const Cloud& target, const Cloud& source) {
  CloudConfig coarse;
  coarse.voxel_size = 1.0;
  coarse.normal_neighbors = kNeighbors;
  coarse.normal_radius = 3.0;
  CloudConfig fine;
  fine.voxel_size = 0.0;
  fine.normal_neighbors = kNeighbors;
  IcpConfig c;
  c.max_correspondence_distance = kMaxDistance;
  c.max_iterations = kMaxIterations;
  const auto tf = ToFloat(target), sf = ToFloat(source);
  const IcpResult r1 =
      Align(PreparedCloud(tf, coarse), PreparedCloud(sf, coarse, Prepare::kPointsOnly),
            Eigen::Isometry3d::Identity(), c);
  IcpConfig c2 = c;
  c2.max_correspondence_distance = 0.5;
  const IcpResult r2 = Align(PreparedCloud(tf, fine), PreparedCloud(sf, fine, Prepare::kPointsOnly),
                             r1.t_target_source, c2);
  return {r2.t_target_source, r1.iterations + r2.iterations, r2.converged};
}

Estimate PclIcp(const Cloud& target, const Cloud& source) {
  Exposed<pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>> icp;
  icp.setInputTarget(ToPcl(target));
  icp.setInputSource(ToPcl(source));
  icp.setMaxCorrespondenceDistance(kMaxDistance);
  icp.setMaximumIterations(kMaxIterations);
  icp.setTransformationEpsilon(1e-8);
  icp.setEuclideanFitnessEpsilon(1e-8);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  icp.align(aligned, Eigen::Matrix4f::Identity());
  Estimate e;
  e.t.matrix() = icp.getFinalTransformation().cast<double>();
  e.iterations = icp.iterations();
  e.converged = icp.hasConverged();
  return e;
}

Estimate PclGicp(const Cloud& target, const Cloud& source) {
  Exposed<pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ>> gicp;
  gicp.setInputTarget(ToPcl(target));
  gicp.setInputSource(ToPcl(source));
  gicp.setMaxCorrespondenceDistance(kMaxDistance);
  gicp.setMaximumIterations(kMaxIterations);
  gicp.setCorrespondenceRandomness(kNeighbors);
  gicp.setTransformationEpsilon(1e-8);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  gicp.align(aligned, Eigen::Matrix4f::Identity());
  Estimate e;
  e.t.matrix() = gicp.getFinalTransformation().cast<double>();
  e.iterations = gicp.iterations();
  e.converged = gicp.hasConverged();
  return e;
}

Estimate Open3dPointToPlane(const Cloud& target, const Cloud& source, int max_iterations,
                            bool tukey) {
  namespace reg = open3d::pipelines::registration;
  open3d::geometry::PointCloud t(target), s(source);
  // The same neighbourhood as ours: the 10 nearest within 1 m.
  t.EstimateNormals(open3d::geometry::KDTreeSearchParamHybrid(1.0, kNeighbors));
  const reg::TransformationEstimationPointToPlane plain;
  const reg::TransformationEstimationPointToPlane robust(std::make_shared<reg::TukeyLoss>(0.3));
  const reg::RegistrationResult r =
      reg::RegistrationICP(s, t, kMaxDistance, Eigen::Matrix4d::Identity(),
                           tukey ? static_cast<const reg::TransformationEstimation&>(robust)
                                 : static_cast<const reg::TransformationEstimation&>(plain),
                           reg::ICPConvergenceCriteria(1e-6, 1e-6, max_iterations));
  Estimate e;
  e.t.matrix() = r.transformation_;
  return e;
}

// Open3D does not report its iterations: the least max_iteration that gives the same
// transformation as the full run (not timed).
int Open3dIterations(const Cloud& target, const Cloud& source, bool tukey) {
  const Eigen::Matrix4d full = Open3dPointToPlane(target, source, kMaxIterations, tukey).t.matrix();
  for (int k = 1; k < kMaxIterations; ++k)
    if (Open3dPointToPlane(target, source, k, tukey).t.matrix() == full) return k;
  return kMaxIterations;
}

struct Row {
  std::string method;
  double ms = 0;
  Estimate estimate;
};

std::vector<Row> RunAll(const std::vector<Method>& methods, const Cloud& target,
                        const Cloud& source, int runs) {
  std::vector<Row> rows;
  for (const Method& m : methods) {
    Row row;
    row.method = m.name;
    std::vector<double> times;
    for (int i = 0; i < runs; ++i) {
      const auto a = std::chrono::steady_clock::now();
      row.estimate = m.run(target, source);
      const auto b = std::chrono::steady_clock::now();
      times.push_back(Seconds(a, b) * 1e3);
    }
    row.ms = Median(times);
    if (m.name.rfind("Open3D", 0) == 0)
      row.estimate.iterations =
          Open3dIterations(target, source, m.name.find("Tukey") != std::string::npos);
    rows.push_back(row);
  }
  return rows;
}

double TranslationError(const Eigen::Isometry3d& ref, const Eigen::Isometry3d& t) {
  return (ref.inverse() * t).translation().norm();
}
double RotationErrorDeg(const Eigen::Isometry3d& ref, const Eigen::Isometry3d& t) {
  return Eigen::AngleAxisd((ref.inverse() * t).linear()).angle() * 180.0 / M_PI;
}

Eigen::Isometry3d ReadMatrix(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) in >> m(i / 4, i % 4);
  if (!in) throw std::runtime_error(path + ": expected 16 numbers (a 4x4 matrix)");
  Eigen::Isometry3d t;
  t.matrix() = m;
  return t;
}

// KITTI: poses as 12 values (3×4, row-major) per line, calib "Tr:" the same.
Eigen::Isometry3d Parse12(std::istream& in) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 12; ++i) in >> t.matrix()(i / 4, i % 4);
  return t;
}

// The component-wise median of the translations and of the rotation vectors.
Eigen::Isometry3d MedianPose(const std::vector<Eigen::Isometry3d>& poses) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  Eigen::Vector3d t, w;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> a, b;
    for (const auto& p : poses) {
      a.push_back(p.translation()(k));
      const Eigen::AngleAxisd aa(p.linear());
      b.push_back((aa.angle() * aa.axis())(k));
    }
    t(k) = Median(a);
    w(k) = Median(b);
  }
  out.translation() = t;
  if (w.norm() > 0) out.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  return out;
}

std::string Iter(const Estimate& e) {
  return e.iterations < 0 ? "—" : std::to_string(e.iterations) + (e.converged ? "" : " (nc)");
}

// The neighbour search, alone: nanoflann KD-tree (the library's) next to a voxel hash of
// 1 m cells searched over the 27 cells around the query (the kiss-icp style map).
void NeighbourSearch(const Cloud& target, const Cloud& source, const Eigen::Isometry3d& pose,
                     int runs) {
  CloudConfig cc;
  cc.voxel_size = 0.0;
  const auto tf = ToFloat(target);
  std::vector<double> build_tree, query_tree, build_hash, query_hash;
  size_t found_tree = 0, found_hash = 0;
  std::vector<Eigen::Vector3d> queries;
  for (const auto& p : source) queries.push_back(pose * p);
  for (int r = 0; r < runs; ++r) {
    auto a = std::chrono::steady_clock::now();
    const PreparedCloud t(tf, cc, Prepare::kTree);
    auto b = std::chrono::steady_clock::now();
    found_tree = 0;
    for (const auto& q : queries) found_tree += t.Nearest(q, kMaxDistance) >= 0;
    auto c = std::chrono::steady_clock::now();
    build_tree.push_back(Seconds(a, b) * 1e3);
    query_tree.push_back(Seconds(b, c) * 1e3);

    a = std::chrono::steady_clock::now();
    struct KeyHash {
      size_t operator()(const Eigen::Vector3i& k) const {
        return static_cast<size_t>(static_cast<uint32_t>(k.x()) * 73856093u ^
                                   static_cast<uint32_t>(k.y()) * 19349663u ^
                                   static_cast<uint32_t>(k.z()) * 83492791u);
      }
    };
    std::unordered_map<Eigen::Vector3i, std::vector<uint32_t>, KeyHash> grid;
    auto key = [](const Eigen::Vector3d& p) {
      return Eigen::Vector3i((p / kMaxDistance).array().floor().cast<int>());
    };
    for (size_t i = 0; i < target.size(); ++i)
      grid[key(target[i])].push_back(static_cast<uint32_t>(i));
    b = std::chrono::steady_clock::now();
    found_hash = 0;
    for (const auto& q : queries) {
      const Eigen::Vector3i k = key(q);
      double best = kMaxDistance * kMaxDistance;
      long bi = -1;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = grid.find(k + Eigen::Vector3i(dx, dy, dz));
            if (it == grid.end()) continue;
            for (uint32_t i : it->second) {
              const double d = (target[i] - q).squaredNorm();
              if (d < best) best = d, bi = i;
            }
          }
      found_hash += bi >= 0;
    }
    c = std::chrono::steady_clock::now();
    build_hash.push_back(Seconds(a, b) * 1e3);
    query_hash.push_back(Seconds(b, c) * 1e3);
  }
  std::printf(
      "\nNeighbour search alone (%zu target points, %zu queries at the solution, radius %.1f m), "
      "median of %d:\n\n",
      target.size(), queries.size(), kMaxDistance, runs);
  std::printf("| index | build [ms] | %zu queries [ms] | found |\n|---|---:|---:|---:|\n",
              queries.size());
  std::printf("| nanoflann KD-tree (leaf 10) | %.2f | %.2f | %zu |\n", Median(build_tree),
              Median(query_tree), found_tree);
  std::printf("| voxel hash, 1 m cells, 27 cells | %.2f | %.2f | %zu |\n", Median(build_hash),
              Median(query_hash), found_hash);
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 7;
  std::string data = NAVGRAPH_DATA_DIR;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--data" && i + 1 < argc) {
      data = argv[++i];
    } else {
      std::cerr << "usage: mapping_icp_bench [--runs N] [--data DIR]\n";
      return 2;
    }
  }
  omp_set_num_threads(1);
  open3d::utility::SetVerbosityLevel(open3d::utility::VerbosityLevel::Error);

  IcpConfig plane;
  IcpConfig point;
  point.metric = IcpMetric::kPointToPoint;
  IcpConfig plane_fixed;
  plane_fixed.adaptive_scale = 0.0;
  const std::vector<Method> methods = {
      {"ours point-to-plane (GM, adaptive)",
       [&](const Cloud& t, const Cloud& s) { return Ours(t, s, plane); }},
      {"ours point-to-plane (GM, fixed 0.05 m scale)",
       [&](const Cloud& t, const Cloud& s) { return Ours(t, s, plane_fixed); }},
      {"ours point-to-plane, coarse 1 m → fine", OursCoarseToFine},
      {"ours point-to-point (GM, adaptive)",
       [&](const Cloud& t, const Cloud& s) { return Ours(t, s, point); }},
      {"PCL IterativeClosestPoint", PclIcp},
      {"PCL GeneralizedIterativeClosestPoint", PclGicp},
      {"Open3D point-to-plane",
       [](const Cloud& t, const Cloud& s) {
         return Open3dPointToPlane(t, s, kMaxIterations, false);
       }},
      {"Open3D point-to-plane, Tukey 0.3 m",
       [](const Cloud& t, const Cloud& s) {
         return Open3dPointToPlane(t, s, kMaxIterations, true);
       }},
  };

  // ---- HDL-32E pair ----
  const std::string dir = data + "/scans/hdl32e-pair/";
  const Cloud target = Downsample(navgraph::io::ReadPcd(dir + "251370668.pcd"), kVoxel);
  const Cloud source = Downsample(navgraph::io::ReadPcd(dir + "251371071.pcd"), kVoxel);
  const Eigen::Isometry3d reference = ReadMatrix(dir + "small_gicp_T_target_source.txt");
  std::printf(
      "HDL-32E pair (koide3/fast_gicp data): %zu / %zu points after %.2f m voxels; "
      "reference small_gicp_T_target_source.txt; median of %d runs, one thread\n\n",
      target.size(), source.size(), kVoxel, runs);
  std::printf(
      "| method | time [ms] | iterations | translation error [mm] | rotation error [°] |\n");
  std::printf("|---|---:|---:|---:|---:|\n");
  const auto rows = RunAll(methods, target, source, runs);
  for (const Row& r : rows)
    std::printf("| %s | %.1f | %s | %.1f | %.3f |\n", r.method.c_str(), r.ms,
                Iter(r.estimate).c_str(), 1e3 * TranslationError(reference, r.estimate.t),
                RotationErrorDeg(reference, r.estimate.t));
  NeighbourSearch(target, source, reference, runs);

  // ---- KITTI 00, frames 0-5 ----
  const std::string kdir = data + "/scans/kitti00/";
  std::ifstream calib(kdir + "calib_velo_to_cam_seq00.txt");
  std::string tag;
  calib >> tag;
  const Eigen::Isometry3d tr = Parse12(calib);
  std::ifstream posef(kdir + "poses_00_first6.txt");
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 6; ++i) poses.push_back(Parse12(posef));
  if (!calib || !posef) throw std::runtime_error("cannot read the KITTI poses or calib in " + kdir);
  std::vector<Cloud> frames;
  for (int i = 0; i < 6; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.bin", i);
    frames.push_back(Downsample(navgraph::io::ReadKittiBin(kdir + name), kVoxel));
  }
  std::printf(
      "\nKITTI 00 pairs i → i+1 (target i, source i+1), identity guess; deviation from "
      "the median of the methods (the listed poses for comparison only); median of "
      "%d runs\n\n",
      runs);
  std::map<std::string, std::vector<double>> ms, dt, dr, dgt;
  std::map<std::string, std::vector<int>> its;
  for (int i = 0; i + 1 < 6; ++i) {
    const auto krows = RunAll(methods, frames[i], frames[i + 1], runs);
    std::vector<Eigen::Isometry3d> estimates;
    for (const Row& r : krows) estimates.push_back(r.estimate.t);
    const Eigen::Isometry3d median = MedianPose(estimates);
    const Eigen::Isometry3d listed = tr.inverse() * poses[i].inverse() * poses[i + 1] * tr;
    for (const Row& r : krows) {
      ms[r.method].push_back(r.ms);
      dt[r.method].push_back(TranslationError(median, r.estimate.t));
      dr[r.method].push_back(RotationErrorDeg(median, r.estimate.t));
      dgt[r.method].push_back(TranslationError(listed, r.estimate.t));
      its[r.method].push_back(r.estimate.iterations);
    }
  }
  std::printf(
      "| method | time [ms], mean of 5 pairs | iterations, per pair | max translation "
      "from median [mm] | max rotation from median [°] | mean translation from listed "
      "poses [m] |\n|---|---:|---:|---:|---:|---:|\n");
  for (const Method& m : methods) {
    double mean_ms = 0, mean_gt = 0;
    for (double v : ms[m.name]) mean_ms += v / 5;
    for (double v : dgt[m.name]) mean_gt += v / 5;
    std::string it;
    for (int v : its[m.name]) it += (it.empty() ? "" : ",") + std::to_string(v);
    std::printf("| %s | %.1f | %s | %.1f | %.3f | %.3f |\n", m.name.c_str(), mean_ms, it.c_str(),
                1e3 * *std::max_element(dt[m.name].begin(), dt[m.name].end()),
                *std::max_element(dr[m.name].begin(), dr[m.name].end()), mean_gt);
  }
  return 0;
}
