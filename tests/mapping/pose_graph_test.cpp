// The pose-graph optimiser (paper Sec. 5.1): analytic Jacobians against numerical ones,
// synthetic graphs with known truth, robust kernels, GN against LM, the options, and the
// best known χ² of two standard benchmarks (shared data, not timed).

#include "mapping/pose_graph.hpp"

#include <gtest/gtest.h>

#include <random>
#include <string>

#include "mapping/pose_graph_io.hpp"
#include "mapping/pose_graph_math.hpp"
#include "navgraph/base/angle.hpp"
#include "pose_graph_synthetic.hpp"

namespace navgraph::mapping {
namespace {

using testing::MakeLoop2D;
using testing::MakeLoop3D;

Se2::State RandomSe2(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-5.0, 5.0), a(-3.1, 3.1);
  return MakeSe2(u(rng), u(rng), a(rng));
}

Se3::State RandomSe3(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::normal_distribution<double> n(0.0, 1.0);
  Se3::State s;
  s.t = {u(rng), u(rng), u(rng)};
  s.q = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
  return s;
}

// Central differences of the error over the manifold update Δ, per column.
template <class Space, class State>
Eigen::Matrix<double, Space::kDof, Space::kDof> NumericJacobian(const State& z_inv, const State& a,
                                                                const State& b, bool wrt_a) {
  constexpr int D = Space::kDof;
  const double h = 1e-6;
  Eigen::Matrix<double, D, D> j;
  for (int c = 0; c < D; ++c) {
    double d[D] = {};
    d[c] = h;
    const State ap = wrt_a ? Oplus(a, d) : a, bp = wrt_a ? b : Oplus(b, d);
    d[c] = -h;
    const State am = wrt_a ? Oplus(a, d) : a, bm = wrt_a ? b : Oplus(b, d);
    auto ep = EdgeError(z_inv, ap, bp), em = EdgeError(z_inv, am, bm);
    if constexpr (D == 3) {  // the angle difference across the ±π cut
      ep[2] = em[2] + base::WrapAngle(ep[2] - em[2]);
    }
    j.col(c) = (ep - em) / (2 * h);
  }
  return j;
}

TEST(PoseGraphJacobian, Se2AnalyticMatchesNumeric) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Se2::State z_inv = RandomSe2(rng), a = RandomSe2(rng), b = RandomSe2(rng);
    Eigen::Vector3d e;
    Eigen::Matrix3d ja, jb;
    Linearize(z_inv, a, b, &e, &ja, &jb);
    EXPECT_LT((e - EdgeError(z_inv, a, b)).norm(), 1e-12);
    EXPECT_LT((ja - NumericJacobian<Se2>(z_inv, a, b, true)).cwiseAbs().maxCoeff(), 1e-6)
        << "trial " << trial << "\n"
        << ja;
    EXPECT_LT((jb - NumericJacobian<Se2>(z_inv, a, b, false)).cwiseAbs().maxCoeff(), 1e-6)
        << "trial " << trial << "\n"
        << jb;
  }
}

TEST(PoseGraphJacobian, Se3AnalyticMatchesNumeric) {
  std::mt19937 rng(11);
  int checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Se3::State z_inv = RandomSe3(rng), a = RandomSe3(rng), b = RandomSe3(rng);
    Eigen::Matrix<double, 6, 1> e;
    Eigen::Matrix<double, 6, 6> ja, jb;
    Linearize(z_inv, a, b, &e, &ja, &jb);
    EXPECT_LT((e - EdgeError(z_inv, a, b)).norm(), 1e-12);
    // Near w = 0 the sign convention flips the error: no derivative there.
    const Eigen::Quaterniond qe = z_inv.q * a.q.conjugate() * b.q;
    if (std::abs(qe.w()) < 1e-3) continue;
    ++checked;
    EXPECT_LT((ja - NumericJacobian<Se3>(z_inv, a, b, true)).cwiseAbs().maxCoeff(), 1e-6)
        << "trial " << trial << "\n"
        << ja << "\n\n"
        << NumericJacobian<Se3>(z_inv, a, b, true);
    EXPECT_LT((jb - NumericJacobian<Se3>(z_inv, a, b, false)).cwiseAbs().maxCoeff(), 1e-6)
        << "trial " << trial << "\n"
        << jb;
  }
  EXPECT_GT(checked, 190);
}

