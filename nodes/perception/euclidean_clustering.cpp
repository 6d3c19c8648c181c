#include "perception/euclidean_clustering.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "navgraph/base/violation.hpp"

namespace navgraph::perception {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
constexpr float kInf = std::numeric_limits<float>::infinity();

// The cell edge is tolerance / sqrt(3) shrunk by this factor, so that two points of one
// cell are linked whatever the rounding: their true distance is below the cell diagonal
// 3 * edge^2 = tolerance^2 * (1 - 2e-5), and the float squared distance errs by a relative
// ≈4e-7 at most (five roundings), the cell index by a relative 2^-52 of at most 2^24 cells.
constexpr double kCellShrink = 1.0 - 1e-5;
// Cells per axis above which the grid hands over to the sweep: it keeps the cell indices
// exact (see kCellShrink) and the three of them within a 64-bit key.
constexpr int kMaxAxisBits = 24;
// Radix sort digits are at most this wide: 2^13 counters (32 KiB) stay in L1, and a
// KITTI scan's keys (≈26 bits at 0.5 m) sort in two passes.
constexpr int kMaxDigitBits = 13;

bool IsFinite(const msgs::Point& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

// The squared distance exactly as FLANN's L2_Simple computes it for PCL's k-d tree: float
// differences, squares summed x, y, z in that order. Any pair closer than the tolerance by
// this measure is linked by PCL, and only those.
inline float DistanceSq(const float* a, const float* b) {
  const float dx = a[0] - b[0];
  const float dy = a[1] - b[1];
  const float dz = a[2] - b[2];
  return dx * dx + dy * dy + dz * dz;
}

// A lower bound of DistanceSq(p, q) over every q in the box [lo, hi], with the same
// operations: rounding is monotonic, so fl(q - p) >= fl(lo - p) when q >= lo, and the
// bound holds exactly, not only up to rounding. Written with max rather than branches (the
// outcomes are unpredictable); when p is inside the box on an axis both differences are
// <= 0 and the gap is 0.
inline float GapSq(const float* p, const float* lo, const float* hi) {
  float sum = 0.f;
  for (int a = 0; a < 3; ++a) {
    const float gap = std::max(std::max(lo[a] - p[a], p[a] - hi[a]), 0.f);
    sum += gap * gap;
  }
  return sum;
}

// The same bound between two boxes: over every p in [alo, ahi] and q in [blo, bhi], over
// the first `axes` axes (x y z in that order, as in DistanceSq; dropping z lowers the bound
// further, since adding dz^2 >= 0 cannot lower a sum).
template <int axes = 3>
inline float BoxGapSq(const float* alo, const float* ahi, const float* blo, const float* bhi) {
  float sum = 0.f;
  for (int a = 0; a < axes; ++a) {
    const float gap = std::max(std::max(blo[a] - ahi[a], alo[a] - bhi[a]), 0.f);
    sum += gap * gap;
  }
  return sum;
}

}  // namespace

std::string Validate(const ClusteringConfig& config) {
  std::ostringstream out;
  // The negated comparison also rejects NaN.
  if (!(config.tolerance > 0.f)) {
    base::AddViolation(out, "tolerance", config.tolerance, "tolerance > 0");
  } else if (!(config.tolerance <= kMaxClusteringTolerance)) {
    base::AddViolation(out, "tolerance", config.tolerance,
                       "tolerance <= 1e6 (kMaxClusteringTolerance)");
  }
  if (config.min_points > config.max_points) {
    std::ostringstream both;
    both << config.min_points << ", max_points = " << config.max_points;
    base::AddViolation(out, "min_points", both.str(), "min_points <= max_points");
  }
  return out.str();
}

EuclideanClusterer::EuclideanClusterer(const ClusteringConfig& config) : config_(config) {
  if (const std::string error = Validate(config_); !error.empty()) {
    throw std::invalid_argument("ClusteringConfig: " + error);
  }
  // PCL passes the float tolerance to radiusSearch(double radius), which hands FLANN
  // static_cast<float>(radius * radius).
  const double tolerance = config_.tolerance;
  tolerance_sq_ = static_cast<float>(tolerance * tolerance);
}

Clusters EuclideanClusterer::Cluster(std::span<const msgs::Point> points) {
  Clusters out;
  Cluster(points, &out);
  return out;
}

void EuclideanClusterer::Cluster(std::span<const msgs::Point> points, Clusters* out) {
  if (points.size() >= kNone) {
    throw std::length_error("EuclideanClusterer::Cluster: more than 2^32 - 2 points");
  }
  finite_.clear();
  for (uint32_t i = 0; i < points.size(); ++i) {
    if (IsFinite(points[i])) finite_.push_back(i);
  }
  if (finite_.empty()) {
    out->clear();
    return;
  }
  if (!LinkByGrid(points)) LinkBySweep(points);
  Write(points.size(), out);
}

bool EuclideanClusterer::LinkByGrid(std::span<const msgs::Point> points) {
  float lo[3] = {kInf, kInf, kInf};
  float hi[3] = {-kInf, -kInf, -kInf};
  for (const uint32_t i : finite_) {
    const float* p = &points[i].x;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }

  // Cell indices start at 2 and end 2 below a power of two, so that the column keys of the
  // neighbours (x ± 2, y ± 2) never carry into another column.
  const double inv_edge = std::sqrt(3.0) / (static_cast<double>(config_.tolerance) * kCellShrink);
  int bits[3];
  for (int a = 0; a < 3; ++a) {
    const double extent = (static_cast<double>(hi[a]) - static_cast<double>(lo[a])) * inv_edge;
    if (!(extent < static_cast<double>(uint64_t{1} << kMaxAxisBits))) return false;
    bits[a] = std::bit_width(static_cast<uint64_t>(extent) + 4);
  }
  const int total_bits = bits[0] + bits[1] + bits[2];
  if (total_bits > 64) return false;
  const int shift_y = bits[2];
  const int shift_x = bits[1] + bits[2];

  // Sec. 4.1's clustering, step 1: the cell of every point.
  const std::size_t m = finite_.size();
  keys_.resize(m);
  order_.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    const float* p = &points[finite_[k]].x;
    uint64_t index[3];
    for (int a = 0; a < 3; ++a) {
      const double t = (static_cast<double>(p[a]) - static_cast<double>(lo[a])) * inv_edge;
      index[a] = static_cast<uint64_t>(t) + 2;  // t >= 0, so truncation is floor
    }
    keys_[k] = (index[0] << shift_x) | (index[1] << shift_y) | index[2];
    order_[k] = finite_[k];
  }

