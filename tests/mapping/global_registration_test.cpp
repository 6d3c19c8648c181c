// Coarse global alignment (global_registration.hpp) on synthetic rooms: the ambiguity
// rule; too little input is a result; a bad config throws.

#include "mapping/global_registration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace navgraph::mapping {
namespace {

// Walls of a w × d room (and an optional box in one corner), 4 m high, and its floor,
// every 0.2 m, with 1 cm of noise.
std::vector<Eigen::Vector3f> Room(double w, double d, bool box, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, 0.01f);
  std::vector<Eigen::Vector3f> out;
  const auto add = [&](double x, double y, double z) {
    out.emplace_back(float(x) + noise(rng), float(y) + noise(rng), float(z) + noise(rng));
  };
  const double s = 0.2;
  for (double z = 0; z <= 4; z += s) {
    for (double x = 0; x <= w; x += s) {
      add(x, 0, z);
      add(x, d, z);
    }
    for (double y = 0; y <= d; y += s) {
      add(0, y, z);
      add(w, y, z);
    }
  }
  for (double x = 0; x <= w; x += 2 * s)
    for (double y = 0; y <= d; y += 2 * s) add(x, y, 0);
  if (box) {
    for (double z = 0; z <= 2; z += s)
      for (double t = 0; t <= 3; t += s) {
        add(3 + t, 3, z);
        add(3 + t, 5, z);
        add(3, 3 + t * 2 / 3, z);
        add(6, 3 + t * 2 / 3, z);
      }
  }
  return out;
}

std::vector<Eigen::Vector3f> Moved(const std::vector<Eigen::Vector3f>& cloud,
                                   const Eigen::Isometry3d& t) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : cloud) out.push_back((t * p.cast<double>()).cast<float>());
  return out;
}

Eigen::Isometry3d Motion() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(40.0, -25.0, 0.3));
  t.rotate(Eigen::AngleAxisd(2.1, Eigen::Vector3d::UnitZ()));
  return t;
}

// The ambiguity rule: a distinct alignment whose overlap reaches max_ambiguity of the
// best's makes the result a failure. The room is in the target twice, 40 m apart, so a
// second alignment exists; the rule is checked just below and just above the ratio the
// run finds. (The alignment itself is tested on the synthetic yard, merge_test.)
TEST(GlobalRegistration, AnAlternativeNearTheBestIsRefusedAsAmbiguous) {
  auto target = Room(24, 16, /*box=*/true, 1);
  Eigen::Isometry3d copy = Eigen::Isometry3d::Identity();
  copy.translate(Eigen::Vector3d(40, 0, 0));
  const auto second = Moved(Room(24, 16, true, 3), copy);
  target.insert(target.end(), second.begin(), second.end());
  const auto source = Moved(Room(24, 16, true, 2), Motion().inverse());
  GlobalRegistrationConfig c;
  c.max_ambiguity = 1.0;
  const GlobalRegistrationResult all = GlobalRegister(target, source, c);
  ASSERT_GT(all.overlap, 0.5) << all.message;
  ASSERT_GT(all.runner_up_overlap, 0.0);
  const double ratio = all.runner_up_overlap / all.overlap;
  // The figures docs/mapping-merge.md quotes (the second copy is not among the verified
  // alternatives, so the ratio stays below the default max_ambiguity).
  std::printf("overlap %.3f, runner-up %.3f, ratio %.3f\n", all.overlap, all.runner_up_overlap,
              ratio);
  c.max_ambiguity = ratio - 0.01;
  const GlobalRegistrationResult refused = GlobalRegister(target, source, c);
  EXPECT_FALSE(refused.ok);
  EXPECT_NE(refused.message.find("ambiguous"), std::string::npos) << refused.message;
  c.max_ambiguity = std::min(1.0, ratio + 0.01);
  const GlobalRegistrationResult accepted = GlobalRegister(target, source, c);
  EXPECT_TRUE(accepted.ok) << accepted.message;
  EXPECT_TRUE(accepted.t_target_source.isApprox(all.t_target_source));
}

TEST(GlobalRegistration, TooLittleIsAResultAndABadConfigThrows) {
  const std::vector<Eigen::Vector3f> few = {{0, 0, 0}, {1, 0, 0}};
  const GlobalRegistrationResult r = GlobalRegister(few, few);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("too few keypoints"), std::string::npos) << r.message;
  GlobalRegistrationConfig c;
  c.max_ambiguity = 0;
  c.feature_radius = 0.1;
  const std::string e = Validate(c);
  EXPECT_NE(e.find("max_ambiguity = 0"), std::string::npos) << e;
  EXPECT_NE(e.find("feature_radius = 0.1"), std::string::npos) << e;
  EXPECT_THROW(GlobalRegister(few, few, c), std::invalid_argument);
}

}  // namespace
}  // namespace navgraph::mapping