TEST(PoseGraphError, MatchesTheG2oDefinition) {
  // e = t2v(Z⁻¹·Xa⁻¹·Xb) by 4x4 matrices, independently of the State arithmetic.
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Se3::State z = RandomSe3(rng), a = RandomSe3(rng), b = RandomSe3(rng);
    const Eigen::Isometry3d e_pose =
        Se3::ToPose(z).inverse() * Se3::ToPose(a).inverse() * Se3::ToPose(b);
    Eigen::Quaterniond q(e_pose.linear());
    if (q.w() < 0) q.coeffs() *= -1.0;
    const auto e = EdgeError(Inverse(z), a, b);
    EXPECT_LT((e.head<3>() - e_pose.translation()).norm(), 1e-9);
    EXPECT_LT((e.tail<3>() - q.vec()).norm(), 1e-9);
  }
  EXPECT_DOUBLE_EQ(base::WrapAngle(-std::numbers::pi), std::numbers::pi);
  EXPECT_DOUBLE_EQ(base::WrapAngle(3 * std::numbers::pi), std::numbers::pi);
  EXPECT_NEAR(base::WrapAngle(2 * std::numbers::pi + 0.5), 0.5, 1e-15);
}

double MaxPositionError2D(const testing::Synthetic2D& s) {
  double m = 0.0;
  for (int i = 0; i < s.graph.NumVertices(); ++i) {
    const Pose2 p = s.graph.Estimate(i);
    m = std::max(m, (Eigen::Vector2d(p.x, p.y) - s.truth[i].t).norm());
  }
  return m;
}

double MaxPositionError3D(const testing::Synthetic3D& s) {
  double m = 0.0;
  for (int i = 0; i < s.graph.NumVertices(); ++i) {
    m = std::max(m, (s.graph.Estimate(i).translation() - s.truth[i].t).norm());
  }
  return m;
}

TEST(PoseGraphOptimize, NoiseFree2DReachesZeroAndTheTruth) {
  auto s = MakeLoop2D(40, 3, 0.0, 0.0, 1);
  // Perturb the initial estimates (the first vertex, the gauge, stays).
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 0.3);
  for (int i = 1; i < s.graph.NumVertices(); ++i) {
    const Pose2 p = Se2::ToPose(s.truth[i]);
    s.graph.SetEstimate(i, {p.x + n(rng), p.y + n(rng), p.theta + 0.3 * n(rng)});
  }
  ASSERT_GT(s.graph.Chi2(), 1e3);
  const Summary r = s.graph.Optimize();
  EXPECT_TRUE(r.converged()) << r.message;
  EXPECT_LT(r.final_chi2, 1e-12);
  EXPECT_LT(MaxPositionError2D(s), 1e-8);
  for (int i = 0; i < s.graph.NumVertices(); ++i) {
    EXPECT_NEAR(base::WrapAngle(s.graph.Estimate(i).theta - s.truth[i].theta), 0.0, 1e-9);
  }
}

