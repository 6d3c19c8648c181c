#include "perception/stacked_merge.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/violation.hpp"

namespace navgraph::perception {

std::string Validate(const StackedMergeConfig& c) {
  std::ostringstream out;
  if (!(c.ring_spacing > 0.f && c.ring_spacing < 1.f)) {
    base::AddViolation(out, "ring_spacing", c.ring_spacing, "0 < ring_spacing < 1 rad");
  }
  if (!(c.gap_factor > 0.f && std::isfinite(c.gap_factor))) {
    base::AddViolation(out, "gap_factor", c.gap_factor, "gap_factor > 0");
  }
  if (!(c.xy_tolerance >= 0.f && std::isfinite(c.xy_tolerance))) {
    base::AddViolation(out, "xy_tolerance", c.xy_tolerance, "xy_tolerance >= 0");
  }
  if (!(c.min_range >= 0.f)) base::AddViolation(out, "min_range", c.min_range, "min_range >= 0");
  if (!(c.max_merged_height > 0.f)) {
    base::AddViolation(out, "max_merged_height", c.max_merged_height, "max_merged_height > 0");
  }
  return out.str();
}

namespace {

struct Box {
  float x0, x1, y0, y1, z0, z1;
  float range;
  bool valid;
};

uint32_t Find(std::vector<uint32_t>& parent, uint32_t a) {
  while (parent[a] != a) {
    parent[a] = parent[parent[a]];
    a = parent[a];
  }
  return a;
}

}  // namespace

StackedMergeStats MergeStackedClusters(std::span<const msgs::Point> points, const Clusters& in,
                                       const StackedMergeConfig& config, Clusters* out) {
  if (const std::string e = Validate(config); !e.empty()) {
    throw std::invalid_argument("StackedMergeConfig: " + e);
  }
  const size_t n = in.size();
  std::vector<Box> boxes(n);
  for (size_t k = 0; k < n; ++k) {
    Box b{INFINITY, -INFINITY, INFINITY, -INFINITY, INFINITY, -INFINITY, 0.f, false};
    double sx = 0, sy = 0;
    uint32_t count = 0;
    for (uint32_t i : in[k]) {
      const msgs::Point& p = points[i];
      if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))) continue;
      b.x0 = std::min(b.x0, p.x), b.x1 = std::max(b.x1, p.x);
      b.y0 = std::min(b.y0, p.y), b.y1 = std::max(b.y1, p.y);
      b.z0 = std::min(b.z0, p.z), b.z1 = std::max(b.z1, p.z);
      sx += p.x, sy += p.y;
      ++count;
    }
    if (count > 0) {
      b.valid = true;
      b.range = static_cast<float>(std::hypot(sx / count, sy / count));
    }
    boxes[k] = b;
  }
  // Candidates by x: sorted by x0, each compared with those starting before its x1 + tol.
  std::vector<uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(),
            [&](uint32_t a, uint32_t b) { return boxes[a].x0 < boxes[b].x0; });
  std::vector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  // The column a merged set spans, kept at its root, so that merging never grows a
  // column past max_merged_height.
  std::vector<float> z0(n), z1(n);
  for (size_t k = 0; k < n; ++k) z0[k] = boxes[k].z0, z1[k] = boxes[k].z1;
  StackedMergeStats stats;
  const float tol = config.xy_tolerance;
  const float step = std::tan(config.ring_spacing) * config.gap_factor;
  for (size_t ai = 0; ai < n; ++ai) {
    const uint32_t a = order[ai];
    const Box& A = boxes[a];
    if (!A.valid) continue;
    for (size_t bi = ai + 1; bi < n; ++bi) {
      const uint32_t b = order[bi];
      const Box& B = boxes[b];
      if (B.x0 > A.x1 + tol) break;
      if (!B.valid || B.y0 > A.y1 + tol || A.y0 > B.y1 + tol) continue;
      const float range = std::min(A.range, B.range);
      if (range < config.min_range) continue;
      const float gap = std::max(B.z0 - A.z1, A.z0 - B.z1);  // < 0: they overlap in z
      if (gap > range * step) continue;
      const uint32_t ra = Find(parent, a), rb = Find(parent, b);
      if (ra == rb) continue;
      const float lo = std::min(z0[ra], z0[rb]), hi = std::max(z1[ra], z1[rb]);
      if (hi - lo > config.max_merged_height) continue;
      parent[rb] = ra;
      z0[ra] = lo, z1[ra] = hi;
      ++stats.merges;
    }
  }
  // Gather the merged sets; indices ascending, clusters by size then smallest index.
  std::vector<std::vector<uint32_t>> sets(n);
  for (size_t k = 0; k < n; ++k) {
    auto& s = sets[Find(parent, uint32_t(k))];
    s.insert(s.end(), in[k].begin(), in[k].end());
  }
  std::vector<uint32_t> roots;
  for (size_t k = 0; k < n; ++k) {
    if (!sets[k].empty()) {
      std::sort(sets[k].begin(), sets[k].end());
      roots.push_back(uint32_t(k));
    }
  }
  std::sort(roots.begin(), roots.end(), [&](uint32_t a, uint32_t b) {
    if (sets[a].size() != sets[b].size()) return sets[a].size() > sets[b].size();
    return sets[a].front() < sets[b].front();
  });
  out->clear();
  for (uint32_t r : roots) out->Add(sets[r]);
  return stats;
}

}  // namespace navgraph::perception
