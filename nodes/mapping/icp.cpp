#include "mapping/icp.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nanoflann.hpp>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <utility>

#include "mapping/voxel_grid.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::mapping {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// nanoflann's view of the prepared points, in float: half the memory traffic of the
// search, which dominates the run time (the residuals are computed in double).
struct CloudAdaptor {
  const std::vector<Eigen::Vector3f>* points = nullptr;
  size_t kdtree_get_point_count() const { return points->size(); }
  float kdtree_get_pt(size_t index, size_t dim) const { return (*points)[index][dim]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const {
    return false;
  }
};

using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>,
                                        CloudAdaptor, 3, uint32_t>;

// The nearest neighbour within a radius. Unlike nanoflann's KNNResultSet, which starts
// from an infinite worst distance, it prunes by the radius from the first node on, so a
// query with no target point near it costs a few node visits.
class NearestWithin {
 public:
  explicit NearestWithin(float max_squared) : worst_(max_squared) {}
  bool addPoint(float squared, uint32_t index) {
    if (squared < worst_) {
      worst_ = squared;
      index_ = index;
    }
    return true;
  }
  float worstDist() const { return worst_; }
  bool full() const { return index_ != kNone; }
  long index() const { return full() ? static_cast<long>(index_) : -1; }

 private:
  static constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  float worst_;
  uint32_t index_ = kNone;
};

double KernelWeight(IcpKernel kernel, double r, double s) {
  switch (kernel) {
    case IcpKernel::kNone:
      return 1.0;
    case IcpKernel::kHuber: {
      const double a = std::abs(r);
      return a <= s ? 1.0 : s / a;
    }
    case IcpKernel::kCauchy:
      return 1.0 / (1.0 + (r * r) / (s * s));
    case IcpKernel::kGemanMcClure: {
      const double d = s * s + r * r;
      return (s * s * s * s) / (d * d);
    }
    case IcpKernel::kTukey: {
      if (std::abs(r) > s) return 0.0;
      const double u = 1.0 - (r * r) / (s * s);
      return u * u;
    }
  }
  return 1.0;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// The weighted normal equations of one pass over the source at pose `t`.
struct NormalEquations {
  Matrix6d h = Matrix6d::Zero();
  Vector6d g = Vector6d::Zero();
  size_t within = 0;           // source points with a target point within the distance
  size_t correspondences = 0;  // of those, the ones used (point-to-plane: the target's
                               // nearest point has a normal)
  double weight_sum = 0.0;
  double weighted_squared = 0.0;  // Σ w r²
  double squared = 0.0;           // Σ r² over the correspondences (for the RMSE)
  double radius_squared = 0.0;    // Σ |p_source|² over the correspondences
};

// One pass: for each source point p the nearest target point q within the distance.
// `right` chooses the parametrisation of the Jacobian:
//   false — a left update ΔT·T, for the iterations: with p' = T p, point-to-plane
//           r = n·(p' + δθ×p' + δt − q), so J = [n; p'×n] (Low 2004, small-angle linearisation);
//           point-to-point r = p' + δt − [p']×δθ − q, J = [I, −[p']×].
//   true  — a right perturbation T·Exp([δt; δθ]) at the solution, for the information
//           matrix (the frame of g2o's EDGE_SE3 error): with m = Rᵀn,
//           point-to-plane J = [m; p×m]; point-to-point J = [R, −R[p]×].
// `s` is the kernel scale of this pass; |r| of every correspondence goes to `residuals`
// (may be null), for the next pass's adaptive scale.
NormalEquations Linearise(const PreparedCloud& target, const PreparedCloud& source,
                          const Eigen::Isometry3d& t, const IcpConfig& config, double s, bool right,
                          std::vector<double>* residuals) {
  NormalEquations eq;
  if (residuals != nullptr) residuals->clear();
  const std::vector<Eigen::Vector3d>& tp = target.points();
  const std::vector<Eigen::Vector3d>& tn = target.normals();
  const Eigen::Matrix3d rot = t.linear();
  const bool plane = config.metric == IcpMetric::kPointToPlane;
  for (const Eigen::Vector3d& p : source.points()) {
    const Eigen::Vector3d pt = t * p;
    const long j = target.Nearest(pt, config.max_correspondence_distance);
    if (j < 0) continue;
    ++eq.within;
    const Eigen::Vector3d& q = tp[static_cast<size_t>(j)];
    if (plane) {
      const Eigen::Vector3d& n = tn[static_cast<size_t>(j)];
      if (n.isZero()) continue;  // no normal: the point cannot be used by this metric
      const double r = n.dot(pt - q);
      const double w = KernelWeight(config.kernel, r, s);
      if (residuals != nullptr) residuals->push_back(std::abs(r));
      Vector6d jac;
      if (right) {
        const Eigen::Vector3d m = rot.transpose() * n;
        jac << m, p.cross(m);
      } else {
        jac << n, pt.cross(n);
      }
      eq.h.selfadjointView<Eigen::Upper>().rankUpdate(jac, w);
      eq.g += w * r * jac;
      eq.weight_sum += w;
      eq.weighted_squared += w * r * r;
      eq.squared += r * r;
    } else {
      const Eigen::Vector3d r = pt - q;
      const double w = KernelWeight(config.kernel, r.norm(), s);
      if (residuals != nullptr) residuals->push_back(r.norm());
      Eigen::Matrix<double, 3, 6> jac;
      if (right) {
        jac << rot, -rot * Skew(p);
      } else {
        jac << Eigen::Matrix3d::Identity(), -Skew(pt);
      }
      eq.h.selfadjointView<Eigen::Upper>().rankUpdate(jac.transpose(), w);
      eq.g += w * jac.transpose() * r;
      eq.weight_sum += w;
      eq.weighted_squared += w * r.squaredNorm();
      eq.squared += r.squaredNorm();
    }
    ++eq.correspondences;
    eq.radius_squared += p.squaredNorm();
  }
  eq.h = eq.h.selfadjointView<Eigen::Upper>();
  return eq;
}

Eigen::Matrix3d ExpSo3(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity() + Skew(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

std::string Figures(const char* what, double value) {
  std::ostringstream out;
  out << what << value;
  return out.str();
}

}  // namespace

// ---- CloudConfig / IcpConfig ------------------------------------------------------------

std::string Validate(const CloudConfig& c) {
  std::ostringstream out;
  if (!(c.voxel_size >= 0.0) || !std::isfinite(c.voxel_size))
    base::AddViolation(out, "voxel_size", c.voxel_size, "0 <= voxel_size < inf");
  if (c.normal_neighbors < 3)
    base::AddViolation(out, "normal_neighbors", c.normal_neighbors, "normal_neighbors >= 3");
  if (!(c.normal_radius > 0.0))
    base::AddViolation(out, "normal_radius", c.normal_radius, "normal_radius > 0");
  if (!(c.min_planarity >= 0.0 && c.min_planarity < 1.0))
    base::AddViolation(out, "min_planarity", c.min_planarity, "0 <= min_planarity < 1");
  return out.str();
}

std::string Validate(const IcpConfig& c) {
  std::ostringstream out;
  if (!(c.kernel_scale > 0.0) || !std::isfinite(c.kernel_scale))
    base::AddViolation(out, "kernel_scale", c.kernel_scale, "0 < kernel_scale < inf");
  if (!(c.max_correspondence_distance > 0.0) || !std::isfinite(c.max_correspondence_distance))
    base::AddViolation(out, "max_correspondence_distance", c.max_correspondence_distance,
                       "0 < max_correspondence_distance < inf");
  if (c.max_iterations < 1)
    base::AddViolation(out, "max_iterations", c.max_iterations, "max_iterations >= 1");
  if (!(c.translation_tolerance > 0.0))
    base::AddViolation(out, "translation_tolerance", c.translation_tolerance,
                       "translation_tolerance > 0");
  if (!(c.rotation_tolerance > 0.0))
    base::AddViolation(out, "rotation_tolerance", c.rotation_tolerance, "rotation_tolerance > 0");
  if (c.min_correspondences < 6)
    base::AddViolation(out, "min_correspondences", c.min_correspondences,
                       "min_correspondences >= 6 (six parameters)");
  if (!(c.adaptive_scale >= 0.0) || !std::isfinite(c.adaptive_scale))
    base::AddViolation(out, "adaptive_scale", c.adaptive_scale, "0 <= adaptive_scale < inf");
  if (!(c.degeneracy_ratio >= 0.0 && c.degeneracy_ratio < 1.0))
    base::AddViolation(out, "degeneracy_ratio", c.degeneracy_ratio, "0 <= degeneracy_ratio < 1");
  if (!(c.max_translation_change > 0.0))
    base::AddViolation(out, "max_translation_change", c.max_translation_change,
                       "max_translation_change > 0");
  return out.str();
}

const char* ToString(IcpStatus status) {
  switch (status) {
    case IcpStatus::kConverged:
      return "converged";
    case IcpStatus::kMaxIterations:
      return "max_iterations";
    case IcpStatus::kInvalidConfig:
      return "invalid_config";
    case IcpStatus::kTooFewPoints:
      return "too_few_points";
    case IcpStatus::kTooFewCorrespondences:
      return "too_few_correspondences";
    case IcpStatus::kDegenerate:
      return "degenerate";
    case IcpStatus::kDiverged:
      return "diverged";
  }
  return "unknown";
}

// ---- PreparedCloud ----------------------------------------------------------------------

struct PreparedCloud::Impl {
  CloudConfig config;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;
  std::vector<Eigen::Vector3f> points_f;  // the KD-tree's copy
  size_t input = 0;
  size_t non_finite = 0;
  size_t valid_normals = 0;
  bool has_normals = false;
  CloudAdaptor adaptor;
  std::unique_ptr<KdTree> tree;

  void Build(std::span<const Eigen::Vector3f> in, Prepare prepare) {
    VoxelDownsampleStats stats;
    points = VoxelDownsample(in, config.voxel_size, &stats);
    input = stats.input;
    non_finite = stats.non_finite + stats.out_of_range;
    if (prepare == Prepare::kPointsOnly) return;
    points_f.reserve(points.size());
    for (const Eigen::Vector3d& p : points) points_f.push_back(p.cast<float>());
    adaptor.points = &points_f;
    // Leaf size 10: nanoflann's default; not tuned.
    tree = std::make_unique<KdTree>(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    has_normals = prepare == Prepare::kTreeAndNormals;
    if (has_normals) EstimateNormals();
  }

  // Normals by PCA of the k nearest neighbours within normal_radius: the eigenvector of
  // the covariance's smallest eigenvalue. Orientation is irrelevant to point-to-plane.
  void EstimateNormals() {
    normals.assign(points.size(), Eigen::Vector3d::Zero());
    const size_t k = std::min(points.size(), static_cast<size_t>(config.normal_neighbors));
    if (k < 3) return;
    std::vector<uint32_t> index(k);
    std::vector<float> squared(k);
    const double r2 = config.normal_radius * config.normal_radius;
    for (size_t i = 0; i < points.size(); ++i) {
      nanoflann::KNNResultSet<float, uint32_t, size_t> result(k);
      result.init(index.data(), squared.data());
      tree->findNeighbors(result, points_f[i].data(), nanoflann::SearchParams());
      const size_t found = result.size();
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      size_t used = 0;
      for (size_t j = 0; j < found; ++j) {
        if (squared[j] > r2) continue;
        mean += points[index[j]];
        ++used;
      }
      if (used < 3) continue;
      mean /= static_cast<double>(used);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (size_t j = 0; j < found; ++j) {
        if (squared[j] > r2) continue;
        const Eigen::Vector3d d = points[index[j]] - mean;
        cov.noalias() += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
      eig.computeDirect(cov);
      const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
      if (!(ev(2) > 0.0) || ev(1) < config.min_planarity * ev(2)) continue;
      const Eigen::Vector3d n = eig.eigenvectors().col(0);
      if (!n.allFinite()) continue;
      normals[i] = n.normalized();
      ++valid_normals;
    }
  }
};

PreparedCloud::PreparedCloud() : impl_(std::make_unique<Impl>()) {
  impl_->adaptor.points = &impl_->points_f;
}

PreparedCloud::PreparedCloud(std::span<const Eigen::Vector3f> points, const CloudConfig& config,
                             Prepare prepare)
    : impl_(std::make_unique<Impl>()) {
  if (std::string msg = Validate(config); !msg.empty()) throw std::invalid_argument(msg);
  impl_->config = config;
  impl_->Build(points, prepare);
}

PreparedCloud::PreparedCloud(std::span<const msgs::Point> points, const CloudConfig& config,
                             Prepare prepare)
    : PreparedCloud(std::span<const Eigen::Vector3f>(ToVectors(points)), config, prepare) {}

PreparedCloud::~PreparedCloud() = default;
PreparedCloud::PreparedCloud(PreparedCloud&&) noexcept = default;
PreparedCloud& PreparedCloud::operator=(PreparedCloud&&) noexcept = default;

size_t PreparedCloud::size() const { return impl_->points.size(); }
const std::vector<Eigen::Vector3d>& PreparedCloud::points() const { return impl_->points; }
const std::vector<Eigen::Vector3d>& PreparedCloud::normals() const { return impl_->normals; }
bool PreparedCloud::has_normals() const { return impl_->has_normals; }
bool PreparedCloud::has_tree() const { return impl_->tree != nullptr; }
size_t PreparedCloud::valid_normals() const { return impl_->valid_normals; }
size_t PreparedCloud::input_size() const { return impl_->input; }
size_t PreparedCloud::non_finite() const { return impl_->non_finite; }
const CloudConfig& PreparedCloud::config() const { return impl_->config; }

long PreparedCloud::Nearest(const Eigen::Vector3d& query, double max_distance,
                            double* squared_distance) const {
  if (impl_->points.empty() || !impl_->tree) return -1;
  NearestWithin result(static_cast<float>(max_distance * max_distance));
  const Eigen::Vector3f q = query.cast<float>();
  impl_->tree->findNeighbors(result, q.data(), nanoflann::SearchParams());
  if (squared_distance != nullptr && result.full()) *squared_distance = result.worstDist();
  return result.index();
}

std::vector<Eigen::Vector3f> ToVectors(std::span<const msgs::Point> points) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(points.size());
  for (const msgs::Point& p : points) out.emplace_back(p.x, p.y, p.z);
  return out;
}

// ---- Align ------------------------------------------------------------------------------

IcpResult Align(const PreparedCloud& target, const PreparedCloud& source,
                const Eigen::Isometry3d& initial_guess, const IcpConfig& config) {
  IcpResult result;
  result.t_target_source = initial_guess;
  auto fail = [&](IcpStatus status, std::string message) {
    result.status = status;
    result.converged = false;
    result.message = std::move(message);
    return result;
  };
  if (std::string msg = Validate(config); !msg.empty()) return fail(IcpStatus::kInvalidConfig, msg);
  if (!initial_guess.matrix().allFinite())
    return fail(IcpStatus::kInvalidConfig, "initial_guess is not finite");
  const bool plane = config.metric == IcpMetric::kPointToPlane;
  if (!target.has_tree() && !target.empty())
    return fail(IcpStatus::kInvalidConfig, "the target was prepared without a KD-tree");
  if (plane && !target.has_normals() && !target.empty())
    return fail(IcpStatus::kInvalidConfig,
                "metric = point-to-plane needs a target prepared with normals");
  const auto min_pairs = static_cast<size_t>(config.min_correspondences);
  if (target.size() < min_pairs || source.size() < min_pairs) {
    std::ostringstream out;
    out << "target has " << target.size() << " points, source " << source.size()
        << " (non-finite skipped: " << target.non_finite() << ", " << source.non_finite()
        << "); min_correspondences = " << min_pairs;
    return fail(IcpStatus::kTooFewPoints, out.str());
  }
  if (plane && target.valid_normals() < min_pairs) {
    std::ostringstream out;
    out << "target has " << target.valid_normals()
        << " points with a normal; min_correspondences = " << min_pairs;
    return fail(IcpStatus::kTooFewPoints, out.str());
  }

  // Gauss–Newton on the IRLS-weighted least squares Σ w(r_i) r_i², the weights refreshed
  // from the residuals of each iteration (robust kernel as IRLS, docs/mapping-icp.md).
  Eigen::Isometry3d t = initial_guess;
  bool converged = false;
  // The kernel's scale: fixed, or (adaptive_scale > 0) annealed from the gate down to
  // kernel_scale by the residuals' robust spread, so that a redescending kernel does not
  // reject the right matches while the guess is still decimetres off.
  const bool adaptive = config.adaptive_scale > 0.0;
  double scale = adaptive ? config.max_correspondence_distance : config.kernel_scale;
  std::vector<double> residuals;
  for (int iteration = 0; iteration < config.max_iterations; ++iteration) {
    const NormalEquations eq =
        Linearise(target, source, t, config, scale, false, adaptive ? &residuals : nullptr);
    if (eq.correspondences < min_pairs) {
      result.t_target_source = t;
      std::ostringstream out;
      out << "iteration " << iteration + 1 << ": " << eq.correspondences
          << " correspondences within " << config.max_correspondence_distance
          << " m; min_correspondences = " << min_pairs;
      return fail(IcpStatus::kTooFewCorrespondences, out.str());
    }
    // A damping of 1e-9 of the mean diagonal only keeps LDLT finite on an exactly
    // singular system (a noiseless plane); it does not change a well-posed step.
    Matrix6d h = eq.h;
    h.diagonal().array() += 1e-9 * (eq.h.trace() / 6.0 + 1e-12);
    const Vector6d delta = -h.ldlt().solve(eq.g);
    if (!delta.allFinite()) {
      result.t_target_source = t;
      return fail(IcpStatus::kDiverged, "the Gauss–Newton step is not finite");
    }
    Eigen::Isometry3d update = Eigen::Isometry3d::Identity();
    update.linear() = ExpSo3(delta.tail<3>());
    update.translation() = delta.head<3>();
    t = update * t;
    result.iterations = iteration + 1;
    const double moved = (t.translation() - initial_guess.translation()).norm();
    if (!t.matrix().allFinite() || moved > config.max_translation_change) {
      result.t_target_source = t;
      return fail(IcpStatus::kDiverged,
                  Figures("moved from the initial guess by [m] ", moved) +
                      Figures(", max_translation_change = ", config.max_translation_change));
    }
    double next_scale = scale;
    if (adaptive && !residuals.empty()) {
      // 1.4826 · median|r| estimates σ of Gaussian residuals whatever the outliers (up to
      // half of them).
      auto mid = residuals.begin() + static_cast<long>(residuals.size() / 2);
      std::nth_element(residuals.begin(), mid, residuals.end());
      next_scale = std::clamp(config.adaptive_scale * 1.4826 * *mid, config.kernel_scale,
                              config.max_correspondence_distance);
    }
    const bool scale_settled = std::abs(next_scale - scale) <= 0.02 * scale;
    scale = next_scale;
    if (delta.head<3>().norm() < config.translation_tolerance &&
        delta.tail<3>().norm() < config.rotation_tolerance && scale_settled) {
      converged = true;
      break;
    }
  }
  result.kernel_scale = scale;
  result.t_target_source = t;

  // At the solution: fitness, RMSE and the information matrix in the right-perturbation
  // frame of the pose-graph edge.
  const NormalEquations eq = Linearise(target, source, t, config, scale, true, nullptr);
  result.correspondences = eq.correspondences;
  result.fitness = static_cast<double>(eq.within) / static_cast<double>(source.size());
  result.inlier_rmse = eq.correspondences > 0
                           ? std::sqrt(eq.squared / static_cast<double>(eq.correspondences))
                           : 0.0;
  if (eq.correspondences < min_pairs) {
    std::ostringstream out;
    out << "at the solution: " << eq.correspondences
        << " correspondences; min_correspondences = " << min_pairs;
    return fail(IcpStatus::kTooFewCorrespondences, out.str());
  }
  const double residuals_per_pair = plane ? 1.0 : 3.0;
  const double dof = residuals_per_pair * eq.weight_sum - 6.0;
  const double variance = dof > 0.0
                              ? eq.weighted_squared / dof
                              : eq.weighted_squared / (residuals_per_pair * eq.weight_sum + 1e-12);
  result.information = eq.h / std::max(variance, 1e-12);

  // Degeneracy: eigenvalues of the Hessian with rotation expressed in metres at the RMS
  // radius L of the matched source points (δθ = u / L), so that a weak rotation and a weak
  // translation compare on one scale.
  const double radius =
      std::sqrt(eq.radius_squared / static_cast<double>(eq.correspondences)) + 1e-9;
  Vector6d units;
  units << 1, 1, 1, 1.0 / radius, 1.0 / radius, 1.0 / radius;
  const Matrix6d scaled = units.asDiagonal() * eq.h * units.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(scaled);
  const Vector6d ev = eig.eigenvalues();
  result.eigenvalue_ratio = ev(5) > 0.0 ? std::max(ev(0), 0.0) / ev(5) : 0.0;
  result.weakest_direction = (units.asDiagonal() * eig.eigenvectors().col(0)).normalized();

  std::ostringstream out;
  out << "iterations " << result.iterations << ", fitness " << result.fitness << ", rmse "
      << result.inlier_rmse << " m, eigenvalue ratio " << result.eigenvalue_ratio;
  if (result.eigenvalue_ratio < config.degeneracy_ratio) {
    result.status = IcpStatus::kDegenerate;
    result.converged = false;
    result.message = "degenerate: " + out.str() + " < degeneracy_ratio " +
                     std::to_string(config.degeneracy_ratio);
  } else if (converged) {
    result.status = IcpStatus::kConverged;
    result.converged = true;
    result.message = "converged: " + out.str();
  } else {
    result.status = IcpStatus::kMaxIterations;
    result.converged = false;
    result.message = "max_iterations reached: " + out.str();
  }
  return result;
}

IcpResult Align(std::span<const Eigen::Vector3f> target, std::span<const Eigen::Vector3f> source,
                const Eigen::Isometry3d& initial_guess, const IcpConfig& config,
                const CloudConfig& cloud) {
  if (std::string msg = Validate(cloud); !msg.empty()) {
    IcpResult result;
    result.t_target_source = initial_guess;
    result.status = IcpStatus::kInvalidConfig;
    result.message = msg;
    return result;
  }
  const PreparedCloud t(
      target, cloud,
      config.metric == IcpMetric::kPointToPlane ? Prepare::kTreeAndNormals : Prepare::kTree);
  const PreparedCloud s(source, cloud, Prepare::kPointsOnly);
  return Align(t, s, initial_guess, config);
}

IcpResult Align(std::span<const msgs::Point> target, std::span<const msgs::Point> source,
                const Eigen::Isometry3d& initial_guess, const IcpConfig& config,
                const CloudConfig& cloud) {
  const std::vector<Eigen::Vector3f> t = ToVectors(target);
  const std::vector<Eigen::Vector3f> s = ToVectors(source);
  return Align(std::span<const Eigen::Vector3f>(t), std::span<const Eigen::Vector3f>(s),
               initial_guess, config, cloud);
}

}  // namespace navgraph::mapping
