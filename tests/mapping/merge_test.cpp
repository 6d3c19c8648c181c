// Merging partial maps (merge.hpp) on the synthetic yard: two runs that start in different
// places, each mapped in its own frame (its start pose), share the yard's east side. The
// merge must find the second run's frame with no initial guess, link the runs, and give
// one map with one copy of each pillar. A run with no common territory is an error that
// names it. `navgraph merge` does the same from the runs' directories.

#include "mapping/merge.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "io/tum.hpp"
#include "mapping/keyframe_io.hpp"
#include "mapping/mapper.hpp"
#include "mapping/pose_graph_io.hpp"
#include "support/process.hpp"
#include "synthetic_yard.hpp"

namespace navgraph::mapping {
namespace {

namespace fs = std::filesystem;
using yard::Pose;

// A straight-legged path through the given corners, a pose every 0.5 m.
std::vector<Eigen::Isometry3d> Path(const std::vector<Eigen::Vector2d>& corners) {
  std::vector<Eigen::Isometry3d> path;
  for (size_t i = 0; i + 1 < corners.size(); ++i) {
    const Eigen::Vector2d d = corners[i + 1] - corners[i];
    const double yaw = std::atan2(d.y(), d.x());
    for (double s = 0; s < d.norm(); s += 0.5) {
      const Eigen::Vector2d p = corners[i] + d.normalized() * s;
      path.push_back(Pose(p.x(), p.y(), yaw));
    }
  }
  return path;
}

// Maps a run whose odometry (its own frame: the start pose) is the truth.
MapRun MapInOwnFrame(const std::string& name, const std::vector<Eigen::Isometry3d>& truth,
                     int64_t t0, uint32_t seed, bool empty_world = false) {
  std::mt19937 rng(seed);
  MapperConfig config;
  config.keyframes.min_distance = 1.0;
  Mapper mapper(config);
  const Eigen::Isometry3d to_own = truth.front().inverse();
  for (size_t i = 0; i < truth.size(); ++i) {
    std::vector<msgs::Point> cloud = yard::Scan(truth[i], 25.0, rng, /*with_sheds=*/true);
    if (empty_world) {  // the ground only: nothing to align by
      std::erase_if(cloud, [&](const msgs::Point& p) {
        return (truth[i] * Eigen::Vector3d(p.x, p.y, p.z)).z() > 0.05;
      });
    }
    mapper.Add(t0 + int64_t(i) * 100'000'000, to_own * truth[i], cloud);
  }
  mapper.Finish();
  MapRun run;
  run.name = name;
  run.graph = mapper.graph();
  run.keyframes.keyframes = mapper.map_builder().keyframes();
  return run;
}

double YawOf(const Eigen::Isometry3d& t) { return std::atan2(t.linear()(1, 0), t.linear()(0, 0)); }

class MergeTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    truth_a_ = Path({{5, 5}, {35, 5}, {35, 30}});
    truth_b_ = Path({{20, 38}, {38, 38}, {38, 12}});
    a_ = new MapRun(MapInOwnFrame("a", truth_a_, 0, 1));
    b_ = new MapRun(MapInOwnFrame("b", truth_b_, 3'600'000'000'000, 2));
  }
  static void TearDownTestSuite() {
    delete a_;
    delete b_;
  }
  static std::vector<Eigen::Isometry3d> truth_a_, truth_b_;
  static MapRun *a_, *b_;
};
std::vector<Eigen::Isometry3d> MergeTest::truth_a_, MergeTest::truth_b_;
MapRun *MergeTest::a_ = nullptr, *MergeTest::b_ = nullptr;

