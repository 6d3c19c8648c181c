#include "mapping/global_registration.hpp"

#include <pcl/features/fpfh_omp.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nanoflann.hpp>
#include <random>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include "mapping/icp.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::mapping {
namespace {

constexpr int kBins = 33;  // FPFHSignature33

struct Features {
  std::vector<Eigen::Vector3d> points;         // keypoints with a finite descriptor
  std::vector<float> descriptors;              // kBins per keypoint, row after row
  std::vector<Eigen::Vector3d> all_keypoints;  // with or without a finite descriptor
  size_t size() const { return points.size(); }
};

PreparedCloud Prepared(std::span<const Eigen::Vector3f> cloud, const GlobalRegistrationConfig& c) {
  CloudConfig cc;
  cc.voxel_size = c.voxel_size;
  cc.normal_neighbors = c.normal_neighbors;
  cc.normal_radius = c.normal_radius;
  return PreparedCloud(cloud, cc, Prepare::kTreeAndNormals);
}

// Keypoints and their FPFH descriptors on the prepared (downsampled, normals) cloud.
Features Describe(const PreparedCloud& prepared, const GlobalRegistrationConfig& c) {
  auto surface = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  auto normals = pcl::make_shared<pcl::PointCloud<pcl::Normal>>();
  auto keys = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  std::unordered_map<uint64_t, bool> taken;
  const auto& pts = prepared.points();
  const auto& nrm = prepared.normals();
  for (size_t i = 0; i < pts.size(); ++i) {
    if (nrm[i].squaredNorm() < 0.5) continue;  // no normal: FPFH needs one
    const pcl::PointXYZ p(float(pts[i].x()), float(pts[i].y()), float(pts[i].z()));
    surface->push_back(p);
    normals->push_back(pcl::Normal(float(nrm[i].x()), float(nrm[i].y()), float(nrm[i].z())));
    if (std::abs(nrm[i].z()) > c.max_normal_z) continue;
    const auto cell = [&](double v) {
      return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v / c.keypoint_voxel)) &
                                   0x1FFFFF);
    };
    const uint64_t key = cell(pts[i].x()) | cell(pts[i].y()) << 21 | cell(pts[i].z()) << 42;
    if (taken.emplace(key, true).second) keys->push_back(p);
  }
  Features out;
  for (const auto& k : *keys) out.all_keypoints.emplace_back(k.x, k.y, k.z);
  if (keys->empty()) return out;
  pcl::FPFHEstimationOMP<pcl::PointXYZ, pcl::Normal, pcl::FPFHSignature33> fpfh;
  fpfh.setInputCloud(keys);
  fpfh.setSearchSurface(surface);
  fpfh.setInputNormals(normals);
  fpfh.setRadiusSearch(c.feature_radius);
  pcl::PointCloud<pcl::FPFHSignature33> descriptors;
  fpfh.compute(descriptors);
  for (size_t i = 0; i < descriptors.size(); ++i) {
    const float* h = descriptors[i].histogram;
    if (!std::all_of(h, h + kBins, [](float v) { return std::isfinite(v); })) continue;
    const auto& k = (*keys)[i];
    out.points.emplace_back(k.x, k.y, k.z);
    out.descriptors.insert(out.descriptors.end(), h, h + kBins);
  }
  return out;
}

