#pragma once

// ICP registration of two LIDAR scans, for the edges of the pose graph: paper Sec. 5.2
// links consecutive keyframes by ICP with the odometry as the initial guess, and closes
// loops by ICP between keyframes that revisit a region (docs/mapping-icp.md).
//
// Point-to-plane ICP (Chen & Medioni 1992; the linearisation of Low 2004) with a robust
// kernel applied by iteratively reweighted least squares, or point-to-point ICP (Besl &
// McKay 1992) as an option. The target is prepared once — voxel-downsampled, indexed by a
// KD-tree (nanoflann), normals by PCA of its k nearest neighbours — and can be registered
// against many sources: loop closure reuses the keyframes' prepared clouds.
//
// Conventions: T_target_source maps source coordinates into the target frame
// (p_target = T_target_source · p_source), as in the data's relative.txt. The result's
// information matrix is over the 6 parameters [δt; δθ] (translation first, then rotation
// as a rotation vector) of a right perturbation T_target_source · Exp([δt; δθ]) — the
// frame of g2o's EDGE_SE3 error; see IcpResult::information for the conversion to g2o's
// half-angle quaternion error.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::mapping {

// How a cloud is prepared for registration (either side).
struct CloudConfig {
  // [m] edge of the downsampling voxels (centroid per voxel, voxel_grid.hpp); 0 = use the
  // points as given (they were downsampled already).
  double voxel_size = 0.25;
  // Normals (target only): PCA of the k nearest neighbours; the normal is the eigenvector of
  // the smallest eigenvalue of their covariance. 10 neighbours of 0.25 m voxels span
  // ≈0.5 m of a surface: wide enough to average the range noise, small enough for kerbs.
  int normal_neighbors = 10;
  // [m] neighbours farther than this from the point are not used for its normal; a point
  // with fewer than 3 neighbours left (or a degenerate, linear neighbourhood) has no normal
  // and is not used by point-to-plane ICP.
  double normal_radius = 1.0;
  // A neighbourhood is elongated, and its normal ill-defined about its long axis, when the
  // middle eigenvalue of the covariance is below this share of the largest: a pole, an
  // edge, or the near-field ground where the neighbours all lie on one scan ring. 0.3
  // (rather than 0.01 or 0.1) about halved the mean error on the simulated pairs
  // (docs/mapping-icp.md, "Tuning").
  double min_planarity = 0.3;
};

// "" if valid, else one line per violated constraint: "<field> = <value>. Violated
// constraint: <constraint>".
std::string Validate(const CloudConfig& config);

// What PreparedCloud builds: a source needs only its points; a target needs the KD-tree,
// and its normals for point-to-plane. A keyframe that serves as both (loop closure) is
// prepared as kTreeAndNormals once.
enum class Prepare { kPointsOnly, kTree, kTreeAndNormals };

// A cloud ready for registration: its downsampled points and, as asked for, a KD-tree
// over them and their normals. Build it once per keyframe and register it against many
// sources. Thread-compatible: const methods may be called from several threads at once
// (Align on the same target from several threads is safe). Movable, not copyable.
class PreparedCloud {
 public:
  PreparedCloud();  // an empty cloud (registers as kTooFewPoints)
  // Throws std::invalid_argument with Validate's message if `config` is invalid. Points
  // with a NaN or infinite coordinate are skipped and counted (non_finite()).
  PreparedCloud(std::span<const Eigen::Vector3f> points, const CloudConfig& config,
                Prepare prepare = Prepare::kTreeAndNormals);
  // The same from message points (x, y, z; other fields ignored).
  PreparedCloud(std::span<const msgs::Point> points, const CloudConfig& config,
                Prepare prepare = Prepare::kTreeAndNormals);
  ~PreparedCloud();
  PreparedCloud(PreparedCloud&&) noexcept;
  PreparedCloud& operator=(PreparedCloud&&) noexcept;