TEST_F(MergeTest, FindsTheSecondRunsFrameAndLinksTheRuns) {
  const MergeResult m = MergeRuns({*a_, *b_});
  ASSERT_EQ(m.runs.size(), 2u);
  EXPECT_TRUE(m.runs[1].global.ok) << m.runs[1].global.message;
  // The yard turned by 90° or 180° is the runner-up: clearly behind (sheds, pillars).
  EXPECT_LT(m.runs[1].global.runner_up_overlap, 0.9 * m.runs[1].global.overlap);
  // Run b's frame (its start) in run a's frame (a's start), as the truth has it.
  const Eigen::Isometry3d expected = truth_a_.front().inverse() * truth_b_.front();
  const Eigen::Isometry3d error = expected.inverse() * m.runs[1].t_merged_run;
  EXPECT_LT(error.translation().norm(), 0.10);
  EXPECT_LT(Eigen::AngleAxisd(error.rotation()).angle(), 0.3 * M_PI / 180);
  EXPECT_GT(m.runs[1].links_added, 3);
  ASSERT_EQ(m.keyframes.keyframes.size(),
            a_->keyframes.keyframes.size() + b_->keyframes.keyframes.size());
  EXPECT_EQ(m.runs[1].first_id, int(a_->keyframes.keyframes.size()));

  // Every keyframe lies where the truth puts it (in a's frame) after the joint optimisation.
  double worst = 0;
  for (size_t k = 0; k < m.keyframes.keyframes.size(); ++k) {
    const auto& kf = m.keyframes.keyframes[k];
    const bool in_b = m.run_of_keyframe[k] == 1;
    const int64_t t = in_b ? kf.stamp_ns - 3'600'000'000'000 : kf.stamp_ns;
    const auto& truth = in_b ? truth_b_ : truth_a_;
    const Eigen::Isometry3d want = truth_a_.front().inverse() * truth[size_t(t / 100'000'000)];
    worst = std::max(worst, (kf.pose.translation() - want.translation()).norm());
    EXPECT_EQ(kf.id, k);
  }
  EXPECT_LT(worst, 0.10);

  // One map, one copy of the pillar at x in [30, 31.5], y in [3, 4] (a's frame: x − 5, y − 5).
  MapBuilderConfig mc;
  MapBuilder map = BuildMergedMap(m, mc);
  size_t pillar = 0, ghost = 0;
  for (const auto& p : map.map().Points()) {
    if (p.z < -1.0f || p.z > 0.0f) continue;  // 0.5–1.5 m above the ground (sensor at 1.5 m)
    if (p.x > 24.7f && p.x < 26.8f && p.y > -2.3f && p.y < -0.7f) ++pillar;
    if (p.x > 27.0f && p.x < 29.f && p.y > -2.3f && p.y < -0.7f) ++ghost;
  }
  EXPECT_GT(pillar, 30u);
  EXPECT_LT(ghost, pillar / 20 + 1);
}

TEST_F(MergeTest, WithoutGlobalAlignmentRunsInOneFrameAreRefinedByIcp) {
  // Run b re-expressed in a's frame, 0.4 m and 1° off (as a GNSS prior would be).
  MapRun b = *b_;
  Eigen::Isometry3d offset = truth_a_.front().inverse() * truth_b_.front();
  offset.translate(Eigen::Vector3d(0.3, -0.25, 0.0));
  offset.rotate(Eigen::AngleAxisd(M_PI / 180, Eigen::Vector3d::UnitZ()));
  for (auto& k : b.keyframes.keyframes) k.pose = offset * k.pose;
  for (const auto& v : b.graph.vertices())
    b.graph.SetEstimate(v.id, offset * b.graph.Estimate(v.id));
  MergeConfig config;
  config.global_alignment = false;
  const MergeResult m = MergeRuns({*a_, b}, config);
  const Eigen::Isometry3d expected = truth_a_.front().inverse() * truth_b_.front();
  const Eigen::Isometry3d first_b = m.keyframes.keyframes[size_t(m.runs[1].first_id)].pose;
  EXPECT_LT((first_b.translation() - expected.translation()).norm(), 0.10);
  EXPECT_LT(std::abs(YawOf(expected.inverse() * first_b)), 0.3 * M_PI / 180);
}

TEST_F(MergeTest, ARunWithNoCommonTerritoryIsAnErrorNamingIt) {
  const MapRun flat = MapInOwnFrame("flat", Path({{5, 10}, {20, 10}}), 0, 3, /*empty_world=*/true);
  try {
    MergeRuns({*a_, flat});
    FAIL() << "merged a run with nothing to align by";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("flat: ", 0), 0u) << e.what();
  }
}

TEST_F(MergeTest, BadConfigAndNoRunsAreRejected) {
  MergeConfig c;
  c.link_every = 0;
  c.global.inlier_distance = -1;
  const std::string e = Validate(c);
  EXPECT_NE(e.find("link_every = 0"), std::string::npos) << e;
  EXPECT_NE(e.find("global.inlier_distance = -1"), std::string::npos) << e;
  EXPECT_THROW(MergeRuns({*a_}, c), std::invalid_argument);
  EXPECT_THROW(MergeRuns({}, MergeConfig{}), std::invalid_argument);
}