  // Step 2: least-significant-digit radix sort by key. Stable, so the points of one cell
  // keep ascending indices.
  keys_tmp_.resize(m);
  order_tmp_.resize(m);
  const int passes = (total_bits + kMaxDigitBits - 1) / kMaxDigitBits;
  const int digit_bits = (total_bits + passes - 1) / passes;
  const uint64_t mask = (uint64_t{1} << digit_bits) - 1;
  histogram_.resize(std::size_t{1} << digit_bits);
  for (int pass = 0; pass < passes; ++pass) {
    const int shift = pass * digit_bits;
    std::fill(histogram_.begin(), histogram_.end(), 0u);
    for (std::size_t k = 0; k < m; ++k) ++histogram_[(keys_[k] >> shift) & mask];
    if (histogram_[(keys_[0] >> shift) & mask] == m) continue;  // one digit value: no-op pass
    uint32_t sum = 0;
    for (uint32_t& count : histogram_) sum += std::exchange(count, sum);
    for (std::size_t k = 0; k < m; ++k) {
      const uint32_t slot = histogram_[(keys_[k] >> shift) & mask]++;
      keys_tmp_[slot] = keys_[k];
      order_tmp_[slot] = order_[k];
    }
    keys_.swap(keys_tmp_);
    order_.swap(order_tmp_);
  }

  // Step 3: runs of one key are the cells, runs of one x and y the columns; the points are
  // packed in cell order for the pair tests.
  sorted_.resize(3 * m);
  cells_.clear();
  columns_.clear();
  const uint64_t z_mask = (uint64_t{1} << shift_y) - 1;
  for (std::size_t k = 0; k < m;) {
    const uint64_t key = keys_[k];
    const auto begin = static_cast<uint32_t>(k);
    float min_x = kInf, min_y = kInf, min_z = kInf;
    float max_x = -kInf, max_y = -kInf, max_z = -kInf;
    for (; k < m && keys_[k] == key; ++k) {
      const msgs::Point& p = points[order_[k]];
      float* q = &sorted_[3 * k];
      q[0] = p.x;
      q[1] = p.y;
      q[2] = p.z;
      min_x = std::min(min_x, p.x);
      min_y = std::min(min_y, p.y);
      min_z = std::min(min_z, p.z);
      max_x = std::max(max_x, p.x);
      max_y = std::max(max_y, p.y);
      max_z = std::max(max_z, p.z);
    }
    const Cell cell{begin,
                    static_cast<uint32_t>(k),
                    static_cast<uint32_t>(key & z_mask),
                    {min_x, min_y, min_z},
                    {max_x, max_y, max_z}};
    const uint64_t column_key = key >> shift_y;
    if (columns_.empty() || columns_.back().key != column_key) {
      const auto c = static_cast<uint32_t>(cells_.size());
      columns_.push_back(Column{column_key, c, c, {kInf, kInf}, {-kInf, -kInf}});
    }
    cells_.push_back(cell);
    Column& column = columns_.back();
    ++column.end;
    for (int a = 0; a < 2; ++a) {
      column.min[a] = std::min(column.min[a], cell.min[a]);
      column.max[a] = std::max(column.max[a], cell.max[a]);
    }
  }
  parent_.resize(cells_.size());
  for (uint32_t c = 0; c < parent_.size(); ++c) parent_[c] = c;

