// Keyframe selection by travelled distance, rotation and time; loop-closure candidates.

#include "mapping/keyframes.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace navgraph::mapping {
namespace {

Eigen::Isometry3d Pose(double x, double y, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(x, y, 0));
  t.rotate(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  return t;
}

TEST(KeyframeSelectorTest, ByDistanceRotationAndTime) {
  EXPECT_EQ(Validate(KeyframeConfig{}), "");
  KeyframeConfig c;
  c.max_interval = 5.0;
  c.min_distance = 1.0;
  KeyframeSelector s(c);
  EXPECT_TRUE(s.Accept(0, Pose(0, 0, 0)));  // the first
  EXPECT_FALSE(s.Accept(1'000'000'000, Pose(0.5, 0, 0)));
  EXPECT_FALSE(s.Accept(2'000'000'000, Pose(0.99, 0, 0)));
  EXPECT_TRUE(s.Accept(3'000'000'000, Pose(1.01, 0, 0)));  // 1 m
  EXPECT_FALSE(s.Accept(4'000'000'000, Pose(1.01, 0, 0.1)));
  EXPECT_TRUE(s.Accept(5'000'000'000, Pose(1.01, 0, 0.18)));  // 10°
  // Standing still: no keyframe however long; creeping: one after max_interval.
  EXPECT_FALSE(s.Accept(20'000'000'000, Pose(1.01, 0, 0.18)));
  EXPECT_TRUE(s.Accept(21'000'000'000, Pose(1.02, 0, 0.18)));
  s.Reset();
  EXPECT_TRUE(s.Accept(22'000'000'000, Pose(1.02, 0, 0.18)));
}

TEST(KeyframeSelectorTest, BadConfigNamesTheField) {
  KeyframeConfig c;
  c.min_distance = -1;
  EXPECT_EQ(Validate(c), "min_distance = -1. Violated constraint: min_distance > 0");
  EXPECT_THROW(KeyframeSelector{c}, std::invalid_argument);
  LoopCandidateConfig l;
  l.max_candidates = 0;
  EXPECT_EQ(Validate(l), "max_candidates = 0. Violated constraint: max_candidates >= 1");
  EXPECT_EQ(Validate(LoopCandidateConfig{}), "");
}

// A 20 m square driven twice, a keyframe per metre: the second lap's keyframes find the
// first lap's at the same place, never their own recent ones.
TEST(LoopCandidatesTest, FindsTheRevisitNotTheRecentPath) {
  std::vector<KeyframePlace> places;
  double travelled = 0;
  for (int lap = 0; lap < 2; ++lap) {
    for (int i = 0; i < 80; ++i) {
      const int side = i / 20, k = i % 20;
      Eigen::Vector3d p = side == 0   ? Eigen::Vector3d(k, 0, 0)
                          : side == 1 ? Eigen::Vector3d(20, k, 0)
                          : side == 2 ? Eigen::Vector3d(20 - k, 20, 0)
                                      : Eigen::Vector3d(0, 20 - k, 0);
      p.y() += 0.3 * lap;  // the second lap's estimate has drifted a little
      places.push_back({p, travelled});
      travelled += 1.0;
    }
  }
  LoopCandidateConfig c;
  c.search_radius = 5.0;
  c.min_travel = 30.0;
  c.max_candidates = 3;
  c.min_spacing = 3.0;
  // Early keyframes: nothing far enough back.
  EXPECT_TRUE(LoopCandidates(places, 10, c).empty());
  const auto found = LoopCandidates(places, 85, c);  // second lap, (5, 0.3)
  ASSERT_FALSE(found.empty());
  EXPECT_EQ(found[0], 5u);  // the same place on the first lap, nearest first
  for (uint32_t j : found) EXPECT_LE(places[85].travelled - places[j].travelled, 90.0);
  for (size_t a = 0; a < found.size(); ++a)
    for (size_t b = a + 1; b < found.size(); ++b)
      EXPECT_GE(std::abs(places[found[a]].travelled - places[found[b]].travelled), 3.0);
  EXPECT_TRUE(LoopCandidates(places, 9999, c).empty());
}

}  // namespace
}  // namespace navgraph::mapping
