// ATE / RPE / association / Umeyama on trajectories with known answers.
#include "mapping/eval/trajectory_eval.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace navgraph::mapping {
namespace {

constexpr int64_t kT0 = 1780304400'000000000LL;

// A planar loop-ish path at 100 Hz: straight, then a curve, heading along the motion.
std::vector<io::TrajectoryPoint> Truth(double seconds = 60.0, double speed = 1.5) {
  std::vector<io::TrajectoryPoint> t;
  double x = 0, y = 0, th = 0;
  for (int i = 0; i <= static_cast<int>(seconds * 100); ++i) {
    io::TrajectoryPoint p;
    p.stamp_ns = kT0 + i * 10'000'000LL;
    p.position = Eigen::Vector3d(x, y, 0.1 * std::sin(0.01 * i));
    p.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(th, Eigen::Vector3d::UnitZ()));
    t.push_back(p);
    const double w = (i / 1000) % 2 ? 0.2 : 0.0;
    th += w * 0.01;
    x += speed * 0.01 * std::cos(th);
    y += speed * 0.01 * std::sin(th);
  }
  return t;
}

Eigen::Isometry3d SomeTransform() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.2, -0.3, 1).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(12, -7, 3);
  return T;
}

std::vector<io::TrajectoryPoint> Transformed(const std::vector<io::TrajectoryPoint>& t,
                                             const Eigen::Isometry3d& T) {
  std::vector<io::TrajectoryPoint> out;
  for (const auto& p : t) out.push_back(io::TrajectoryPoint::FromPose(p.stamp_ns, T * p.pose()));
  return out;
}

TEST(TrajectoryEval, DefaultConfigIsValid) { EXPECT_EQ(Validate(TrajectoryEvalConfig{}), ""); }

TEST(TrajectoryEval, InvalidConfigNamesTheField) {
  TrajectoryEvalConfig c;
  c.rpe_distances = {10, -1};
  c.rpe_step = 0;
  const std::string e = Validate(c);
  EXPECT_NE(e.find("rpe_distances[1] = -1. Violated constraint: 0 < distance"), std::string::npos);
  EXPECT_NE(e.find("rpe_step = 0"), std::string::npos);
  EXPECT_FALSE(EvaluateTrajectory(Truth(1), Truth(1), c).ok);
}

TEST(TrajectoryEval, AgainstItselfEverythingIsZero) {
  const auto t = Truth(80);  // 120 m
  const auto r = EvaluateTrajectory(t, t);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_EQ(r.associated, t.size());
  EXPECT_EQ(r.interpolated, 0u);
  EXPECT_NEAR(r.ate_translation.rmse, 0.0, 1e-9);
  EXPECT_NEAR(r.ate_rotation.max, 0.0, 1e-5);
  EXPECT_NEAR(r.rpe_translation.max, 0.0, 1e-9);
  ASSERT_EQ(r.rpe_segments.size(), 2u);
  EXPECT_GT(r.rpe_segments[0].segments, 1000u);
  EXPECT_GT(r.rpe_segments[1].segments, 0u);
  EXPECT_NEAR(r.rpe_segments[0].translation_percent, 0.0, 1e-7);
  EXPECT_NEAR(r.truth_path_length, r.matched_path_length, 1e-9);
}

TEST(TrajectoryEval, PathLengthOfAStraightLine) {
  std::vector<io::TrajectoryPoint> t(11);
  for (int i = 0; i <= 10; ++i) {
    t[i].stamp_ns = i * 1'000'000'000LL;
    t[i].position = Eigen::Vector3d(3.0 * i, 4.0 * i, 0);
  }
  EXPECT_DOUBLE_EQ(PathLength(t), 50.0);
}