  size_t size() const;  // points after downsampling
  bool empty() const { return size() == 0; }
  const std::vector<Eigen::Vector3d>& points() const;
  // One per point when built with normals (unit; zero where undefined), else empty.
  const std::vector<Eigen::Vector3d>& normals() const;
  bool has_normals() const;
  bool has_tree() const;
  size_t valid_normals() const;  // normals that are not zero
  size_t input_size() const;     // points given, including non-finite ones
  size_t non_finite() const;     // points skipped for a NaN or infinite coordinate
  const CloudConfig& config() const;

  // The nearest point to `query` within `max_distance` [m]: its index, or -1 if none (or
  // if the cloud was prepared without a tree).
  // `squared_distance` (may be null) receives its squared distance.
  long Nearest(const Eigen::Vector3d& query, double max_distance,
               double* squared_distance = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

enum class IcpMetric {
  kPointToPlane,  // residual n·(T p − q), the normal n of the target point q
  kPointToPoint,  // residual T p − q
};

// Robust kernels ρ, applied by IRLS as the weight w(r) = ρ'(r)/r with s = kernel_scale:
//   Huber        w = 1 for |r| ≤ s, s/|r| beyond
//   Cauchy       w = 1 / (1 + (r/s)²)
//   GemanMcClure w = s⁴ / (s² + r²)²
//   Tukey        w = (1 − (r/s)²)² for |r| ≤ s, 0 beyond
enum class IcpKernel { kNone, kHuber, kCauchy, kGemanMcClure, kTukey };

struct IcpConfig {
  IcpMetric metric = IcpMetric::kPointToPlane;
  IcpKernel kernel = IcpKernel::kGemanMcClure;
  // [m] scale s of the kernel (its final value with adaptive_scale). 0.05 m: residuals
  // of a right match are the range noise (≈2 cm for the HDL-32E) plus the voxel
  // centroid's offset from the surface (a few cm); GM down-weights a residual of 0.05 m to
  // a quarter, of 0.15 m to 1 %. Chosen over 0.1 and 0.2 on the simulated pairs.
  double kernel_scale = 0.05;
  // Adaptive scale (0 = off, the scale is kernel_scale throughout): the first iteration
  // uses max_correspondence_distance, each next one adaptive_scale · 1.4826 · median|r| of
  // the previous residuals, clamped to [kernel_scale, max_correspondence_distance]. A
  // redescending kernel (Geman–McClure, Tukey) at its final scale from the start rejects
  // the right matches of a guess that is decimetres off (tests/mapping/icp_test.cpp,
  // outliers); annealing lets it act like least squares first and reject outliers at the
  // end. Convergence also waits for the scale to settle (< 2 % change).
  double adaptive_scale = 3.0;
  // [m] a source point farther than this from its nearest target point has no
  // correspondence. Must cover the initial guess's error: odometry between keyframes is
  // off by decimetres; 1 m also takes the identity as the guess for 0.5 m of motion.
  double max_correspondence_distance = 1.0;
  int max_iterations = 50;
  // Converged when an update moves the pose by less than both (translation [m] and
  // rotation [rad]) and the adaptive scale has settled (< 2 % change). 0.5 mm and 1e-4 rad
  // (0.006°): IRLS converges linearly, and on the HDL-32E pair the steps after the first
  // one under 0.5 mm add up to about 1 mm while taking half of the iterations.
  double translation_tolerance = 5e-4;
  double rotation_tolerance = 1e-4;
  // Fewer correspondences than this in an iteration: kTooFewCorrespondences. Also the
  // least number of points either cloud must have (kTooFewPoints).
  int min_correspondences = 20;
  // Degenerate (kDegenerate) when the smallest eigenvalue of the Hessian, with rotation
  // scaled by the source's RMS radius so that both parts are in metres, is below this
  // share of the largest: a direction the scene does not constrain (a single plane, a
  // tunnel).
  double degeneracy_ratio = 1e-3;
  // [m] diverged (kDiverged) when the estimate moves farther than this from the initial
  // guess, or becomes non-finite.
  double max_translation_change = 10.0;
};

std::string Validate(const IcpConfig& config);

enum class IcpStatus {
  kConverged,              // the update fell below the tolerances
  kMaxIterations,          // max_iterations reached first (the estimate may still be good)
  kInvalidConfig,          // Validate(config) failed; message holds its text
  kTooFewPoints,           // a cloud has fewer than min_correspondences points (or normals)
  kTooFewCorrespondences,  // an iteration found fewer than min_correspondences pairs
  kDegenerate,             // the Hessian at the solution has an unconstrained direction
  kDiverged,               // moved more than max_translation_change, or non-finite
};

const char* ToString(IcpStatus status);

struct IcpResult {
  // The estimate; the initial guess when registration failed before the first update.
  Eigen::Isometry3d t_target_source = Eigen::Isometry3d::Identity();
  bool converged = false;  // status == kConverged
  IcpStatus status = IcpStatus::kTooFewPoints;
  // An estimate to judge by its fitness and RMSE: converged, or stopped at max_iterations
  // (still improving, not failed).
  bool usable() const {
    return status == IcpStatus::kConverged || status == IcpStatus::kMaxIterations;
  }
  std::string message;  // why it stopped, with the figures (human-readable)
  int iterations = 0;   // Gauss–Newton updates made
  // At the final estimate: the share of source points (after downsampling) with a target
  // point within max_correspondence_distance (as Open3D's fitness); the correspondences
  // used (point-to-plane: those whose target point has a normal) and their RMS residual
  // (point-to-plane distance or point-to-point distance, as the metric; Open3D's
  // inlier_rmse is always the point distance) [m], unweighted.
  double fitness = 0.0;
  double inlier_rmse = 0.0;
  size_t correspondences = 0;
  // 6×6 information of the estimate over [δt; δθ] of the right perturbation
  // T_target_source · Exp([δt; δθ]) (translation [m] first, then rotation vector [rad]):
  // the Gauss–Newton Hessian JᵀWJ at the solution (W the kernel's weights) divided by the
  // residual variance σ² = Σ w r² / (Σ w − 6). Zero when no solution was found.
  // g2o's EDGE_SE3 error is [t; q_vec] with q_vec ≈ δθ/2, so for a g2o edge use
  // D·information·D with D = diag(1, 1, 1, 2, 2, 2): the rotation block × 4, the
  // off-diagonal blocks × 2. Treats correspondences as independent, so it is optimistic.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  // The smallest eigenvalue of the scaled Hessian over its largest (see degeneracy_ratio);
  // its eigenvector is the least constrained direction.
  double eigenvalue_ratio = 0.0;
  double kernel_scale = 0.0;  // [m] the kernel's scale at the end (adaptive_scale)
  Eigen::Matrix<double, 6, 1> weakest_direction = Eigen::Matrix<double, 6, 1>::Zero();
};

// Registers `source` to `target` from `initial_guess` (T_target_source, e.g. from
// odometry). The target needs a tree, and normals for point-to-plane (else
// kInvalidConfig); the source only its points.
// Never throws for bad data: failures are a result with converged = false and a status.
IcpResult Align(const PreparedCloud& target, const PreparedCloud& source,
                const Eigen::Isometry3d& initial_guess, const IcpConfig& config = {});

// Convenience: prepares both clouds with `cloud` (normals on the target only) and aligns.
IcpResult Align(std::span<const Eigen::Vector3f> target, std::span<const Eigen::Vector3f> source,
                const Eigen::Isometry3d& initial_guess, const IcpConfig& config = {},
                const CloudConfig& cloud = {});
IcpResult Align(std::span<const msgs::Point> target, std::span<const msgs::Point> source,
                const Eigen::Isometry3d& initial_guess, const IcpConfig& config = {},
                const CloudConfig& cloud = {});

// x, y, z of message points.
std::vector<Eigen::Vector3f> ToVectors(std::span<const msgs::Point> points);

}  // namespace navgraph::mapping