  // Step 4: link neighbouring cells. A cell reaches cells up to 2 indices away per axis
  // (3 cells span 3 * tolerance / sqrt(3) > tolerance); each unordered pair is visited once,
  // from the column that comes first: the own column upwards, then the columns ahead,
  // (x, y + 1..2) and (x + 1..2, y - 2..2). Columns are sorted by key = x << bits | y, so
  // those ahead are the next ones in the array, and for each x + dx one contiguous run of
  // keys, found by a cursor that only moves forward.
  // The columns alone first: a column whose cells all end up in one component (a wall's,
  // a pole's) then needs no cell-by-cell visit toward a neighbour column of the same
  // component, one Find per column pair instead.
  const auto num_columns = static_cast<uint32_t>(columns_.size());
  unified_.resize(num_columns);
  for (uint32_t a = 0; a < num_columns; ++a) {
    const Column& column = columns_[a];
    LinkColumns(column, column, true, false);
    const uint32_t root = Find(column.begin);
    bool unified = true;
    for (uint32_t c = column.begin + 1; unified && c < column.end; ++c) unified = Find(c) == root;
    unified_[a] = unified ? 1 : 0;
  }
  auto visit = [&](uint32_t a, uint32_t b) {
    const Column& column = columns_[a];
    const Column& other = columns_[b];
    const bool unified = unified_[a] != 0 && unified_[b] != 0;
    if (unified && Find(column.begin) == Find(other.begin)) return;
    if (BoxGapSq<2>(column.min, column.max, other.min, other.max) < tolerance_sq_) {
      LinkColumns(column, other, false, unified);
    }
  };
  uint32_t cursors[3] = {};  // per dx = 1, 2: first column at or after (x + dx, y - 2)
  for (uint32_t a = 0; a < num_columns; ++a) {
    const uint64_t key = columns_[a].key;
    for (uint32_t b = a + 1; b < num_columns && columns_[b].key <= key + 2; ++b) visit(a, b);
    for (uint64_t dx = 1; dx <= 2; ++dx) {
      const uint64_t centre = key + (dx << bits[1]);
      uint32_t& b = cursors[dx];
      while (b < num_columns && columns_[b].key < centre - 2) ++b;
      for (uint32_t c = b; c < num_columns && columns_[c].key <= centre + 2; ++c) visit(a, c);
    }
  }
  return true;
}

void EuclideanClusterer::LinkColumns(const Column& a, const Column& b, bool same, bool unified) {
  uint32_t low = b.begin;
  for (uint32_t ca = a.begin; ca < a.end; ++ca) {
    const Cell& cell = cells_[ca];
    const uint32_t z = cell.z;
    if (same) {
      low = ca + 1;
    } else {
      while (low < b.end && cells_[low].z + 2 < z) ++low;
    }
    // The root of ca, kept current: only the unions below change it.
    uint32_t root = kNone;
    for (uint32_t cb = low; cb < b.end && cells_[cb].z <= z + 2; ++cb) {
      if (root == kNone) root = Find(ca);
      const uint32_t other = Find(cb);
      if (other == root) continue;
      const Cell& candidate = cells_[cb];
      if (!(BoxGapSq(cell.min, cell.max, candidate.min, candidate.max) < tolerance_sq_)) continue;
      if (!CellsLinked(cell, candidate)) continue;
      // The smaller index becomes the root: Write relies on parent_[c] <= c.
      parent_[std::max(root, other)] = std::min(root, other);
      if (unified) return;  // both columns were one component each: now they are one
      root = std::min(root, other);
    }
  }
}

bool EuclideanClusterer::CellsLinked(const Cell& a, const Cell& b) const {
  for (uint32_t i = a.begin; i < a.end; ++i) {
    const float* p = &sorted_[3 * i];
    if (!(GapSq(p, b.min, b.max) < tolerance_sq_)) continue;
    for (uint32_t j = b.begin; j < b.end; ++j) {
      if (DistanceSq(p, &sorted_[3 * j]) < tolerance_sq_) return true;
    }
  }
  return false;
}

