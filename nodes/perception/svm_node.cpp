// perception.svm: the node adapter of the human recognition (paper Sec. 4.1): the shape
// gates of human_candidates.cpp, the features of human_features.cpp and the classifier of
// svm_classifier.cpp.
//
// It keeps the candidate clusters of perception.cluster (Detections whose point_indices
// index into the cloud joined with them) with their P(person) in score, labelled
// pedestrian or obstacle.

#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "navgraph/base/object_pool.hpp"
#include "navgraph/engine/registry.hpp"
#include "perception/front_end.hpp"
#include "perception/human_candidates.hpp"
#include "perception/human_features.hpp"
#include "perception/perception_nodes.hpp"
#include "perception/register.hpp"
#include "perception/svm_classifier.hpp"

namespace navgraph::perception {
namespace {

using engine::AtLeast;
using engine::Between;

struct SvmNodeConfig {
  std::string model;
  double threshold = 0.5;  // P(person) at or above which a cluster is labelled a person
  CandidateConfig candidates;
  HumanFeatureConfig features;
};

const engine::ConfigBinder<SvmNodeConfig>& Binder() {
  static const engine::ConfigBinder<SvmNodeConfig> binder = [] {
    engine::ConfigBinder<SvmNodeConfig> b;
    using C = SvmNodeConfig;
    using G = CandidateConfig;
    b.Required("model", &C::model,
               "Classifier file written by `navgraph train-svm` (graphs/models/human_svm.yml.gz)")
        .Param("threshold", &C::threshold, "",
               "P(person) at or above which a cluster is labelled a person", Between(0.0, 1.0))
        .Param("min_points", &C::candidates, &G::min_points, "",
               "Candidates: at least this many points", AtLeast(1))
        .Param("min_height", &C::candidates, &G::min_height, "m", "Candidates: z extent at least",
               Between(0.0, 10.0))
        .Param("max_height", &C::candidates, &G::max_height, "m", "Candidates: z extent at most",
               Between(0.0, 10.0))
        .Param("max_length", &C::candidates, &G::max_length, "m",
               "Candidates: footprint length at most", Between(0.0, 10.0))
        .Param("max_width", &C::candidates, &G::max_width, "m",
               "Candidates: footprint width at most", Between(0.0, 10.0))
        .Param("max_range", &C::candidates, &G::max_range, "m",
               "Candidates: x-y distance from the sensor at most", Between(0.0, 1000.0))
        .Param("ground_z", &C::candidates, &G::ground_z, "m",
               "Height of the ground in the sensor frame (minus the sensor's height)",
               Between(-100.0, 100.0))
        .Param("max_bottom_above_ground", &C::candidates, &G::max_bottom_above_ground, "m",
               "Candidates: lowest point at most this above the ground", Between(0.0, 10.0));
    return b;
  }();
  return binder;
}

std::string Validate(const SvmNodeConfig& c) {
  std::string e = Validate(c.candidates);
  const std::string f = Validate(c.features);
  if (!f.empty()) e += (e.empty() ? "" : "\n") + f;
  return e;
}

// Port indices: the order of the inputs and outputs RegisterSvmNode declares.
constexpr int kInCloud = 0, kInClusters = 1;
constexpr int kOutDetections = 0;

// Detections (from perception.cluster) index into the cloud they were made from: the
// primary input. Pure per message.
class SvmNode : public engine::Node {
 public:
  explicit SvmNode(const SvmNodeConfig& config) : config_(config) {}

  void Open() override {
    classifier_ =
        HumanClassifier::Load(config_.model, ModelLayout(config_.features), kHumanFeatureDims);
  }

  void Process(engine::ProcessContext& ctx) override {
    const auto cloud = ctx.Input<msgs::PointCloud>(kInCloud);
    const auto clusters = ctx.Input<msgs::Detections>(kInClusters);
    auto out = std::make_shared<msgs::Detections>();
    out->header = cloud->header;
    if (!clusters) {  // nothing joined within the tolerance
      ctx.Emit(kOutDetections, std::move(out));
      return;
    }
    std::vector<float> features;
    {
      auto extractor =
          pool_.Borrow([&] { return std::make_unique<HumanFeatureExtractor>(config_.features); });
      for (const msgs::Detection& d : clusters->detections) {
        for (uint32_t i : d.point_indices) {
          if (i >= cloud->points.size()) {
            throw std::invalid_argument("cluster " + std::to_string(d.id) + " has point index " +
                                        std::to_string(i) + " past the cloud's " +
                                        std::to_string(cloud->points.size()) +
                                        " points: the clusters are not of this cloud");
          }
        }
        const ClusterShape shape = DescribeCluster(cloud->points, d.point_indices);
        if (!IsCandidate(shape, config_.candidates)) continue;
        out->detections.push_back(d);
        features.resize(features.size() + kHumanFeatureDims);
        extractor->Compute(cloud->points, d.point_indices,
                           std::span<float>(features).last(kHumanFeatureDims));
      }
    }  // the extractor goes back to the pool
    const int n = static_cast<int>(out->detections.size());
    std::vector<double> probabilities(n);
    if (n > 0) classifier_.Score(features, n, {}, probabilities);
    for (int k = 0; k < n; ++k) {
      msgs::Detection& d = out->detections[k];
      d.score = static_cast<float>(probabilities[k]);
      d.label = probabilities[k] >= config_.threshold ? kPedestrianLabel : kObstacleLabel;
    }
    ctx.Emit(kOutDetections, std::move(out));
  }

 private:
  SvmNodeConfig config_;
  HumanClassifier classifier_;
  base::ObjectPool<HumanFeatureExtractor> pool_;
};

}  // namespace

void RegisterSvmNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "perception.svm";
  t.summary = "Human recognition: 342 shape features + SVM per candidate cluster (Sec. 4.1)";
  t.description =
      "For each cluster whose shape could be a standing or walking person (the candidate "
      "gates), computes the nine features of the paper's Table 1 (342 values, "
      "docs/perception-features.md) and the RBF SVM's P(person) (Platt-calibrated). Emits the "
      "candidates with score = P(person) and label pedestrian (7) at or above threshold, else "
      "obstacle (2). The model must match the feature layout: a model of another layout or "
      "dimension is refused at start, naming the file.";
  t.inputs = {engine::Port<msgs::PointCloud>("cloud", "The cloud the clusters index into"),
              engine::Port<msgs::Detections>("clusters", "perception.cluster's clusters")};
  t.outputs = {engine::Port<msgs::Detections>("detections", "Candidates with P(person)")};
  t.params = Binder().specs();
  t.parallel_safe = true;
  t.join = engine::JoinPolicy::kNearestStamp;
  t.check = [](const engine::ParamValues& v) { return Validate(Binder().Build(v)); };
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<SvmNode>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::perception
