#pragma once

// Summary statistics of error sets, shared by the trajectory and map metrics of
// `navgraph eval` (docs/mapping-eval.md).

#include <cstddef>
#include <vector>

namespace navgraph::mapping {

// Statistics of a set of errors; all 0 (count 0) for an empty set.
struct ErrorStats {
  size_t count = 0;
  double rmse = 0.0;  // sqrt(mean of squares)
  double mean = 0.0;
  double median = 0.0;  // linear interpolation between order statistics (numpy's default)
  double p95 = 0.0;     // 95th percentile, same interpolation
  double std = 0.0;     // population standard deviation, as evo's
  double min = 0.0;
  double max = 0.0;
};

// O(n) (selection, not a sort): fine for the ~10 M distances of a large map.
ErrorStats ComputeStats(std::vector<double> errors);

}  // namespace navgraph::mapping
