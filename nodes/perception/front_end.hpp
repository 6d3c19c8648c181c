#pragma once

// The per-revolution front of the human recognition (paper Sec. 4.1), as one plain
// object: ground removal, Euclidean clustering of the obstacle points, the PCA split of
// merged clusters, the candidate gates and the 342 features of each candidate. The
// graph runs the same steps as separate nodes (perception.ground_removal,
// perception.cluster, perception.svm); this class is what the SVM training, the scores
// and the pipeline bench run, so that all of them see exactly the graph's clusters.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "navgraph/msgs/messages.hpp"
#include "perception/cluster_split.hpp"
#include "perception/clusters.hpp"
#include "perception/euclidean_clustering.hpp"
#include "perception/ground_removal.hpp"
#include "perception/human_candidates.hpp"
#include "perception/human_features.hpp"
#include "perception/people_tracker.hpp"
#include "perception/stacked_merge.hpp"

namespace navgraph::perception {

struct FrontEndConfig {
  GroundRemovalConfig ground;
  ClusteringConfig clustering;
  bool merge_stacked = true;
  StackedMergeConfig stacked;
  bool split = true;
  ClusterSplitConfig splitter;
  CandidateConfig candidates;
  HumanFeatureConfig features;
  FrontEndConfig();  // the defaults of graphs/perception.yaml
};

std::string Validate(const FrontEndConfig& config);

// The layout string a model trained on these features carries (and Load checks): the
// feature layout and version, and the feature grid's settings, so that a model trained
// with other grid extents is refused rather than read wrongly.
std::string ModelLayout(const HumanFeatureConfig& features);

struct FrontEndFrame {
  GroundRemovalResult ground;          // indices into the input
  std::vector<msgs::Point> obstacles;  // the input's obstacle points, in input order
  Clusters clusters;                   // into obstacles (after the split)
  StackedMergeStats stacked;
  SplitStats split;
  std::vector<ClusterShape> shapes;  // one per cluster
  std::vector<int32_t> feature_row;  // per cluster: its row in features, -1 = no candidate
  std::vector<float> features;       // candidates x kHumanFeatureDims, row-major
  int candidates() const { return static_cast<int>(features.size() / kHumanFeatureDims); }
};

class FrontEnd {
 public:
  explicit FrontEnd(const FrontEndConfig& config = {});  // throws std::invalid_argument
  // points: one revolution in the sensor frame (z up). Fills *frame, reusing its buffers.
  void Process(std::span<const msgs::Point> points, FrontEndFrame* frame);
  const FrontEndConfig& config() const { return config_; }

 private:
  FrontEndConfig config_;
  GroundRemover ground_;
  EuclideanClusterer clusterer_;
  ClusterSplitter splitter_;
  HumanFeatureExtractor features_;
  Clusters raw_, merged_;
};

// What the tracker sees of one revolution: one Observation per candidate cluster of
// frame, with probabilities[row] (the classifier's P(person) of its feature row), and the
// candidates' clusters copied into *candidates in the same order (Observation::cluster
// indexes them, as the human remover expects). Both outputs are cleared first.
void CandidateObservations(const FrontEndFrame& frame, std::span<const double> probabilities,
                           std::vector<Observation>* observations, Clusters* candidates);

}  // namespace navgraph::perception
