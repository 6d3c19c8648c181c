#include "perception/front_end.hpp"

#include <sstream>
#include <stdexcept>

#include "navgraph/base/violation.hpp"

namespace navgraph::perception {

FrontEndConfig::FrontEndConfig() {
  ground.cell_size = 0.5f;
  ground.max_height_diff = 0.15f;
  ground.ground_z_max = -1.0f;
  ground.point_tolerance = 0.03f;
  clustering.tolerance = 0.5f;
  clustering.min_points = 3;
}

std::string Validate(const FrontEndConfig& c) {
  std::ostringstream out;
  base::AppendPrefixed(out, "ground.", Validate(c.ground));
  base::AppendPrefixed(out, "clustering.", Validate(c.clustering));
  base::AppendPrefixed(out, "stacked.", Validate(c.stacked));
  base::AppendPrefixed(out, "splitter.", Validate(c.splitter));
  base::AppendPrefixed(out, "candidates.", Validate(c.candidates));
  base::AppendPrefixed(out, "features.", Validate(c.features));
  return out.str();
}

std::string ModelLayout(const HumanFeatureConfig& features) {
  return std::string(HumanFeatureLayout()) + ";" + HumanFeatureConfigKey(features);
}

namespace {
const FrontEndConfig& Checked(const FrontEndConfig& c) {
  if (const std::string e = Validate(c); !e.empty()) {
    throw std::invalid_argument("FrontEndConfig: " + e);
  }
  return c;
}
}  // namespace

FrontEnd::FrontEnd(const FrontEndConfig& config)
    : config_(Checked(config)),
      ground_(config.ground),
      clusterer_(config.clustering),
      splitter_(config.splitter),
      features_(config.features) {}

void FrontEnd::Process(std::span<const msgs::Point> points, FrontEndFrame* f) {
  ground_.Remove(points, &f->ground);
  f->obstacles.clear();
  f->obstacles.reserve(f->ground.obstacle_indices.size());
  for (uint32_t i : f->ground.obstacle_indices) f->obstacles.push_back(points[i]);
  clusterer_.Cluster(f->obstacles, &raw_);
  const Clusters* clusters = &raw_;
  f->stacked = {};
  f->split = {};
  if (config_.merge_stacked) {
    f->stacked = MergeStackedClusters(f->obstacles, raw_, config_.stacked, &merged_);
    clusters = &merged_;
  }
  if (config_.split) {
    f->split = splitter_.Split(f->obstacles, *clusters, &f->clusters);
  } else {
    f->clusters = *clusters;
  }
  const size_t n = f->clusters.size();
  f->shapes.resize(n);
  f->feature_row.assign(n, -1);
  f->features.clear();
  int rows = 0;
  for (size_t k = 0; k < n; ++k) {
    f->shapes[k] = DescribeCluster(f->obstacles, f->clusters[k]);
    if (!IsCandidate(f->shapes[k], config_.candidates)) continue;
    f->feature_row[k] = rows++;
    f->features.resize(static_cast<size_t>(rows) * kHumanFeatureDims);
    features_.Compute(
        f->obstacles, f->clusters[k],
        std::span<float>(f->features)
            .subspan(static_cast<size_t>(rows - 1) * kHumanFeatureDims, kHumanFeatureDims));
  }
}

void CandidateObservations(const FrontEndFrame& frame, std::span<const double> probabilities,
                           std::vector<Observation>* observations, Clusters* candidates) {
  observations->clear();
  candidates->clear();
  for (size_t k = 0; k < frame.clusters.size(); ++k) {
    const int row = frame.feature_row[k];
    if (row < 0) continue;
    Observation o;
    o.centroid = frame.shapes[k].centroid;
    o.size = frame.shapes[k].max - frame.shapes[k].min;
    o.probability = static_cast<float>(probabilities[row]);
    o.candidate = true;
    o.cluster = static_cast<uint32_t>(candidates->size());
    observations->push_back(o);
    candidates->Add(frame.clusters[k]);
  }
}

}  // namespace navgraph::perception
