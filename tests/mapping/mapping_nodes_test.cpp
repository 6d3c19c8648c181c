// mapping.mapper on hand-made messages: the pose per revolution, the path per keyframe,
// every output file at Close, and bad input (non-finite poses, inconsistent parameters).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/cloud_io.hpp"
#include "io/tum.hpp"
#include "mapping/merge.hpp"
#include "mapping/pose_graph_io.hpp"
#include "navgraph/engine/registry.hpp"
#include "register_all.hpp"
#include "support/fake_context.hpp"
#include "support/process.hpp"

namespace navgraph {
namespace {

namespace fs = std::filesystem;
using testing::FakeContext;
using testing::Msg;

class MappingNodes : public ::testing::Test {
 protected:
  void SetUp() override { RegisterAllNodes(registry_); }

  engine::ParamValues Values(std::map<std::string, engine::ParamValue> set) {
    const engine::NodeType* t = registry_.Find("mapping.mapper");
    EXPECT_NE(t, nullptr);
    engine::ParamValues v;
    for (const auto& spec : t->params) v.Set(spec.key, spec.default_value);
    for (auto& [k, value] : set) v.Set(k, value);
    return v;
  }

  engine::Registry registry_;
};

// A corridor 8 m wide with posts, on flat ground, seen from (x, 0) with the sensor 1.5 m up:
// points in the sensor frame.
std::shared_ptr<msgs::PointCloud> Scan(double x, int64_t stamp_ns) {
  auto c = std::make_shared<msgs::PointCloud>();
  c->header.stamp_ns = stamp_ns;
  c->header.frame_id = "velodyne";
  auto add = [&](double wx, double wy, double wz) {
    msgs::Point p;
    p.x = float(wx - x);
    p.y = float(wy);
    p.z = float(wz - 1.5);
    p.intensity = 30;
    if (std::hypot(p.x, p.y) < 25 && std::hypot(p.x, p.y) > 1.5) c->points.push_back(p);
  };
  for (double wx = -10; wx <= 40; wx += 0.2) {
    for (double wz = 0; wz <= 3; wz += 0.2) {
      add(wx, -4, wz);
      add(wx, 4, wz);
    }
    for (double wy = -4; wy <= 4; wy += 0.4) add(wx, wy, 0);
  }
  for (double post = 0; post <= 30; post += 7.3) {
    for (double wz = 0; wz <= 2; wz += 0.1) {
      for (double a = 0; a < 2 * M_PI; a += 0.3)
        add(post + 0.2 * std::cos(a), 2 + 0.2 * std::sin(a), wz);
    }
  }
  return c;
}

std::shared_ptr<msgs::PoseStamped> Odom(double x, int64_t stamp_ns) {
  auto p = std::make_shared<msgs::PoseStamped>();
  p->header.stamp_ns = stamp_ns;
  p->pose.position = {x, 0, 0};
  return p;
}

TEST_F(MappingNodes, EmitsPosesAndPathsAndWritesEveryOutputAtClose) {
  const fs::path dir = fs::temp_directory_path() / "navgraph_mapping_nodes_test";
  fs::remove_all(dir);
  const engine::NodeType* t = registry_.Find("mapping.mapper");
  // Two keyframe clouds in memory, the rest spilled to path/keyframes as they are made.
  const auto values = Values({{"path", dir.string()}, {"mount_z", 1.5}, {"resident_keyframes", 2}});
  ASSERT_EQ(t->check(values), "");
  // An earlier run's keyframes in the same path: gone at Open, so they cannot mix with
  // this run's clouds.
  fs::create_directories(dir / "keyframes");
  std::ofstream(dir / "keyframes" / "index.txt") << "navgraph_keyframes 1\n";
  std::ofstream(dir / "keyframes" / "kf_000999.pcd") << "stale";
  auto node = t->make_node(values);
  node->Open();
  EXPECT_FALSE(fs::exists(dir / "keyframes" / "index.txt"));
  EXPECT_FALSE(fs::exists(dir / "keyframes" / "kf_000999.pcd"));
  int paths = 0;
  for (int i = 0; i < 12; ++i) {
    const int64_t stamp = 1'000'000'000 + i * 500'000'000LL;
    const double x = 0.75 * i;
    // The odometry overestimates the distance by 4 %; ICP against the corridor's posts
    // keeps the map straight.
    FakeContext ctx("mapper", {Msg(Scan(x, stamp)), Msg(Odom(1.04 * x, stamp))});
    node->Process(ctx);
    const auto pose = ctx.Out<msgs::PoseStamped>(0);
    ASSERT_NE(pose, nullptr);
    EXPECT_EQ(pose->header.frame_id, "map");
    EXPECT_EQ(pose->header.stamp_ns, stamp);
    if (ctx.Out<msgs::Path>(1)) ++paths;
  }
  EXPECT_GE(paths, 4);  // 8.25 m of travel, a keyframe every 2 m
  FakeContext close_ctx("mapper", {});
  node->Close(close_ctx);
  for (const char* f : {"map/map.pcd", "map/map.ply", "trajectory.tum", "lidar_trajectory.tum",
                        "pose_graph.g2o", "keyframes/index.txt", "map.png", "mapping.json"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  const auto trajectory = io::ReadTum(dir / "trajectory.tum");
  ASSERT_EQ(int(trajectory.size()), paths);
  // ICP, not the 4 % too long odometry, placed the last keyframe (the truth: 0.75 m per
  // revolution, base at z = 0).
  const auto& last = trajectory.back();
  const double truth_x = 0.75 * ((last.stamp_ns - 1'000'000'000) / 500'000'000);
  EXPECT_NEAR(last.position.x(), truth_x, 0.05);
  EXPECT_NEAR(last.position.z(), 0.0, 0.05);
  const auto graph = mapping::ReadG2o((dir / "pose_graph.g2o").string());
  EXPECT_EQ(graph.dimension, 3);
  EXPECT_EQ(graph.graph3d.NumVertices(), paths);
  EXPECT_GT(io::ReadPcd(dir / "map" / "map.pcd").size(), 1000u);
  // What navgraph merge reads: every keyframe with its graph vertex, posed as optimised.
  const mapping::MapRun run = mapping::ReadMapRun(dir);
  ASSERT_EQ(int(run.keyframes.keyframes.size()), paths);
  const Eigen::Vector3d sensor = run.keyframes.keyframes.back().pose.translation();
  EXPECT_NEAR(sensor.x(), last.position.x(), 1e-4);  // mount_z 1.5: the sensor above the base
  EXPECT_NEAR(sensor.z(), last.position.z() + 1.5, 1e-4);
  EXPECT_FALSE(run.keyframes.keyframes.back().cloud.empty());
  fs::remove_all(dir);
}

TEST_F(MappingNodes, RefusesInconsistentParametersAndNonFinitePoses) {
  const engine::NodeType* t = registry_.Find("mapping.mapper");
  const std::string error = t->check(Values({{"min_range", 60.0}, {"max_range", 50.0}}));
  EXPECT_NE(error.find("map.max_range = 50. Violated constraint: max_range > min_range"),
            std::string::npos)
      << error;
  auto node = t->make_node(Values({}));
  auto bad = Odom(0, 0);
  bad->pose.position[1] = NAN;
  FakeContext ctx("mapper", {Msg(Scan(0, 0)), Msg(bad)});
  EXPECT_THROW(node->Process(ctx), std::runtime_error);
  // An empty cloud is a keyframe without ICP, not an error.
  FakeContext empty("mapper", {Msg(std::make_shared<msgs::PointCloud>()), Msg(Odom(0, 0))});
  node->Process(empty);
  EXPECT_NE(empty.Out<msgs::PoseStamped>(0), nullptr);
}

// graphs/sim_mapping.yaml end to end: the simulator in the graph, the whole perception, the
// mapper; 20 s of the small scenario (≈ 28 m of driving).
TEST(SimMappingGraph, BuildsAMapFromTheSimulatorInTheGraph) {
  const fs::path dir = fs::temp_directory_path() / "navgraph_sim_mapping_test";
  fs::remove_all(dir);
  const auto r =
      testing_support::Run(NAVGRAPH_BINARY,
                           {"run", std::string(NAVGRAPH_SOURCE_DIR) + "/graphs/sim_mapping.yaml",
                            "--out", dir.string(), "-q"},
                           dir / "scratch");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream json(dir / "mapping.json");
  std::stringstream text;
  text << json.rdbuf();
  EXPECT_NE(text.str().find("\"keyframes\""), std::string::npos);
  const auto trajectory = io::ReadTum(dir / "trajectory.tum");
  ASSERT_GE(trajectory.size(), 8u);
  double path = 0;
  for (size_t i = 1; i < trajectory.size(); ++i)
    path += (trajectory[i].position - trajectory[i - 1].position).norm();
  EXPECT_GT(path, 15.0);
  EXPECT_LT(path, 40.0);
  EXPECT_GT(io::ReadPcd(dir / "map" / "map.pcd").size(), 10000u);
  const auto graph = mapping::ReadG2o((dir / "pose_graph.g2o").string());
  EXPECT_EQ(graph.graph3d.NumVertices(), int(trajectory.size()));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace navgraph
