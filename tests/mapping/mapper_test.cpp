// The mapper end to end on a synthetic world: a walled yard with pillars, driven around
// a square loop and a bit more with drifting odometry. ICP edges and the loop closure must
// bring the trajectory back onto the truth; the map must hold the yard, not the drift.

#include "mapping/mapper.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "synthetic_yard.hpp"

namespace navgraph::mapping {
namespace {

using msgs::Point;
using yard::Pose;
using yard::Scan;

// The true path: a 30 m square from (5, 5), counter-clockwise, then 12 m more along the
// first side; poses every 0.5 m.
std::vector<Eigen::Isometry3d> TruePath() {
  std::vector<Eigen::Isometry3d> path;
  const double side = 30;
  for (double s = 0; s <= 4 * side + 12; s += 0.5) {
    const int leg = static_cast<int>(s / side) % 4;
    const double t = std::fmod(s, side);
    const double x = leg == 0 ? 5 + t : leg == 1 ? 5 + side : leg == 2 ? 5 + side - t : 5;
    const double y = leg == 0 ? 5 : leg == 1 ? 5 + t : leg == 2 ? 5 + side : 5 + side - t;
    path.push_back(Pose(x, y, leg * M_PI / 2));
  }
  return path;
}

TEST(MapperTest, DefaultConfigIsValidAndBadFieldsNameTheirPath) {
  EXPECT_EQ(Validate(MapperConfig{}), "");
  MapperConfig c;
  c.loops.candidates.search_radius = -1;
  c.map.map.voxel_size = 0;
  const std::string error = Validate(c);
  EXPECT_NE(error.find("loops.candidates.search_radius = -1"), std::string::npos) << error;
  EXPECT_NE(error.find("map.map.voxel_size = 0"), std::string::npos) << error;
  EXPECT_THROW(Mapper{c}, std::invalid_argument);
}

TEST(MapperTest, IcpAndLoopClosureUndoTheOdometryDrift) {
  std::mt19937 rng(3);
  const auto truth = TruePath();
  // Odometry: 2 % scale error and 0.1°/m of heading drift.
  std::vector<Eigen::Isometry3d> odometry{truth[0]};
  for (size_t i = 1; i < truth.size(); ++i) {
    Eigen::Isometry3d delta = truth[i - 1].inverse() * truth[i];
    delta.translation() *= 1.02;
    delta.rotate(Eigen::AngleAxisd(0.00175 * delta.translation().norm(), Eigen::Vector3d::UnitZ()));
    odometry.push_back(odometry.back() * delta);
  }
  const double odometry_error = (odometry.back().translation() - truth.back().translation()).norm();
  ASSERT_GT(odometry_error, 1.5);  // the drift is real

  MapperConfig config;
  config.keyframes.min_distance = 1.0;  // the yard is small: more keyframes per side
  Mapper mapper(config);
  int loops = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    const auto cloud = Scan(truth[i], 25.0, rng);
    const MapperStep step = mapper.Add(int64_t(i) * 100'000'000, odometry[i], cloud);
    loops += step.loops_added;
  }
  mapper.Finish();
  EXPECT_GE(loops, 1);
  EXPECT_GT(mapper.stats().icp_edges, mapper.stats().keyframes * 9 / 10);
  // The map frame is the odometry frame at the first keyframe = the truth's start.
  const auto trajectory = mapper.Trajectory();
  ASSERT_EQ(trajectory.size(), size_t(mapper.stats().keyframes));
  double worst = 0;
  for (const auto& k : trajectory) {
    const size_t i = size_t(k.stamp_ns / 100'000'000);
    worst = std::max(worst, (k.pose.translation() - truth[i].translation()).norm());
  }
  EXPECT_LT(worst, 0.15) << "odometry alone ends " << odometry_error << " m off";
  const double end_error = (mapper.CurrentPose().translation() - truth.back().translation()).norm();
  EXPECT_LT(end_error, 0.15);

  // The map: the pillar at x in [8, 9] seen from everywhere lands in one place.
  std::size_t pillar = 0, ghost = 0;
  for (const auto& p : mapper.map_builder().map().Points()) {
    if (p.z < 0.5f || p.z > 1.5f) continue;
    if (p.x > 7.7f && p.x < 9.3f && p.y > 5.7f && p.y < 7.8f) ++pillar;
    if (p.x > 9.4f && p.x < 11.f && p.y > 5.7f && p.y < 7.8f) ++ghost;  // a drifted copy
  }
  EXPECT_GT(pillar, 50u);
  EXPECT_LT(ghost, pillar / 20 + 1);
}

TEST(MapperTest, VerifiedMatchChecksEveryBound) {
  IcpResult r;
  r.status = IcpStatus::kConverged;
  r.fitness = 0.6;
  r.inlier_rmse = 0.05;
  r.t_target_source = Pose(1.0, 0, 0, 0);
  const Eigen::Isometry3d guess = Pose(0.5, 0, 0, 0);  // moved 0.5 m from the guess
  EXPECT_TRUE(VerifiedMatch(r, guess, 0.5, 0.1, 0.6));
  EXPECT_FALSE(VerifiedMatch(r, guess, 0.7, 0.1, 0.6));   // fitness
  EXPECT_FALSE(VerifiedMatch(r, guess, 0.5, 0.04, 0.6));  // rmse
  EXPECT_FALSE(VerifiedMatch(r, guess, 0.5, 0.1, 0.4));   // correction
  r.status = IcpStatus::kMaxIterations;
  EXPECT_TRUE(VerifiedMatch(r, guess, 0.5, 0.1, 0.6));
  r.status = IcpStatus::kDiverged;
  EXPECT_FALSE(VerifiedMatch(r, guess, 0.5, 0.1, 0.6));
}

TEST(MapperTest, RejectsANonFinitePose) {
  Mapper mapper;
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad(1, 3) = std::nan("");
  EXPECT_THROW(mapper.Add(0, bad, {}), std::invalid_argument);
}

TEST(MapperTest, EmptyCloudsMakeOdometryOnlyKeyframes) {
  Mapper mapper;
  for (int i = 0; i < 5; ++i) mapper.Add(i * 100'000'000, Pose(i * 2.5, 0, 0), {});
  mapper.Finish();
  EXPECT_EQ(mapper.stats().keyframes, 5);
  EXPECT_EQ(mapper.stats().icp_edges, 0);
  EXPECT_EQ(mapper.stats().odometry_only, 4);
  EXPECT_NEAR(mapper.Trajectory().back().pose.translation().x(), 10.0, 1e-9);
  EXPECT_TRUE(mapper.map_builder().map().empty());
}

}  // namespace
}  // namespace navgraph::mapping