// nanoflann's view of a descriptor table.
struct DescriptorAdaptor {
  const Features* f = nullptr;
  size_t kdtree_get_point_count() const { return f->size(); }
  float kdtree_get_pt(size_t index, size_t dim) const {
    return f->descriptors[index * kBins + dim];
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};
using DescriptorTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, DescriptorAdaptor>,
                                        DescriptorAdaptor, kBins, uint32_t>;

std::vector<uint32_t> NearestDescriptors(const Features& from, const Features& in) {
  DescriptorAdaptor adaptor{&in};
  DescriptorTree tree(kBins, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree.buildIndex();
  std::vector<uint32_t> nearest(from.size());
  for (size_t i = 0; i < from.size(); ++i) {
    uint32_t index = 0;
    float squared = 0;
    nanoflann::KNNResultSet<float, uint32_t, size_t> result(1);
    result.init(&index, &squared);
    tree.findNeighbors(result, &from.descriptors[i * kBins], nanoflann::SearchParams());
    nearest[i] = index;
  }
  return nearest;
}

struct Correspondence {
  Eigen::Vector3d source, target;
};

Eigen::Isometry3d YawTransform(double yaw, const Eigen::Vector3d& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  out.translation() = t;
  return out;
}

// The 4-DOF least-squares fit (yaw about z, translation) of the given correspondences:
// the 2D Procrustes solution in x–y, the mean offset in z.
Eigen::Isometry3d FitYaw(const std::vector<Correspondence>& c, const std::vector<int>& use) {
  Eigen::Vector3d ms = Eigen::Vector3d::Zero(), mt = Eigen::Vector3d::Zero();
  for (int i : use) {
    ms += c[size_t(i)].source;
    mt += c[size_t(i)].target;
  }
  ms /= double(use.size());
  mt /= double(use.size());
  double dot = 0, cross = 0;
  for (int i : use) {
    const Eigen::Vector3d s = c[size_t(i)].source - ms, t = c[size_t(i)].target - mt;
    dot += s.x() * t.x() + s.y() * t.y();
    cross += s.x() * t.y() - s.y() * t.x();
  }
  const double yaw = std::atan2(cross, dot);
  const Eigen::Matrix3d r = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return YawTransform(yaw, mt - r * ms);
}

std::vector<int> Inliers(const std::vector<Correspondence>& c, const Eigen::Isometry3d& t,
                         double distance) {
  std::vector<int> in;
  const double d2 = distance * distance;
  for (size_t i = 0; i < c.size(); ++i)
    if ((t * c[i].source - c[i].target).squaredNorm() <= d2) in.push_back(int(i));
  return in;
}

}  // namespace

std::string Validate(const GlobalRegistrationConfig& c) {
  std::ostringstream out;
  if (!(c.voxel_size > 0)) base::AddViolation(out, "voxel_size", c.voxel_size, "voxel_size > 0");
  if (c.normal_neighbors < 3)
    base::AddViolation(out, "normal_neighbors", c.normal_neighbors, "normal_neighbors >= 3");
  if (!(c.normal_radius > 0)) base::AddViolation(out, "normal_radius", c.normal_radius, "> 0");
  if (!(c.keypoint_voxel > 0)) base::AddViolation(out, "keypoint_voxel", c.keypoint_voxel, "> 0");
  if (!(c.max_normal_z >= 0 && c.max_normal_z <= 1))
    base::AddViolation(out, "max_normal_z", c.max_normal_z, "0 <= max_normal_z <= 1");
  if (!(c.feature_radius > c.voxel_size))
    base::AddViolation(out, "feature_radius", c.feature_radius, "feature_radius > voxel_size");
  if (!(c.inlier_distance > 0))
    base::AddViolation(out, "inlier_distance", c.inlier_distance, "> 0");
  if (!(c.min_pair_distance >= 0))
    base::AddViolation(out, "min_pair_distance", c.min_pair_distance, ">= 0");
  if (c.max_iterations < 1) base::AddViolation(out, "max_iterations", c.max_iterations, ">= 1");
  if (c.verify_hypotheses < 1)
    base::AddViolation(out, "verify_hypotheses", c.verify_hypotheses, "verify_hypotheses >= 1");
  if (!(c.verify_distance > 0))
    base::AddViolation(out, "verify_distance", c.verify_distance, "> 0");
  if (c.min_inliers < 2) base::AddViolation(out, "min_inliers", c.min_inliers, "min_inliers >= 2");
  if (!(c.min_overlap >= 0 && c.min_overlap <= 1))
    base::AddViolation(out, "min_overlap", c.min_overlap, "0 <= min_overlap <= 1");
  if (!(c.max_ambiguity > 0 && c.max_ambiguity <= 1))
    base::AddViolation(out, "max_ambiguity", c.max_ambiguity, "0 < max_ambiguity <= 1");
  return out.str();
}

GlobalRegistrationResult GlobalRegister(std::span<const Eigen::Vector3f> target,
                                        std::span<const Eigen::Vector3f> source,
                                        const GlobalRegistrationConfig& config) {
  if (const std::string e = Validate(config); !e.empty())
    throw std::invalid_argument("GlobalRegistrationConfig: " + e);
  const auto t0 = std::chrono::steady_clock::now();
  GlobalRegistrationResult r;
  const auto finish = [&](std::string message) {
    r.message = std::move(message);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  };
  const PreparedCloud target_cloud = Prepared(target, config);
  const Features ft = Describe(target_cloud, config),
                 fs = Describe(Prepared(source, config), config);
  r.target_keypoints = int(ft.size());
  r.source_keypoints = int(fs.size());
  if (ft.size() < 3 || fs.size() < 3)
    return finish("too few keypoints with a descriptor (target " + std::to_string(ft.size()) +
                  ", source " + std::to_string(fs.size()) + ")");

  // Correspondences: source keypoint i ↔ its nearest target descriptor (and back).
  const std::vector<uint32_t> s_to_t = NearestDescriptors(fs, ft);
  const std::vector<uint32_t> t_to_s =
      config.mutual ? NearestDescriptors(ft, fs) : std::vector<uint32_t>{};
  std::vector<Correspondence> corr;
  for (size_t i = 0; i < fs.size(); ++i) {
    const uint32_t j = s_to_t[i];
    if (config.mutual && t_to_s[j] != i) continue;
    corr.push_back({fs.points[i], ft.points[j]});
  }
  r.correspondences = int(corr.size());
  if (corr.size() < size_t(config.min_inliers))
    return finish("only " + std::to_string(corr.size()) + " descriptor correspondences");

  // RANSAC over 4-DOF hypotheses from two correspondences, every one scored by its
  // correspondence inliers.
  struct Hypothesis {
    size_t count = 0;
    Eigen::Isometry3d t;
  };
  std::vector<Hypothesis> hypotheses;
  std::mt19937_64 rng(config.seed);
  std::uniform_int_distribution<size_t> pick(0, corr.size() - 1);
  const double min_pair2 = config.min_pair_distance * config.min_pair_distance;
  const double d2 = config.inlier_distance * config.inlier_distance;
  for (int it = 0; it < config.max_iterations; ++it) {
    const size_t ia = pick(rng), ib = pick(rng);
    if (ia == ib) continue;
    const Correspondence& a = corr[ia];
    const Correspondence& b = corr[ib];
    const Eigen::Vector2d ds = (b.source - a.source).head<2>(),
                          dt = (b.target - a.target).head<2>();
    if (ds.squaredNorm() < min_pair2) continue;
    if (std::abs((b.source - a.source).norm() - (b.target - a.target).norm()) >
        config.inlier_distance)
      continue;
    ++r.hypotheses;
    const double yaw = std::atan2(dt.y(), dt.x()) - std::atan2(ds.y(), ds.x());
    const Eigen::Matrix3d rot = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Isometry3d h =
        YawTransform(yaw, 0.5 * ((a.target + b.target) - rot * (a.source + b.source)));
    size_t count = 0;
    for (const auto& c : corr) count += (h * c.source - c.target).squaredNorm() <= d2;
    // Only hypotheses that could pass are kept (10⁶ draws would otherwise store them all).
    if (count >= size_t(config.min_inliers)) hypotheses.push_back({count, h});
  }
  if (hypotheses.empty())
    return finish("no hypothesis has " + std::to_string(config.min_inliers) + " inliers among " +
                  std::to_string(corr.size()) + " correspondences");

  // Verification: the most-supported distinct hypotheses, each refit on its inliers, are
  // ranked by how much of the source's keypoints land on the target's surface. On maps of
  // repetitive streets many wrong hypotheses gather as many descriptor inliers as the right
  // one; the geometry tells them apart.
  std::stable_sort(hypotheses.begin(), hypotheses.end(),
                   [](const Hypothesis& x, const Hypothesis& y) { return x.count > y.count; });
  std::vector<Eigen::Isometry3d> verified;
  double best_overlap = -1;
  std::vector<std::pair<Eigen::Isometry3d, double>> refits;
  std::vector<int> best_inliers;
  const double verify = config.verify_distance;
  for (const Hypothesis& h : hypotheses) {
    if (int(verified.size()) >= config.verify_hypotheses) break;
    bool duplicate = false;
    for (const auto& v : verified) {
      const Eigen::Isometry3d d = v.inverse() * h.t;
      duplicate |= d.translation().norm() < config.inlier_distance &&
                   Eigen::AngleAxisd(d.rotation()).angle() < 2.0 * M_PI / 180;
    }
    if (duplicate) continue;
    verified.push_back(h.t);
    Eigen::Isometry3d t = h.t;
    std::vector<int> in = Inliers(corr, t, config.inlier_distance);
    for (int pass = 0; pass < 2 && in.size() >= 2; ++pass) {
      t = FitYaw(corr, in);
      in = Inliers(corr, t, config.inlier_distance);
    }
    size_t on_surface = 0;
    for (const auto& p : fs.all_keypoints) on_surface += target_cloud.Nearest(t * p, verify) >= 0;
    const double overlap =
        double(on_surface) / double(std::max<size_t>(1, fs.all_keypoints.size()));
    if (in.size() < size_t(config.min_inliers)) continue;  // the refit lost its support
    refits.emplace_back(t, overlap);
    if (overlap > best_overlap) {
      best_overlap = overlap;
      best_inliers = in;
      r.t_target_source = t;
    }
  }
  r.hypotheses_verified = int(verified.size());
  // The ambiguity: the best overlap of a refit that is not the chosen alignment.
  for (const auto& [t, overlap] : refits) {
    const Eigen::Isometry3d d = r.t_target_source.inverse() * t;
    if (d.translation().norm() >= config.inlier_distance ||
        Eigen::AngleAxisd(d.rotation()).angle() >= 2.0 * M_PI / 180)
      r.runner_up_overlap = std::max(r.runner_up_overlap, overlap);
  }
  r.overlap = best_overlap;
  r.inliers = int(best_inliers.size());
  if (r.inliers < config.min_inliers || r.overlap < config.min_overlap) {
    std::ostringstream m;
    m << "the best hypothesis has " << r.inliers << " inliers of " << corr.size()
      << " correspondences (needs " << config.min_inliers << ") and an overlap of " << r.overlap
      << " (needs " << config.min_overlap << ")";
    return finish(m.str());
  }
  if (r.runner_up_overlap >= config.max_ambiguity * r.overlap) {
    std::ostringstream m;
    m << "ambiguous: a different alignment covers " << r.runner_up_overlap
      << " of the keypoints against the best one's " << r.overlap << " (max_ambiguity "
      << config.max_ambiguity << ")";
    return finish(m.str());
  }
  r.ok = true;
  return finish("");
}

}  // namespace navgraph::mapping
