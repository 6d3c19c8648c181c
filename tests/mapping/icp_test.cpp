// ICP (nodes/mapping/icp.hpp) on synthetic scenes with known answers, its failure results
// and its information matrix; and on the real HDL-32E pair against the data's reference.
#include "mapping/icp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <vector>

#include "io/cloud_io.hpp"
#include "mapping/voxel_grid.hpp"

namespace navgraph::mapping {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A street-like scene sampled at random: ground, two facades with a recess, a box (a
// parked car), a pole and a cross wall, so that all six degrees of freedom are
// constrained. Each call draws new points (a second scan sees other points of the same
// surfaces). `noise` [m] is added along each axis.
std::vector<Eigen::Vector3f> StreetScene(std::mt19937_64& rng, size_t n, double noise) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, noise > 0 ? noise : 1.0);
  std::vector<Eigen::Vector3f> out;
  out.reserve(n);
  while (out.size() < n) {
    const double a = u(rng), b = u(rng);
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    switch (static_cast<int>(u(rng) * 7)) {
      case 0:
      case 1:
        p = {-20 + 40 * a, -8 + 16 * b, 0.0};  // ground
        break;
      case 2:
        p = {-20 + 40 * a, 6.0 + (a > 0.4 && a < 0.6 ? 1.5 : 0.0), 10 * b};  // facade, recess
        break;
      case 3:
        p = {-20 + 40 * a, -6.0, 8 * b};  // facade
        break;
      case 4: {  // car: a 4 × 1.8 × 1.4 box at (3, 2)
        const int face = static_cast<int>(u(rng) * 3);
        if (face == 0) p = {1 + 4 * a, 1.1 + 1.8 * b, 1.4};
        if (face == 1) p = {1 + 4 * a, 1.1, 1.4 * b};
        if (face >= 2) p = {1.0, 1.1 + 1.8 * a, 1.4 * b};
        break;
      }
      case 5: {  // pole r = 0.15 at (-4, -3)
        const double phi = 2 * M_PI * a;
        p = {-4 + 0.15 * std::cos(phi), -3 + 0.15 * std::sin(phi), 5 * b};
        break;
      }
      default:
        p = {15.0, -6 + 12 * a, 6 * b};  // cross wall
        break;
    }
    if (noise > 0) p += Eigen::Vector3d(g(rng), g(rng), g(rng));
    out.push_back(p.cast<float>());
  }
  return out;
}

std::vector<Eigen::Vector3f> Transformed(const std::vector<Eigen::Vector3f>& in,
                                         const Eigen::Isometry3d& t) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(in.size());
  for (const auto& p : in) out.push_back((t * p.cast<double>()).cast<float>());
  return out;
}

Eigen::Isometry3d Pose(double x, double y, double z, double roll, double pitch, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, z);
  return t;
}

double TranslationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.inverse() * b).translation().norm();
}
double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd((a.inverse() * b).linear()).angle() / kDeg;
}

// A scene pair: the target, and the source = the scene seen from T_target_source = truth
// (source points are truth⁻¹ · scene points), each with its own sampling and noise.
struct Pair {
  std::vector<Eigen::Vector3f> target, source;
  Eigen::Isometry3d truth;
};

Pair MakePair(uint64_t seed, const Eigen::Isometry3d& truth, size_t n = 60000,
              double noise = 0.01) {
  std::mt19937_64 rng(seed);
  Pair p;
  p.truth = truth;
  p.target = StreetScene(rng, n, noise);
  p.source = Transformed(StreetScene(rng, n, noise), truth.inverse());
  return p;
}

TEST(IcpConfig, DefaultsAreValid) {
  EXPECT_EQ(Validate(IcpConfig{}), "");
  EXPECT_EQ(Validate(CloudConfig{}), "");
}

