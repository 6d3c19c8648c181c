#include "sim/crowd/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace navgraph::sim::crowd_internal {

using Eigen::Vector2d;

double DistanceToSegment(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  const Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

double DistanceToPolyline(const Vector2d& p, std::span<const Vector2d> line) {
  if (line.empty()) return std::numeric_limits<double>::infinity();
  if (line.size() == 1) return (line[0] - p).norm();
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < line.size(); ++i) {
    best = std::min(best, DistanceToSegment(p, line[i], line[i + 1]));
  }
  return best;
}

bool InsideRing(const Vector2d& p, std::span<const Vector2d> ring) {
  bool inside = false;
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Vector2d& a = ring[i];
    const Vector2d& b = ring[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

bool InsidePolygon(const Vector2d& p, const Polygon& polygon) {
  if (polygon.outer.size() < 3 || !InsideRing(p, polygon.outer)) return false;
  for (const auto& hole : polygon.holes) {
    if (hole.size() >= 3 && InsideRing(p, hole)) return false;
  }
  return true;
}

double DistanceToRing(const Vector2d& p, std::span<const Vector2d> ring) {
  if (ring.empty()) return std::numeric_limits<double>::infinity();
  double best = DistanceToSegment(p, ring.back(), ring.front());
  for (size_t i = 0; i + 1 < ring.size(); ++i) {
    best = std::min(best, DistanceToSegment(p, ring[i], ring[i + 1]));
  }
  return best;
}

double Length(std::span<const Vector2d> line) {
  double len = 0.0;
  for (size_t i = 0; i + 1 < line.size(); ++i) len += (line[i + 1] - line[i]).norm();
  return len;
}

std::vector<Vector2d> OffsetPolyline(std::span<const Vector2d> line, double offset) {
  std::vector<Vector2d> out;
  const size_t n = line.size();
  if (n < 2) return out;
  auto left_normal = [&](size_t i) -> Vector2d {  // of segment i -> i+1
    const Vector2d d = line[i + 1] - line[i];
    const double len = d.norm();
    return len > 1e-12 ? Vector2d(-d.y() / len, d.x() / len) : Vector2d::Zero();
  };
  out.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const Vector2d n0 = left_normal(i == 0 ? 0 : i - 1);
    const Vector2d n1 = left_normal(i + 1 < n ? i : n - 2);
    Vector2d m = n0 + n1;
    const double mlen = m.norm();
    if (mlen < 1e-9) {
      out.push_back(line[i] + offset * n1);
      continue;
    }
    m /= mlen;
    const double c = std::max(m.dot(n1), 0.5);  // mitre limited to 2× the offset
    out.push_back(line[i] + (offset / c) * m);
  }
  return out;
}

std::vector<Vector2d> Resample(std::span<const Vector2d> line, double max_spacing) {
  std::vector<Vector2d> out;
  if (line.empty()) return out;
  const double total = Length(line);
  const int segments = std::max(1, static_cast<int>(std::ceil(total / max_spacing)));
  const double ds = total / segments;
  out.reserve(segments + 1);
  out.push_back(line.front());
  size_t i = 0;
  double base = 0.0;  // arc length at line[i]
  for (int k = 1; k < segments; ++k) {
    const double s = k * ds;
    while (i + 2 < line.size() && base + (line[i + 1] - line[i]).norm() < s) {
      base += (line[i + 1] - line[i]).norm();
      ++i;
    }
    const double seg = (line[i + 1] - line[i]).norm();
    const double f = seg > 0.0 ? std::clamp((s - base) / seg, 0.0, 1.0) : 0.0;
    out.push_back(line[i] + f * (line[i + 1] - line[i]));
  }
  if (line.size() > 1) out.push_back(line.back());
  return out;
}

void Grid::Insert(const Vector2d& lo, const Vector2d& hi, uint32_t item) {
  if (!lo.allFinite() || !hi.allFinite()) return;
  const int64_t x0 = static_cast<int64_t>(std::floor(lo.x() / cell_));
  const int64_t x1 = static_cast<int64_t>(std::floor(hi.x() / cell_));
  const int64_t y0 = static_cast<int64_t>(std::floor(lo.y() / cell_));
  const int64_t y1 = static_cast<int64_t>(std::floor(hi.y() / cell_));
  for (int64_t ix = x0; ix <= x1; ++ix) {
    for (int64_t iy = y0; iy <= y1; ++iy) cells_[Key(ix, iy)].push_back(item);
  }
}

void Grid::Query(const Vector2d& p, std::vector<uint32_t>& out) const {
  out.clear();
  if (!p.allFinite()) return;
  const auto it = cells_.find(Key(static_cast<int64_t>(std::floor(p.x() / cell_)),
                                  static_cast<int64_t>(std::floor(p.y() / cell_))));
  if (it == cells_.end()) return;
  out = it->second;
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

}  // namespace navgraph::sim::crowd_internal