TEST(TrajectoryEval, TimeLostAboveTheThresholdInAllAndTheLongestStretch) {
  const auto t = Truth(30);  // 100 Hz for 30 s
  auto e = t;
  // 3 m off from 5 s to 7 s and from 10 s to 15 s; 1 m off elsewhere.
  for (auto& p : e) {
    const double s = static_cast<double>(p.stamp_ns - kT0) * 1e-9;
    const bool lost = (s > 5.0 && s <= 7.0) || (s > 10.0 && s <= 15.0);
    p.position += Eigen::Vector3d(lost ? 3.0 : 1.0, 0.0, 0.0);
  }
  const auto r = EvaluateTrajectory(e, t, {});
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.lost_threshold, 2.0);
  EXPECT_NEAR(r.lost_seconds, 7.0, 0.011);
  EXPECT_NEAR(r.longest_lost_seconds, 5.0, 0.011);
  TrajectoryEvalConfig c;
  c.lost_threshold = 5.0;
  EXPECT_EQ(EvaluateTrajectory(e, t, c).lost_seconds, 0.0);
  c.lost_threshold = 0.0;
  EXPECT_NE(Validate(c).find("lost_threshold = 0"), std::string::npos);
}

TEST(TrajectoryEval, ConstantOffsetIsTheAteWithoutAlignmentAndZeroWithIt) {
  const auto t = Truth(30);
  auto e = t;
  for (auto& p : e) p.position += Eigen::Vector3d(0.3, -0.4, 0.0);  // 0.5 m
  TrajectoryEvalConfig c;
  const auto none = EvaluateTrajectory(e, t, c);
  ASSERT_TRUE(none.ok);
  EXPECT_NEAR(none.ate_translation.rmse, 0.5, 1e-9);
  EXPECT_NEAR(none.ate_translation.median, 0.5, 1e-9);
  EXPECT_NEAR(none.ate_translation.max, 0.5, 1e-9);
  EXPECT_NEAR(none.ate_rmse_percent, 100 * 0.5 / none.matched_path_length, 1e-9);
  EXPECT_NEAR(none.rpe_translation.max, 0.0, 1e-9);  // RPE does not see a global offset
  c.alignment = Alignment::kSe3;
  const auto se3 = EvaluateTrajectory(e, t, c);
  EXPECT_NEAR(se3.ate_translation.rmse, 0.0, 1e-6);
  EXPECT_NEAR(se3.alignment_transform.translation().x(), -0.3, 1e-6);
  c.alignment = Alignment::kFirst;
  EXPECT_NEAR(EvaluateTrajectory(e, t, c).ate_translation.rmse, 0.0, 1e-9);
}

TEST(TrajectoryEval, UmeyamaRecoversAKnownRigidTransform) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 5.0);
  std::vector<Eigen::Vector3d> src, dst;
  const Eigen::Isometry3d T = SomeTransform();
  for (int i = 0; i < 100; ++i) {
    src.emplace_back(n(rng), n(rng), n(rng));
    dst.push_back(T * src.back());
  }
  bool degenerate = true;
  const Eigen::Isometry3d est = UmeyamaAlignment(src, dst, &degenerate);
  EXPECT_FALSE(degenerate);
  EXPECT_TRUE(est.isApprox(T, 1e-9)) << est.matrix();

  // Coplanar (a robot on flat ground) is still unique; collinear is not.
  for (auto& p : src) p.z() = 0;
  dst.clear();
  for (const auto& p : src) dst.push_back(T * p);
  EXPECT_TRUE(UmeyamaAlignment(src, dst, &degenerate).isApprox(T, 1e-9));
  EXPECT_FALSE(degenerate);
  std::vector<Eigen::Vector3d> line{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, moved;
  for (const auto& p : line) moved.push_back(p + Eigen::Vector3d(1, 1, 1));
  const Eigen::Isometry3d l = UmeyamaAlignment(line, moved, &degenerate);
  EXPECT_TRUE(degenerate);
  EXPECT_TRUE(l.translation().isApprox(Eigen::Vector3d(1, 1, 1)));
}

TEST(TrajectoryEval, Se3AlignmentUndoesARigidMotionOfTheWholeEstimate) {
  const auto t = Truth(30);
  const auto e = Transformed(t, SomeTransform());
  TrajectoryEvalConfig c;
  EXPECT_GT(EvaluateTrajectory(e, t, c).ate_translation.rmse, 5.0);
  c.alignment = Alignment::kSe3;
  const auto r = EvaluateTrajectory(e, t, c);
  EXPECT_NEAR(r.ate_translation.rmse, 0.0, 1e-6);
  EXPECT_NEAR(r.ate_rotation.max, 0.0, 1e-4);
  EXPECT_TRUE(r.alignment_transform.isApprox(SomeTransform().inverse(), 1e-6));
}