TEST(IcpConfig, ValidateNamesFieldValueAndConstraint) {
  IcpConfig c;
  c.kernel_scale = -1;
  c.max_iterations = 0;
  c.max_correspondence_distance = std::numeric_limits<double>::quiet_NaN();
  const std::string msg = Validate(c);
  EXPECT_NE(msg.find("kernel_scale = -1. Violated constraint: 0 < kernel_scale < inf"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("max_iterations = 0. Violated constraint: max_iterations >= 1"),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("max_correspondence_distance = nan."), std::string::npos) << msg;
  CloudConfig cc;
  cc.normal_neighbors = 2;
  EXPECT_EQ(Validate(cc), "normal_neighbors = 2. Violated constraint: normal_neighbors >= 3");
  EXPECT_THROW(PreparedCloud(std::span<const Eigen::Vector3f>(), cc), std::invalid_argument);
  // Align reports an invalid config as a result.
  const Pair p = MakePair(1, Eigen::Isometry3d::Identity(), 2000);
  const IcpResult r = Align(p.target, p.source, Eigen::Isometry3d::Identity(), c);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.status, IcpStatus::kInvalidConfig);
  EXPECT_EQ(r.message, msg);
}

TEST(VoxelDownsample, CentroidPerVoxelAndNonFiniteCounted) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector3f> pts = {
      {0.1f, 0.1f, 0.1f}, {0.3f, 0.3f, 0.3f}, {1.2f, 0.1f, 0.1f}, {nan, 0, 0}, {-0.1f, 0, 0}};
  VoxelDownsampleStats stats;
  const auto out = VoxelDownsample(pts, 0.5, &stats);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_NEAR((out[0] - Eigen::Vector3d(0.2, 0.2, 0.2)).norm(), 0, 1e-6);  // centroid
  EXPECT_NEAR(out[1].x(), 1.2, 1e-6);
  EXPECT_NEAR(out[2].x(), -0.1, 1e-6);  // x < 0 is its own voxel (floor, not truncation)
  EXPECT_EQ(stats.input, 5u);
  EXPECT_EQ(stats.non_finite, 1u);
  EXPECT_EQ(stats.output, 3u);
  EXPECT_EQ(VoxelDownsample(pts, 0.0).size(), 4u);  // no downsampling, NaN still skipped
}