void EuclideanClusterer::LinkBySweep(std::span<const msgs::Point> points) {
  // Every point is a cell of its own; points sorted by x, each compared with the ones after
  // it while their x difference alone keeps them within reach.
  const std::size_t m = finite_.size();
  order_.assign(finite_.begin(), finite_.end());
  std::sort(order_.begin(), order_.end(), [&](uint32_t i, uint32_t j) {
    return points[i].x < points[j].x || (points[i].x == points[j].x && i < j);
  });
  sorted_.resize(3 * m);
  cells_.resize(m);
  parent_.resize(m);
  for (uint32_t k = 0; k < m; ++k) {
    const msgs::Point& p = points[order_[k]];
    sorted_[3 * k] = p.x;
    sorted_[3 * k + 1] = p.y;
    sorted_[3 * k + 2] = p.z;
    cells_[k] = Cell{k, k + 1, 0, {p.x, p.y, p.z}, {p.x, p.y, p.z}};
    parent_[k] = k;
  }
  for (uint32_t k = 0; k < m; ++k) {
    const float* p = &sorted_[3 * k];
    for (uint32_t j = k + 1; j < m; ++j) {
      const float* q = &sorted_[3 * j];
      const float dx = q[0] - p[0];  // non-decreasing in j (rounding is monotonic)
      if (!(dx * dx < tolerance_sq_)) break;
      if (DistanceSq(p, q) < tolerance_sq_) {
        const uint32_t rk = Find(k);
        const uint32_t rj = Find(j);
        if (rk != rj) parent_[std::max(rk, rj)] = std::min(rk, rj);
      }
    }
  }
}

uint32_t EuclideanClusterer::Find(uint32_t cell) {
  // Path halving.
  while (parent_[cell] != cell) {
    parent_[cell] = parent_[parent_[cell]];
    cell = parent_[cell];
  }
  return cell;
}

void EuclideanClusterer::Write(std::size_t num_points, Clusters* out) {
  // Components, numbered in cell order: every non-root points at a smaller cell, whose
  // label is therefore already known.
  const auto num_cells = static_cast<uint32_t>(cells_.size());
  label_.resize(num_cells);
  sizes_.clear();
  first_.clear();
  for (uint32_t c = 0; c < num_cells; ++c) {
    const uint32_t root = Find(c);
    uint32_t component;
    if (root == c) {
      component = static_cast<uint32_t>(sizes_.size());
      sizes_.push_back(0);
      first_.push_back(kNone);
    } else {
      component = label_[root];
    }
    label_[c] = component;
    const Cell& cell = cells_[c];
    sizes_[component] += cell.end - cell.begin;
    first_[component] = std::min(first_[component], order_[cell.begin]);
  }

  // Size limits and output order: size descending, then smallest point index.
  const auto num_components = static_cast<uint32_t>(sizes_.size());
  sort_keys_.clear();
  for (uint32_t k = 0; k < num_components; ++k) {
    if (sizes_[k] < config_.min_points || sizes_[k] > config_.max_points) continue;
    sort_keys_.push_back(static_cast<uint64_t>(~sizes_[k]) << 32 | first_[k]);
  }
  std::sort(sort_keys_.begin(), sort_keys_.end());
  rank_.assign(num_components, kNone);
  out->offsets.resize(sort_keys_.size() + 1);
  out->offsets[0] = 0;
  cursor_.resize(sort_keys_.size());
  // A component is identified by its smallest point index; map it back through first_.
  point_cluster_.assign(num_points, kNone);
  for (uint32_t k = 0; k < num_components; ++k) {
    if (sizes_[k] >= config_.min_points && sizes_[k] <= config_.max_points) {
      point_cluster_[first_[k]] = k;  // temporarily: first point -> component
    }
  }
  for (uint32_t r = 0; r < sort_keys_.size(); ++r) {
    const auto first = static_cast<uint32_t>(sort_keys_[r]);
    const uint32_t k = point_cluster_[first];
    rank_[k] = r;
    cursor_[r] = out->offsets[r];
    out->offsets[r + 1] = out->offsets[r] + sizes_[k];
  }

  // Scatter: every point takes its cluster; a pass in index order fills each cluster's
  // slots with ascending indices.
  std::fill(point_cluster_.begin(), point_cluster_.end(), kNone);
  for (uint32_t c = 0; c < num_cells; ++c) {
    const uint32_t r = rank_[label_[c]];
    if (r == kNone) continue;
    for (uint32_t k = cells_[c].begin; k < cells_[c].end; ++k) point_cluster_[order_[k]] = r;
  }
  out->indices.resize(out->offsets.back());
  for (const uint32_t i : finite_) {
    const uint32_t r = point_cluster_[i];
    if (r != kNone) out->indices[cursor_[r]++] = i;
  }
}

Clusters ClusterEuclidean(std::span<const msgs::Point> points, const ClusteringConfig& config) {
  return EuclideanClusterer(config).Cluster(points);
}

}  // namespace navgraph::perception