TEST(TrajectoryEval, InterpolatesTheTruthBetweenItsSamples) {
  const auto t = Truth(10);
  // Estimate at 10 Hz, 3 ms after the truth's samples: the interpolated truth is the
  // line between them, so the truth itself sampled there gives zero error.
  std::vector<io::TrajectoryPoint> e;
  TrajectoryEvalConfig c;
  for (int i = 0; i + 1 < static_cast<int>(t.size()); i += 10) {
    const int64_t s = t[i].stamp_ns + 3'000'000;
    const auto p = TruthAt(t, s, c);
    ASSERT_TRUE(p.has_value());
    const double f = 0.3;
    EXPECT_LT((p->position - (t[i].position + f * (t[i + 1].position - t[i].position))).norm(),
              1e-9);
    EXPECT_LT(p->orientation.angularDistance(t[i].orientation.slerp(f, t[i + 1].orientation)),
              1e-9);
    e.push_back(*p);
  }
  const auto r = EvaluateTrajectory(e, t, c);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.interpolated, r.associated);
  EXPECT_NEAR(r.ate_translation.max, 0.0, 1e-9);

  // Without interpolation the nearest sample is 3 ms away: matched (≤ 10 ms), with the
  // error of 3 ms of motion at 1.5 m/s.
  c.interpolate = false;
  const auto n = EvaluateTrajectory(e, t, c);
  EXPECT_EQ(n.interpolated, 0u);
  EXPECT_EQ(n.associated, e.size());
  EXPECT_NEAR(n.ate_translation.median, 1.5 * 0.003, 2e-4);
  // Stamps outside the truth, beyond max_time_difference: unmatched.
  std::vector<io::TrajectoryPoint> late{e.back(), e.back()};
  late[0].stamp_ns = t.back().stamp_ns + 50'000'000;
  late[1].stamp_ns = t.back().stamp_ns + 60'000'000;
  const auto u = EvaluateTrajectory(late, t, c);
  EXPECT_FALSE(u.ok);
  EXPECT_EQ(u.unmatched, 2u);
  EXPECT_NE(u.message.find("only 0 of 2"), std::string::npos);
}

TEST(TrajectoryEval, RpeOfAKnownDrift) {
  // A straight truth along x at 1 m/s; the estimate is odometry with a 1 % scale error and
  // a yaw drift of k = 0.001 rad per metre it travels: an arc. Over a segment of true
  // length d it travels L = 1.01 d along an arc of curvature k, ending at
  // (sin(kL)/k, (1 - cos(kL))/k) in its start frame against the truth's (d, 0), turned by kL.
  constexpr double k = 0.001;
  std::vector<io::TrajectoryPoint> t, e;
  double x = 0, y = 0, yaw = 0;
  for (int i = 0; i <= 20000; ++i) {  // 200 m at 100 Hz
    io::TrajectoryPoint p;
    p.stamp_ns = kT0 + i * 10'000'000LL;
    p.position = Eigen::Vector3d(0.01 * i, 0, 0);
    t.push_back(p);
    io::TrajectoryPoint q = p;
    q.position = Eigen::Vector3d(x, y, 0);
    q.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
    e.push_back(q);
    // Exact arc step of length 0.0101.
    const double step = 0.0101, dyaw = k * step;
    x += (std::sin(yaw + dyaw) - std::sin(yaw)) / k;
    y += (std::cos(yaw) - std::cos(yaw + dyaw)) / k;
    yaw += dyaw;
  }
  TrajectoryEvalConfig c;
  c.rpe_step = 10;
  const auto r = EvaluateTrajectory(e, t, c);
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.rpe_segments.size(), 2u);
  for (const SegmentRpe& s : r.rpe_segments) {
    const double d = s.distance, L = 1.01 * d;
    const double ex = std::sin(k * L) / k - d, ey = (1 - std::cos(k * L)) / k;
    SCOPED_TRACE(d);
    // j is the first pose at ≥ d: at most one 1 cm step past d (0.1 % of 10 m).
    EXPECT_NEAR(static_cast<double>(s.segments), (20000 - 100 * d) / 10 + 1, 1.0);
    EXPECT_NEAR(s.translation_percent, 100 * std::hypot(ex, ey) / d,
                100 * std::hypot(ex, ey) / d * 2e-3 + 1e-3);
    EXPECT_NEAR(s.rotation_deg_per_m, k * 1.01 * 180 / M_PI, k * 1.01 * 180 / M_PI * 2e-3);
    EXPECT_NEAR(s.translation.median, std::hypot(ex, ey), std::hypot(ex, ey) * 2e-3 + 1e-4);
  }
  // Per frame: each 1 cm step is 1.01 cm long and turned by k·0.0101.
  EXPECT_NEAR(r.rpe_translation.median, 0.0001, 1e-6);
  EXPECT_NEAR(r.rpe_rotation.median, k * 0.0101 * 180 / M_PI, 1e-7);
  // ATE without alignment grows to the end: the arc of 202 m against (200, 0).
  const double L = 202.0;
  EXPECT_NEAR(r.ate_translation.max,
              std::hypot(std::sin(k * L) / k - 200, (1 - std::cos(k * L)) / k), 1e-3);
  EXPECT_NEAR(r.ate_rotation.max, k * L * 180 / M_PI, 1e-3);
}