TEST(Icp, IdenticalCloudsGiveTheIdentity) {
  std::mt19937_64 rng(2);
  const auto cloud = StreetScene(rng, 40000, 0.01);
  const IcpResult r = Align(cloud, cloud, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_LT(r.t_target_source.translation().norm(), 1e-6);
  EXPECT_LT(RotationErrorDeg(r.t_target_source, Eigen::Isometry3d::Identity()), 1e-5);
  EXPECT_DOUBLE_EQ(r.fitness, 1.0);
  EXPECT_LT(r.inlier_rmse, 1e-6);
  EXPECT_LE(r.iterations, 2);
}

TEST(Icp, RecoversAKnownTransformOfAStructuredScene) {
  const Pair p = MakePair(3, Pose(0.6, -0.3, 0.05, 1.0 * kDeg, -0.5 * kDeg, 4.0 * kDeg));
  const IcpResult r = Align(p.target, p.source, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_LT(TranslationError(r.t_target_source, p.truth), 0.005);
  EXPECT_LT(RotationErrorDeg(r.t_target_source, p.truth), 0.05);
  EXPECT_GT(r.fitness, 0.95);
  EXPECT_LT(r.inlier_rmse, 0.02);
  // The information matrix is symmetric positive definite: every direction constrained.
  EXPECT_LT((r.information - r.information.transpose()).norm(), 1e-9 * r.information.norm());
  using Solver = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>;
  EXPECT_GT(Solver(r.information).eigenvalues().minCoeff(), 0.0);
  EXPECT_GT(r.eigenvalue_ratio, IcpConfig{}.degeneracy_ratio);
}

TEST(Icp, PointToPointOptionRecoversTheTransform) {
  const Pair p = MakePair(4, Pose(0.3, 0.2, -0.05, 0.0, 0.5 * kDeg, -2.0 * kDeg));
  IcpConfig c;
  c.metric = IcpMetric::kPointToPoint;
  c.max_iterations = 200;
  const IcpResult r = Align(p.target, p.source, Eigen::Isometry3d::Identity(), c);
  ASSERT_TRUE(r.converged) << r.message;
  // Point-to-point matches voxel centroids of two different samplings, so it is less
  // exact than point-to-plane (a residual of half a voxel along the surface).
  EXPECT_LT(TranslationError(r.t_target_source, p.truth), 0.02);
  EXPECT_LT(RotationErrorDeg(r.t_target_source, p.truth), 0.1);
}

class IcpKernels : public ::testing::TestWithParam<IcpKernel> {};

TEST_P(IcpKernels, ResistsTwentyPercentOutliers) {
  Pair p = MakePair(5, Pose(0.5, 0.1, 0.0, 0.0, 0.0, 3.0 * kDeg));
  // 20 % of each cloud replaced by points drawn uniformly in the scene's box (clutter,
  // people, spurious returns).
  std::mt19937_64 rng(55);
  std::uniform_real_distribution<float> ux(-20, 20), uy(-8, 8), uz(0, 10);
  for (auto* cloud : {&p.target, &p.source}) {
    const size_t n = cloud->size() / 5;
    for (size_t i = 0; i < n; ++i) (*cloud)[i] = {ux(rng), uy(rng), uz(rng)};
  }
  IcpConfig c;
  c.kernel = GetParam();
  const IcpResult r = Align(p.target, p.source, Eigen::Isometry3d::Identity(), c);
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_LT(TranslationError(r.t_target_source, p.truth), 0.01) << r.message;
  EXPECT_LT(RotationErrorDeg(r.t_target_source, p.truth), 0.05) << r.message;
}

INSTANTIATE_TEST_SUITE_P(Kernels, IcpKernels,
                         ::testing::Values(IcpKernel::kHuber, IcpKernel::kCauchy,
                                           IcpKernel::kGemanMcClure, IcpKernel::kTukey));

TEST(Icp, RobustKernelBeatsPlainLeastSquaresOnOutliers) {
  Pair p = MakePair(6, Pose(0.5, 0.1, 0.0, 0.0, 0.0, 3.0 * kDeg));
  std::mt19937_64 rng(66);
  std::uniform_real_distribution<float> ux(-20, 20), uy(-8, 8), uz(0, 10);
  for (auto* cloud : {&p.target, &p.source}) {
    const size_t n = cloud->size() / 5;
    for (size_t i = 0; i < n; ++i) (*cloud)[i] = {ux(rng), uy(rng), uz(rng)};
  }
  IcpConfig plain;
  plain.kernel = IcpKernel::kNone;
  const IcpResult r0 = Align(p.target, p.source, Eigen::Isometry3d::Identity(), plain);
  const IcpResult r1 = Align(p.target, p.source, Eigen::Isometry3d::Identity(), IcpConfig{});
  const double e0 = TranslationError(r0.t_target_source, p.truth);
  const double e1 = TranslationError(r1.t_target_source, p.truth);
  EXPECT_LT(e1, e0) << "plain " << e0 << " m, Geman-McClure " << e1 << " m";
}

TEST(Icp, ASinglePlaneIsReportedDegenerateWithItsFreeDirections) {
  // Ground only: x, y and the yaw are unconstrained. Documented behaviour: status
  // kDegenerate (converged = false), the estimate and information matrix still returned;
  // the weakest direction lies in the free subspace (no z, roll or pitch component).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> u(-15, 15);
  std::normal_distribution<float> g(0, 0.01f);
  std::vector<Eigen::Vector3f> target, source;
  for (int i = 0; i < 30000; ++i) target.emplace_back(u(rng), u(rng), g(rng));
  for (int i = 0; i < 30000; ++i) source.emplace_back(u(rng), u(rng), 0.1f + g(rng));
  const IcpResult r = Align(target, source, Eigen::Isometry3d::Identity());
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.status, IcpStatus::kDegenerate) << r.message;
  EXPECT_LT(r.eigenvalue_ratio, IcpConfig{}.degeneracy_ratio);
  const auto& w = r.weakest_direction;
  EXPECT_LT(std::abs(w(2)) + std::abs(w(3)) + std::abs(w(4)), 0.05) << w.transpose();
  // The constrained direction (z) is still estimated.
  EXPECT_NEAR(r.t_target_source.translation().z(), -0.1, 0.005);
  // The information matrix shows it: three eigenvalues near zero, three large.
  using Solver = Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>>;
  const Eigen::Matrix<double, 6, 1> ev = Solver(r.information).eigenvalues();
  EXPECT_LT(ev(2), 1e-3 * ev(5)) << ev.transpose();
  EXPECT_GT(ev(3), 1e-2 * ev(5)) << ev.transpose();
}

TEST(Icp, EmptySingleAndNanInputsGiveDefinedResults) {
  const std::vector<Eigen::Vector3f> none;
  const std::vector<Eigen::Vector3f> one = {{1, 2, 3}};
  const Eigen::Isometry3d guess = Pose(0.1, 0, 0, 0, 0, 0.01);
  for (const auto* t : {&none, &one}) {
    for (const auto* s : {&none, &one}) {
      const IcpResult r = Align(*t, *s, guess);
      EXPECT_FALSE(r.converged);
      EXPECT_EQ(r.status, IcpStatus::kTooFewPoints) << r.message;
      EXPECT_TRUE(r.t_target_source.isApprox(guess));
      EXPECT_EQ(r.information, (Eigen::Matrix<double, 6, 6>::Zero()));
    }
  }
  EXPECT_TRUE(PreparedCloud().empty());
  EXPECT_EQ(PreparedCloud().Nearest(Eigen::Vector3d::Zero(), 1.0), -1);
  // NaN points are skipped and counted; the rest registers as usual.
  Pair p = MakePair(8, Pose(0.2, 0.0, 0.0, 0.0, 0.0, 1.0 * kDeg), 30000);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 0; i < 1000; ++i) {
    p.target[i * 7].y() = nan;
    p.source[i * 11].z() = std::numeric_limits<float>::infinity();
  }
  const PreparedCloud target(p.target, CloudConfig{});
  const PreparedCloud source(p.source, CloudConfig{}, Prepare::kPointsOnly);
  EXPECT_EQ(target.non_finite(), 1000u);
  EXPECT_EQ(source.non_finite(), 1000u);
  EXPECT_EQ(target.input_size(), 30000u);
  const IcpResult r = Align(target, source, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_LT(TranslationError(r.t_target_source, p.truth), 0.005);
  // All points NaN: too few points, not a crash.
  const std::vector<Eigen::Vector3f> nans(100, Eigen::Vector3f(nan, nan, nan));
  EXPECT_EQ(Align(nans, nans, guess).status, IcpStatus::kTooFewPoints);
}

TEST(Icp, DisjointCloudsHaveTooFewCorrespondences) {
  const Pair p = MakePair(9, Eigen::Isometry3d::Identity(), 5000);
  const IcpResult r = Align(p.target, p.source, Pose(100, 0, 0, 0, 0, 0));
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.status, IcpStatus::kTooFewCorrespondences) << r.message;
}