TEST(PoseGraphOptimize, NoiseFree3DReachesZeroAndTheTruth) {
  auto s = MakeLoop3D(30, 3, 0.0, 0.0, 2);
  std::mt19937 rng(6);
  for (int i = 1; i < s.graph.NumVertices(); ++i) {
    std::normal_distribution<double> n(0.0, 0.1);
    const double d[6] = {n(rng), n(rng), n(rng), n(rng), n(rng), n(rng)};
    s.graph.SetEstimate(i, Se3::ToPose(Oplus(s.truth[i], d)));
  }
  ASSERT_GT(s.graph.Chi2(), 1e3);
  const Summary r = s.graph.Optimize();
  EXPECT_TRUE(r.converged()) << r.message;
  EXPECT_LT(r.final_chi2, 1e-12);
  EXPECT_LT(MaxPositionError3D(s), 1e-8);
  for (int i = 0; i < s.graph.NumVertices(); ++i) {
    EXPECT_TRUE(s.graph.Estimate(i).linear().isApprox(s.truth[i].q.toRotationMatrix(), 1e-9));
  }
}

TEST(PoseGraphOptimize, NoisyLoopsConverge) {
  for (Method method : {Method::kGaussNewton, Method::kLevenbergMarquardt}) {
    auto s2 = MakeLoop2D(50, 3, 0.05, 0.01, 3);
    OptimizerOptions o;
    o.method = method;
    const double before = MaxPositionError2D(s2);
    const Summary r2 = s2.graph.Optimize(o);
    EXPECT_TRUE(r2.converged()) << r2.message;
    EXPECT_LT(r2.final_chi2, r2.initial_chi2 * 1e-2);
    // χ² at the optimum is about (measurements − unknowns)·... ≈ the residual dof count.
    const double dof = 3.0 * s2.graph.NumEdges() - 3.0 * (s2.graph.NumVertices() - 1);
    EXPECT_LT(r2.final_chi2, 2.0 * dof);
    EXPECT_LT(MaxPositionError2D(s2), 0.5 * before);
    ASSERT_FALSE(r2.per_iteration.empty());
    EXPECT_DOUBLE_EQ(r2.per_iteration.back().chi2, r2.final_chi2);

    auto s3 = MakeLoop3D(40, 3, 0.05, 0.01, 4);
    const Summary r3 = s3.graph.Optimize(o);
    EXPECT_TRUE(r3.converged()) << r3.message;
    const double dof3 = 6.0 * s3.graph.NumEdges() - 6.0 * (s3.graph.NumVertices() - 1);
    EXPECT_LT(r3.final_chi2, 2.0 * dof3);
    EXPECT_NEAR(r3.final_chi2, s3.graph.Chi2(), 1e-9 * r3.final_chi2);
  }
}

TEST(PoseGraphOptimize, LmAndGnAgreeOnAWellConditionedProblem) {
  auto gn = MakeLoop3D(40, 3, 0.02, 0.005, 9);
  auto lm = gn;
  OptimizerOptions o;
  o.relative_chi2_tolerance = 1e-12;
  o.method = Method::kGaussNewton;
  const Summary a = gn.graph.Optimize(o);
  o.method = Method::kLevenbergMarquardt;
  const Summary b = lm.graph.Optimize(o);
  ASSERT_TRUE(a.converged()) << a.message;
  ASSERT_TRUE(b.converged()) << b.message;
  EXPECT_NEAR(a.final_chi2, b.final_chi2, 1e-6 * a.final_chi2);
  for (int i = 0; i < gn.graph.NumVertices(); ++i) {
    EXPECT_LT((gn.graph.Estimate(i).translation() - lm.graph.Estimate(i).translation()).norm(),
              1e-5);
  }
  // Marquardt's diagonal scaling: the same optimum.
  auto marquardt = MakeLoop3D(40, 3, 0.02, 0.005, 9);
  o.lm_diagonal_scaling = true;
  const Summary c = marquardt.graph.Optimize(o);
  ASSERT_TRUE(c.converged()) << c.message;
  EXPECT_NEAR(c.final_chi2, a.final_chi2, 1e-6 * a.final_chi2);
}

