// The perception node adapters on hand-made messages (bad input: empty clouds, NaN
// points, a single point, a model file of another layout), and graphs/sim_perception.yaml
// end to end on a few seconds of the small simulated scenario.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "navgraph/engine/node.hpp"
#include "navgraph/engine/registry.hpp"
#include "register_all.hpp"
#include "support/fake_context.hpp"

namespace navgraph {
namespace {

namespace fs = std::filesystem;

using testing::FakeContext;
using testing::Msg;

class PerceptionNodes : public ::testing::Test {
 protected:
  void SetUp() override { RegisterAllNodes(registry_); }

  std::unique_ptr<engine::Node> Make(const std::string& kind,
                                     std::map<std::string, engine::ParamValue> set = {}) {
    const engine::NodeType* t = registry_.Find(kind);
    EXPECT_NE(t, nullptr) << kind;
    engine::ParamValues v;
    for (const auto& spec : t->params) {
      if (!spec.required) v.Set(spec.key, spec.default_value);
    }
    for (auto& [k, value] : set) v.Set(k, value);
    if (t->check) {
      const std::string e = t->check(v);
      EXPECT_EQ(e, "") << kind;
    }
    return t->make_node(v);
  }

  engine::Registry registry_;
};

std::shared_ptr<msgs::PointCloud> Cloud(std::vector<msgs::Point> points) {
  auto c = std::make_shared<msgs::PointCloud>();
  c->header.stamp_ns = 1'000'000'000;
  c->header.frame_id = "velodyne";
  c->points = std::move(points);
  return c;
}

msgs::Point P(float x, float y, float z) {
  msgs::Point p;
  p.x = x;
  p.y = y;
  p.z = z;
  return p;
}

// A standing person (a 0.5 x 0.3 x 1.7 m column of points) 6 m ahead, on flat ground.
std::vector<msgs::Point> PersonOnGround() {
  std::vector<msgs::Point> pts;
  for (float x = -10.f; x <= 10.f; x += 0.25f) {
    for (float y = -10.f; y <= 10.f; y += 0.25f) pts.push_back(P(x, y, -1.5f));
  }
  for (float z = -1.45f; z <= 0.2f; z += 0.05f) {
    for (float y = -0.25f; y <= 0.25f; y += 0.05f) pts.push_back(P(6.f, y, z));
  }
  return pts;
}

TEST_F(PerceptionNodes, ClusterHandlesEmptyNanAndSinglePointClouds) {
  auto node = Make("perception.cluster");
  for (auto points : {std::vector<msgs::Point>{}, std::vector<msgs::Point>{P(NAN, 0, 0)},
                      std::vector<msgs::Point>{P(1, 2, 3)}}) {
    FakeContext ctx("cluster", {Msg(Cloud(points))});
    node->Process(ctx);
    auto out = ctx.Out<msgs::Detections>(0);
    ASSERT_NE(out, nullptr);
    EXPECT_TRUE(out->detections.empty());  // min_points 3: no cluster of one point
  }
  FakeContext ctx("cluster", {Msg(Cloud(PersonOnGround()))});
  node->Process(ctx);
  EXPECT_GE(ctx.Out<msgs::Detections>(0)->detections.size(), 1u);
}

TEST_F(PerceptionNodes, SvmRefusesAModelOfAnotherLayoutNamingTheFile) {
  const fs::path bad =
      fs::temp_directory_path() / ("navgraph_bad_model_" + std::to_string(::getpid()) + ".yml");
  {
    std::ofstream f(bad);
    f << "%YAML:1.0\n---\nformat: navgraph.human_classifier\nversion: 1\n"
      << "layout: \"other.features.v9:f1=3\"\ndims: 3\n";
  }
  auto node = Make("perception.svm", {{"model", bad.string()}});
  try {
    node->Open();
    FAIL() << "a model of another layout was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
  }
  fs::remove(bad);
  auto missing = Make("perception.svm", {{"model", std::string("/nonexistent/model.yml.gz")}});
  EXPECT_THROW(missing->Open(), std::exception);
}

TEST_F(PerceptionNodes, SvmScoresCandidatesAndRejectsForeignClusters) {
  auto node = Make("perception.svm",
                   {{"model", std::string(NAVGRAPH_SOURCE_DIR "/graphs/models/human_svm.yml.gz")}});
  node->Open();
  // The obstacle points of the scene: the person column only.
  std::vector<msgs::Point> person;
  for (const auto& p : PersonOnGround()) {
    if (p.z > -1.49f) person.push_back(p);
  }
  auto cloud = Cloud(person);
  auto clusters = std::make_shared<msgs::Detections>();
  clusters->header = cloud->header;
  msgs::Detection d;
  for (uint32_t i = 0; i < person.size(); ++i) d.point_indices.push_back(i);
  clusters->detections.push_back(d);
  {
    FakeContext ctx("svm", {Msg(cloud), Msg(clusters)});
    node->Process(ctx);
    auto out = ctx.Out<msgs::Detections>(0);
    ASSERT_EQ(out->detections.size(), 1u);  // a person-sized column is a candidate
    EXPECT_GE(out->detections[0].score, 0.f);
    EXPECT_LE(out->detections[0].score, 1.f);
  }
  {  // Empty cloud and no clusters: an empty result.
    FakeContext ctx("svm", {Msg(Cloud({})), Msg(std::make_shared<msgs::Detections>())});
    node->Process(ctx);
    EXPECT_TRUE(ctx.Out<msgs::Detections>(0)->detections.empty());
  }
  {  // Clusters of another cloud: a clear error, not a crash.
    FakeContext ctx("svm", {Msg(Cloud({P(1, 1, 1)})), Msg(clusters)});
    EXPECT_THROW(node->Process(ctx), std::invalid_argument);
  }
}

TEST_F(PerceptionNodes, TrackerAndRemoverOnEmptyAndNanInput) {
  auto tracker = Make("perception.tracker");
  auto remover = Make("perception.human_remover");
  auto empty = std::make_shared<msgs::Detections>();
  empty->header.stamp_ns = 1'000'000'000;
  FakeContext t("tracker", {Msg(empty), Msg(Cloud({})), {}});
  tracker->Process(t);
  EXPECT_TRUE(t.Out<msgs::Detections>(0)->detections.empty());
  // A person box removes the points inside it, keeps NaN points and the rest.
  auto people = std::make_shared<msgs::Detections>();
  msgs::Detection d;
  d.centroid = {6.f, 0.f, -0.6f};
  d.size = {0.5f, 0.5f, 1.8f};
  people->detections.push_back(d);
  FakeContext r("remover",
                {Msg(Cloud({P(6, 0, -0.5f), P(NAN, 0, 0), P(2, 2, -1.5f)})), Msg(people)});
  remover->Process(r);
  EXPECT_EQ(r.Out<msgs::PointCloud>(0)->points.size(), 2u);
  EXPECT_EQ(r.Out<msgs::PointCloud>(1)->points.size(), 1u);
}

TEST_F(PerceptionNodes, ObstacleGridOfEmptyAndNanClouds) {
  auto node = Make("perception.obstacle_grid");
  for (auto points :
       {std::vector<msgs::Point>{}, std::vector<msgs::Point>{P(NAN, NAN, NAN), P(1, 1, -1.5f)}}) {
    FakeContext ctx("grid", {Msg(Cloud(points))});
    node->Process(ctx);
    auto g = ctx.Out<msgs::Grid2D>(0);
    ASSERT_NE(g, nullptr);
    EXPECT_EQ(g->cells.size(), size_t(g->width) * g->height);
    EXPECT_EQ(g->header.stamp_ns, 1'000'000'000);
    size_t known = 0;
    for (float c : g->cells) known += c >= 0.f;
    EXPECT_LE(known, 1u);
  }
}

// graphs/sim_perception.yaml on 6 s of the small scenario: it runs, the outputs are there.
TEST(SimPerceptionGraph, RunsOnTheSimulatorInProcess) {
  const fs::path out =
      fs::temp_directory_path() / ("navgraph_sim_perception_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cmd = std::string(NAVGRAPH_BINARY) + " run " + NAVGRAPH_SOURCE_DIR +
                          "/graphs/sim_perception.yaml --set duration=6 --set every=5 --out " +
                          out.string() + " -q > " + out.string() + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_TRUE(fs::exists(out / "perception.mcap"));
  size_t pngs = 0, pcds = 0;
  for (const auto& e : fs::directory_iterator(out / "snapshots"))
    pngs += e.path().extension() == ".png";
  for (const auto& e : fs::directory_iterator(out / "static"))
    pcds += e.path().extension() == ".pcd";
  EXPECT_GE(pngs, 10u);  // 59 revolutions, every 5th
  EXPECT_EQ(pngs, pcds);
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

}  // namespace
}  // namespace navgraph