TEST(Icp, PointToPlaneNeedsATargetWithNormals) {
  const Pair p = MakePair(10, Eigen::Isometry3d::Identity(), 5000);
  const PreparedCloud target(p.target, CloudConfig{}, Prepare::kTree);
  const PreparedCloud source(p.source, CloudConfig{}, Prepare::kPointsOnly);
  const IcpResult r = Align(target, source, Eigen::Isometry3d::Identity());
  EXPECT_EQ(r.status, IcpStatus::kInvalidConfig);
  EXPECT_EQ(r.message, "metric = point-to-plane needs a target prepared with normals");
  IcpConfig c;
  c.metric = IcpMetric::kPointToPoint;
  EXPECT_TRUE(Align(target, source, Eigen::Isometry3d::Identity(), c).converged);
  // A target without its tree cannot be searched, whatever the metric.
  EXPECT_EQ(Align(source, source, Eigen::Isometry3d::Identity(), c).status,
            IcpStatus::kInvalidConfig);
}

TEST(Icp, APreparedTargetIsReusedForManySources) {
  std::mt19937_64 rng(11);
  const auto scene = StreetScene(rng, 50000, 0.01);
  const PreparedCloud target(scene, CloudConfig{});
  for (int k = 0; k < 3; ++k) {
    const Eigen::Isometry3d truth = Pose(0.2 * k, -0.1 * k, 0, 0, 0, (k - 1) * 2.0 * kDeg);
    const auto src = Transformed(StreetScene(rng, 50000, 0.01), truth.inverse());
    const PreparedCloud source(src, CloudConfig{}, Prepare::kPointsOnly);
    const IcpResult a = Align(target, source, Eigen::Isometry3d::Identity());
    const IcpResult b = Align(scene, src, Eigen::Isometry3d::Identity());
    ASSERT_TRUE(a.converged) << a.message;
    EXPECT_TRUE(a.t_target_source.isApprox(b.t_target_source, 1e-12));  // same answer
    EXPECT_LT(TranslationError(a.t_target_source, truth), 0.005);
  }
}