TEST(PoseGraphOptimize, AndersonAccelerationReachesTheSameOptimum) {
  auto plain = MakeLoop3D(40, 3, 0.1, 0.05, 21);
  auto accelerated = plain;
  OptimizerOptions o;
  o.relative_chi2_tolerance = 1e-12;
  o.anderson_memory = 0;
  const Summary a = plain.graph.Optimize(o);
  o.anderson_memory = 10;
  const Summary b = accelerated.graph.Optimize(o);
  ASSERT_TRUE(a.converged()) << a.message;
  ASSERT_TRUE(b.converged()) << b.message;
  EXPECT_NEAR(a.final_chi2, b.final_chi2, 1e-8 * a.final_chi2);
  EXPECT_LE(b.iterations, a.iterations + 1);
}

// A wrong loop closure (two poses half a lap apart claimed to coincide) wrecks the
// least-squares map; a robust kernel on the loop closures down-weights it.
TEST(PoseGraphOptimize, RobustKernelDownWeightsAWrongLoopClosure) {
  for (auto kernel : {RobustKernel::Huber(1.0), RobustKernel::Cauchy(1.0)}) {
    auto plain = MakeLoop2D(50, 2, 0.02, 0.005, 12);
    Eigen::Matrix3d info = plain.graph.edges().back().information;
    plain.graph.AddEdge(10, 85, Pose2{}, info);
    auto robust = plain;
    for (int k = plain.graph.NumEdges() - 50 - 1; k < plain.graph.NumEdges(); ++k) {
      robust.graph.SetKernel(k, kernel);  // every loop closure, the wrong one included
    }
    OptimizerOptions o;
    o.method = Method::kLevenbergMarquardt;
    o.max_iterations = 200;
    plain.graph.Optimize(o);
    const Summary r = robust.graph.Optimize(o);
    EXPECT_NE(r.termination, Termination::kLinearSolverFailed) << r.message;
    const double wrecked = MaxPositionError2D(plain);
    const double kept = MaxPositionError2D(robust);
    EXPECT_GT(wrecked, 1.0);
    EXPECT_LT(kept, 0.3) << "kernel " << static_cast<int>(kernel.type);
    EXPECT_LT(kept, 0.2 * wrecked);
    // The robust cost is what was minimised; it stays below the plain χ².
    EXPECT_LT(r.final_robust_cost, r.final_chi2);
  }
}

TEST(PoseGraphOptimize, StructureIsAnalysedOnceAndReusedUntilItChanges) {
  auto s = MakeLoop2D(30, 2, 0.05, 0.01, 8);
  const Summary first = s.graph.Optimize();
  EXPECT_FALSE(first.symbolic_reused);
  s.graph.SetEstimate(5, Pose2{1, 2, 0.3});
  const Summary second = s.graph.Optimize();  // warm start, same structure
  EXPECT_TRUE(second.symbolic_reused);
  EXPECT_NEAR(second.final_chi2, first.final_chi2, 1e-6 * first.final_chi2);
  // Incremental: a new pose and its odometry edge change the structure.
  const Pose2 last = s.graph.Estimate(59);
  s.graph.AddVertex(60, Pose2{last.x + 1.0, last.y, last.theta});
  s.graph.AddEdge(59, 60, Pose2{1.0, 0.0, 0.0}, s.graph.edges().front().information);
  const Summary third = s.graph.Optimize();
  EXPECT_FALSE(third.symbolic_reused);
  EXPECT_TRUE(third.converged()) << third.message;
  EXPECT_EQ(third.vertices, 61);
}

TEST(PoseGraphOptimize, FixedVerticesStayAndNothingToOptimizeIsAResult) {
  auto s = MakeLoop2D(20, 2, 0.05, 0.01, 10);
  const Pose2 fixed = s.graph.Estimate(7);
  s.graph.SetFixed(7, true);
  const Summary r = s.graph.Optimize();
  EXPECT_TRUE(r.converged()) << r.message;
  EXPECT_EQ(s.graph.Estimate(7).x, fixed.x);
  EXPECT_EQ(s.graph.Estimate(7).theta, fixed.theta);

  PoseGraph2D one;
  one.AddVertex(0, {});
  EXPECT_EQ(one.Optimize().termination, Termination::kNothingToOptimize);
}