TEST(TrajectoryEval, ShortTrajectoryHasNoLongSegments) {
  const auto t = Truth(5);  // 7.5 m
  const auto r = EvaluateTrajectory(t, t);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.rpe_segments[0].segments, 0u);
  EXPECT_EQ(r.rpe_segments[1].segments, 0u);
}

TEST(TrajectoryEval, RunsOfAMergedTrajectoryAreNotBridged) {
  // Two 60 s runs an hour apart; the second run's estimate is shifted by 5 m as a whole.
  // Joined without run starts, the jump between them is an RPE pair and path length;
  // with run_starts_ns it is neither.
  const auto t1 = Truth(60);
  auto t2 = Transformed(Truth(60), SomeTransform());
  for (auto& p : t2) p.stamp_ns += 3600'000000000LL;
  std::vector<io::TrajectoryPoint> truth = t1, estimate = t1;
  truth.insert(truth.end(), t2.begin(), t2.end());
  for (const auto& p : t2) {
    io::TrajectoryPoint q = p;
    q.position += Eigen::Vector3d(5, 0, 0);
    estimate.push_back(q);
  }
  TrajectoryEvalConfig c;
  const auto joined = EvaluateTrajectory(estimate, truth, c);
  ASSERT_TRUE(joined.ok);
  EXPECT_GT(joined.rpe_translation.max, 4.9);
  c.run_starts_ns = {t2.front().stamp_ns};
  const auto r = EvaluateTrajectory(estimate, truth, c);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(r.rpe_translation.max, 1e-6);  // within each run the estimate is exact
  EXPECT_NEAR(r.matched_path_length, PathLength(t1) + PathLength(t2), 1e-6);
  EXPECT_NEAR(r.truth_path_length, PathLength(t1) + PathLength(t2), 1e-6);
  EXPECT_LT(r.rpe_segments[0].translation.max, 1e-6);
  EXPECT_GT(r.rpe_segments[0].segments, 0u);
  EXPECT_NEAR(r.ate_translation.max, 5.0, 1e-9);  // the shift itself is an ATE error
  c.run_starts_ns = {5, 4};
  EXPECT_NE(Validate(c).find("run_starts_ns[1] = 4"), std::string::npos) << Validate(c);
}

TEST(ErrorStats, KnownValues) {
  const ErrorStats s = ComputeStats({1, 2, 3, 4});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(30.0 / 4));
  EXPECT_DOUBLE_EQ(s.p95, 3.85);
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 4);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));
  EXPECT_EQ(ComputeStats({}).count, 0u);
}

}  // namespace
}  // namespace navgraph::mapping
