// perception.cluster: the node adapter of the Euclidean clustering and the cluster split
// (paper Sec. 4.1); the algorithms are euclidean_clustering.cpp and cluster_split.cpp.
//
// It emits every cluster of a revolution as a Detection: point_indices into the obstacle
// cloud it was given, centroid = the mean of its points, size = length, width, height of
// its x-y principal-axes box, yaw = that box's heading. perception.svm reads them with
// the same cloud.

#include <memory>
#include <span>
#include <string>

#include "navgraph/base/object_pool.hpp"
#include "navgraph/engine/registry.hpp"
#include "perception/cluster_split.hpp"
#include "perception/euclidean_clustering.hpp"
#include "perception/front_end.hpp"
#include "perception/human_candidates.hpp"
#include "perception/register.hpp"

namespace navgraph::perception {
namespace {

using engine::AtLeast;
using engine::Between;

struct ClusterNodeConfig {
  ClusteringConfig clustering;
  bool split = true;
  ClusterSplitConfig splitter;
  ClusterNodeConfig() { clustering = FrontEndConfig().clustering; }
};

std::string Validate(const ClusterNodeConfig& c) {
  std::string e = Validate(c.clustering);
  const std::string s = Validate(c.splitter);
  if (!s.empty()) e += (e.empty() ? "" : "\n") + s;
  return e;
}

const engine::ConfigBinder<ClusterNodeConfig>& Binder() {
  static const engine::ConfigBinder<ClusterNodeConfig> binder = [] {
    engine::ConfigBinder<ClusterNodeConfig> b;
    using C = ClusterNodeConfig;
    b.Param("tolerance", &C::clustering, &ClusteringConfig::tolerance, "m",
            "Points within this 3D distance are in one cluster (single linkage, as PCL's "
            "EuclideanClusterExtraction)",
            Between(0.01, 10.0))
        .Param("min_points", &C::clustering, &ClusteringConfig::min_points, "",
               "Smaller clusters are dropped", AtLeast(1))
        .Param("max_points", &C::clustering, &ClusteringConfig::max_points, "",
               "Larger clusters are dropped", AtLeast(1))
        .Param("split", &C::split, "",
               "Split clusters of a person and a wall, pole or another person (PCA + boxes)");
    return b;
  }();
  return binder;
}

msgs::Detection ClusterDetection(std::span<const msgs::Point> points,
                                 std::span<const uint32_t> cluster, uint32_t id) {
  const ClusterShape s = DescribeCluster(points, cluster);
  msgs::Detection d;
  d.id = id;
  d.centroid = {s.centroid.x(), s.centroid.y(), s.centroid.z()};
  d.size = {s.length, s.width, s.max.z() - s.min.z()};
  d.yaw = s.yaw;
  d.point_indices.assign(cluster.begin(), cluster.end());
  return d;
}

struct ClusterWorker {
  EuclideanClusterer clusterer;
  ClusterSplitter splitter;
  Clusters raw, split;
  explicit ClusterWorker(const ClusterNodeConfig& c)
      : clusterer(c.clustering), splitter(c.splitter) {}
};

// Port indices: the order of the inputs and outputs RegisterClusterNode declares.
constexpr int kInCloud = 0;
constexpr int kOutClusters = 0;

// Pure per message: may run in parallel (each call borrows a worker).
class ClusterNode : public engine::Node {
 public:
  explicit ClusterNode(const ClusterNodeConfig& config) : config_(config) {}

  void Process(engine::ProcessContext& ctx) override {
    const auto cloud = ctx.Input<msgs::PointCloud>(kInCloud);
    auto w = pool_.Borrow([&] { return std::make_unique<ClusterWorker>(config_); });
    w->clusterer.Cluster(cloud->points, &w->raw);
    const Clusters* clusters = &w->raw;
    if (config_.split) {
      w->splitter.Split(cloud->points, w->raw, &w->split);
      clusters = &w->split;
    }
    auto out = std::make_shared<msgs::Detections>();
    out->header = cloud->header;
    out->detections.reserve(clusters->size());
    for (size_t k = 0; k < clusters->size(); ++k) {
      out->detections.push_back(ClusterDetection(cloud->points, (*clusters)[k], uint32_t(k)));
    }
    ctx.Emit(kOutClusters, std::move(out));
  }

 private:
  ClusterNodeConfig config_;
  base::ObjectPool<ClusterWorker> pool_;
};

}  // namespace

void RegisterClusterNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "perception.cluster";
  t.summary = "Euclidean clustering + PCA split of merged clusters (paper Sec. 4.1)";
  t.description =
      "Clusters the points by Euclidean distance (exactly the clusters of PCL's "
      "EuclideanClusterExtraction, on a voxel grid), then splits clusters that hold a person "
      "next to a wall, tree or pole, or people walking together, along their principal axis "
      "(docs/perception.md). Emits one detection per cluster: point_indices into the input "
      "cloud, centroid, the x-y principal-axes box (size = length, width, height; yaw).";
  t.inputs = {engine::Port<msgs::PointCloud>("cloud", "Obstacle points (ground removed)")};
  t.outputs = {engine::Port<msgs::Detections>("clusters", "Every cluster of the cloud")};
  t.params = Binder().specs();
  t.parallel_safe = true;
  t.check = [](const engine::ParamValues& v) { return Validate(Binder().Build(v)); };
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<ClusterNode>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::perception