TEST(PoseGraphOptimize, AGaugeLeftFreeIsALinearSolverFailureNotACrash) {
  // Two vertices without an edge between them: the second is unconstrained.
  PoseGraph2D g;
  g.AddVertex(0, {});
  g.AddVertex(1, {1.5, 0, 0});
  g.AddVertex(2, {2, 0, 0});
  g.AddEdge(0, 1, Pose2{1, 0, 0}, Eigen::Matrix3d::Identity());
  const Summary r = g.Optimize();
  EXPECT_EQ(r.termination, Termination::kLinearSolverFailed);
  EXPECT_NE(r.message.find("not positive definite"), std::string::npos) << r.message;
}

TEST(PoseGraphOptions, DefaultsAreValidAndABadFieldNamesItself) {
  EXPECT_EQ(OptimizerOptions{}.Validate(), "");
  OptimizerOptions o;
  o.max_iterations = -3;
  EXPECT_EQ(o.Validate(), "max_iterations = -3. Violated constraint: >= 0");
  o = {};
  o.relative_chi2_tolerance = -1e-3;
  EXPECT_NE(o.Validate().find("relative_chi2_tolerance = -0.001"), std::string::npos);
  o = {};
  o.anderson_memory = 50;
  EXPECT_EQ(o.Validate(), "anderson_memory = 50. Violated constraint: >= 0 and <= 20");
  o = {};
  o.initial_lambda_factor = 0.0;
  EXPECT_NE(o.Validate().find("initial_lambda_factor = 0"), std::string::npos);
  auto s = MakeLoop2D(10, 2, 0.05, 0.01, 1);
  const double chi2 = s.graph.Chi2();
  const Summary r = s.graph.Optimize(o);
  EXPECT_EQ(r.termination, Termination::kInvalidOptions);
  EXPECT_NE(r.message.find("initial_lambda_factor"), std::string::npos);
  EXPECT_EQ(s.graph.Chi2(), chi2);
}

TEST(PoseGraphApi, BadCallsThrowWithTheId) {
  PoseGraph3D g;
  g.AddVertex(1, Eigen::Isometry3d::Identity());
  EXPECT_THROW(g.AddVertex(1, Eigen::Isometry3d::Identity()), std::invalid_argument);
  try {
    g.AddEdge(1, 4, Eigen::Isometry3d::Identity(), PoseGraph3D::Information::Identity());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(g.Estimate(9), std::out_of_range);
}

// The standard benchmarks from the file's own estimates reach the best known χ²
// (relative difference ≤ 1e-6).
double RelativeDifference(double a, double b) { return std::abs(a - b) / b; }

TEST(PoseGraphBenchmarks, TinyGrid3DReachesTheBestKnownChi2) {
  G2oFile f = ReadG2o(std::string(NAVGRAPH_DATA_DIR) + "/posegraphs/tinyGrid3D.g2o");
  ASSERT_EQ(f.dimension, 3);
  const Summary r = f.graph3d.Optimize();
  EXPECT_TRUE(r.converged()) << r.message;
  EXPECT_LE(RelativeDifference(r.final_chi2, 6.727882), 1e-6) << r.final_chi2;
}

TEST(PoseGraphBenchmarks, IntelReachesTheBestKnownChi2) {
  G2oFile f = ReadG2o(std::string(NAVGRAPH_DATA_DIR) + "/posegraphs/intel.g2o");
  ASSERT_EQ(f.dimension, 2);
  EXPECT_EQ(f.graph2d.NumVertices(), 1728);
  EXPECT_EQ(f.graph2d.NumEdges(), 2512);
  const Summary r = f.graph2d.Optimize();
  EXPECT_TRUE(r.converged()) << r.message;
  EXPECT_LE(RelativeDifference(r.final_chi2, 45.0047), 1e-6) << r.final_chi2;
}

}  // namespace
}  // namespace navgraph::mapping