// The information matrix is the Hessian JᵀJ / σ² in the right-perturbation frame
// T·Exp([δt; δθ]): checked against a numerical Jacobian of the point-to-plane residuals
// (with the correspondences of the solution, no kernel).
TEST(Icp, InformationIsTheRightPerturbationHessianOverTheResidualVariance) {
  const Pair p = MakePair(12, Pose(0.4, 0.3, 0.1, 2 * kDeg, -1 * kDeg, 20 * kDeg), 30000);
  const PreparedCloud target(p.target, CloudConfig{});
  const PreparedCloud source(p.source, CloudConfig{}, Prepare::kPointsOnly);
  IcpConfig c;
  c.kernel = IcpKernel::kNone;
  const IcpResult r = Align(target, source, p.truth, c);
  ASSERT_TRUE(r.converged) << r.message;
  const Eigen::Isometry3d t = r.t_target_source;
  auto perturbed = [&](const Eigen::Matrix<double, 6, 1>& d) {
    Eigen::Isometry3d e = Eigen::Isometry3d::Identity();
    const double a = d.tail<3>().norm();
    if (a > 0) e.linear() = Eigen::AngleAxisd(a, d.tail<3>() / a).toRotationMatrix();
    e.translation() = d.head<3>();  // first order: Exp's V(θ)·δt = δt
    return t * e;
  };
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  double sum_r2 = 0;
  size_t n = 0;
  for (const Eigen::Vector3d& ps : source.points()) {
    const long j = target.Nearest(t * ps, c.max_correspondence_distance);
    if (j < 0 || target.normals()[j].isZero()) continue;
    const Eigen::Vector3d& q = target.points()[j];
    const Eigen::Vector3d& nrm = target.normals()[j];
    Eigen::Matrix<double, 1, 6> jac;
    for (int k = 0; k < 6; ++k) {
      Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
      d(k) = 1e-6;
      jac(k) = (nrm.dot(perturbed(d) * ps - q) - nrm.dot(perturbed(-d) * ps - q)) / 2e-6;
    }
    h += jac.transpose() * jac;
    const double res = nrm.dot(t * ps - q);
    sum_r2 += res * res;
    ++n;
  }
  ASSERT_EQ(n, r.correspondences);
  const double variance = sum_r2 / (static_cast<double>(n) - 6.0);
  const Eigen::Matrix<double, 6, 6> expected = h / variance;
  EXPECT_LT((r.information - expected).norm(), 1e-5 * expected.norm());
}

// The real HDL-32E pair (koide3/fast_gicp data) from the identity: within 1 cm / 0.25° of
// small_gicp's refined T_target_source. Independent methods reach its translation within
// ≈7 mm; its rotation is less sharp (relative.txt differs from it by 0.22°, and on the same
// clouds Open3D lands 0.11° from it, PCL ICP 0.23°, PCL GICP 0.32°: docs/mapping-icp.md).
Eigen::Isometry3d ReadMatrix(const std::string& path) {
  std::ifstream in(path);
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) in >> m(i / 4, i % 4);
  EXPECT_TRUE(in.good() || in.eof()) << path;
  Eigen::Isometry3d t;
  t.matrix() = m;
  return t;
}

TEST(IcpRealData, Hdl32ePairMatchesTheReference) {
  const std::string dir = NAVGRAPH_DATA_DIR "/scans/hdl32e-pair/";
  const auto target = io::ReadPcd(dir + "251370668.pcd");
  const auto source = io::ReadPcd(dir + "251371071.pcd");
  const Eigen::Isometry3d reference = ReadMatrix(dir + "small_gicp_T_target_source.txt");
  const IcpResult r = Align(target, source, Eigen::Isometry3d::Identity());
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_LT(TranslationError(r.t_target_source, reference), 0.01) << r.message;
  EXPECT_LT(RotationErrorDeg(r.t_target_source, reference), 0.25) << r.message;
}

}  // namespace
}  // namespace navgraph::mapping
