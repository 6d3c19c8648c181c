#include "mapping/eval/eval_stats.hpp"

#include <algorithm>
#include <cmath>

namespace navgraph::mapping {
namespace {

// The q-quantile with numpy's linear interpolation; reorders v.
double Quantile(std::vector<double>& v, double q) {
  const double pos = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(lo), v.end());
  const double a = v[lo];
  if (lo + 1 >= v.size()) return a;
  const double b = *std::min_element(v.begin() + static_cast<std::ptrdiff_t>(lo) + 1, v.end());
  return a + (pos - static_cast<double>(lo)) * (b - a);
}

}  // namespace

ErrorStats ComputeStats(std::vector<double> e) {
  ErrorStats s;
  s.count = e.size();
  if (e.empty()) return s;
  double sum = 0.0, sum2 = 0.0;
  s.min = e.front();
  s.max = e.front();
  for (double v : e) {
    sum += v;
    sum2 += v * v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
  }
  const double n = static_cast<double>(e.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sum2 / n);
  s.std = std::sqrt(std::max(0.0, sum2 / n - s.mean * s.mean));
  s.p95 = Quantile(e, 0.95);
  s.median = Quantile(e, 0.5);
  return s;
}

}  // namespace navgraph::mapping