TEST_F(MergeTest, ReadMapRunReadsWhatTheMapperWritesAndNamesWhatIsMissing) {
  const fs::path dir = fs::path(::testing::TempDir()) / "merge_test_run_a";
  fs::remove_all(dir);
  EXPECT_THROW(ReadMapRun(dir), std::runtime_error);
  fs::create_directories(dir);
  WriteG2o((dir / "pose_graph.g2o").string(), a_->graph);
  try {
    ReadMapRun(dir);
    FAIL() << "read a run without keyframes";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("keyframes"), std::string::npos) << e.what();
  }
  WriteKeyframes(dir / "keyframes", Eigen::Isometry3d::Identity(), a_->keyframes.keyframes);
  const MapRun back = ReadMapRun(dir);
  EXPECT_EQ(back.name, "merge_test_run_a");
  ASSERT_EQ(back.keyframes.keyframes.size(), a_->keyframes.keyframes.size());
  EXPECT_EQ(back.graph.NumEdges(), a_->graph.NumEdges());
  const auto& k = back.keyframes.keyframes.back();
  EXPECT_LT((k.pose.translation() - a_->keyframes.keyframes.back().pose.translation()).norm(),
            1e-6);

  // A graph with a vertex too few.
  PoseGraph3D short_graph;
  for (const auto& v : a_->graph.vertices())
    if (v.id + 1 < a_->graph.NumVertices()) short_graph.AddVertex(v.id, a_->graph.Estimate(v.id));
  for (const auto& e : a_->graph.edges())
    if (short_graph.HasVertex(e.from) && short_graph.HasVertex(e.to))
      short_graph.AddEdge(e.from, e.to, e.measurement, e.information);
  WriteG2o((dir / "pose_graph.g2o").string(), short_graph);
  try {
    ReadMapRun(dir);
    FAIL() << "read a run whose graph lacks a keyframe";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("has no vertex"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// Writes a run as mapping.mapper does (the parts navgraph merge reads).
void WriteRun(const fs::path& dir, const MapRun& run) {
  fs::create_directories(dir);
  WriteG2o((dir / "pose_graph.g2o").string(), run.graph);
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translate(Eigen::Vector3d(0.3, 0, 1.5));
  WriteKeyframes(dir / "keyframes", mount, run.keyframes.keyframes);
}

TEST_F(MergeTest, CliMergesRunDirectoriesAndReportsBadInput) {
  const fs::path root = fs::path(::testing::TempDir()) / ("merge_cli." + std::to_string(getpid()));
  fs::remove_all(root);
  WriteRun(root / "a", *a_);
  WriteRun(root / "b", *b_);
  const auto navgraph = [&](const std::vector<std::string>& args) {
    return testing_support::Run(NAVGRAPH_BINARY, args, root / "scratch");
  };
  const fs::path out = root / "merged";
  const auto ok = navgraph(
      {"merge", (root / "a").string(), (root / "b").string(), "--out", out.string(), "--quiet"});
  ASSERT_EQ(ok.code, 0) << ok.err;
  for (const char* f :
       {"map/map.pcd", "map/map.ply", "pose_graph.g2o", "trajectory.tum", "trajectory_0.tum",
        "trajectory_1.tum", "lidar_trajectory.tum", "keyframes/index.txt", "map.png", "merge.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto report = nlohmann::json::parse(testing_support::Slurp(out / "merge.json"));
  ASSERT_EQ(report["runs"].size(), 2u);
  EXPECT_GT(report["runs"][1]["links_added"].get<int>(), 3);
  const size_t n = a_->keyframes.keyframes.size() + b_->keyframes.keyframes.size();
  EXPECT_EQ(report["graph"]["vertices"].get<size_t>(), n);
  EXPECT_EQ(io::ReadTum(out / "trajectory.tum").size(), n);
  // The merged output is itself a run that can be merged again.
  const MapRun again = ReadMapRun(out);
  EXPECT_EQ(again.keyframes.keyframes.size(), n);

  const auto one = navgraph({"merge", (root / "a").string(), "--out", out.string()});
  EXPECT_EQ(one.code, 2);
  EXPECT_NE(one.err.find("at least two"), std::string::npos) << one.err;
  const auto missing =
      navgraph({"merge", (root / "a").string(), (root / "nope").string(), "--out", out.string()});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("nope"), std::string::npos) << missing.err;
  const MapRun flat = MapInOwnFrame("flat", Path({{5, 10}, {20, 10}}), 0, 3, true);
  WriteRun(root / "flat", flat);
  const auto disjoint =
      navgraph({"merge", (root / "a").string(), (root / "flat").string(), "--out", out.string()});
  EXPECT_EQ(disjoint.code, 1);
  EXPECT_NE(disjoint.err.find("flat: "), std::string::npos) << disjoint.err;
  fs::remove_all(root);
}

}  // namespace
}  // namespace navgraph::mapping
