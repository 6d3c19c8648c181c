#include "perception/human_features.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/violation.hpp"

namespace navgraph::perception {
namespace {

constexpr bool GroupsTileTheVector() {
  int offset = 0;
  for (const FeatureGroup& group : kHumanFeatureGroups) {
    if (group.offset != offset || group.dims <= 0) return false;
    offset += group.dims;
  }
  return offset == kHumanFeatureDims;
}
static_assert(GroupsTileTheVector(), "kHumanFeatureGroups must tile [0, kHumanFeatureDims)");
static_assert(kHumanFeatureGroups[6].dims == 3 * kHumanFeatureBlocks);
static_assert(kHumanFeatureGroups[7].dims == kHumanFeatureGridBins);
static_assert(kHumanFeatureGroups[8].dims == kHumanFeatureGridBins);
static_assert(kHumanFeatureGridBins == 143);

constexpr int kMainBins = kMainGridRows * kMainGridColumns;
constexpr int kSecondaryBins = kSecondaryGridRows * kSecondaryGridColumns;

// Neighbours closer than this [m^2] are the same return twice (dual returns, duplicated
// points) and give no direction.
constexpr double kMinNeighbourDistance2 = 1e-8;
// Two tangents closer to parallel than asin(0.1) ≈ 5.7° do not define a normal.
constexpr double kMinTangentSine = 0.1;
// A variance [m^2] below this is no spread (a point, or points on one line).
constexpr double kMinVariance = 1e-12;

// Rounds to float, saturating at ±FLT_MAX so that an extreme (finite) cluster never turns a
// feature into ±inf.
float Saturate(double value) {
  constexpr double kMax = std::numeric_limits<float>::max();
  return static_cast<float>(std::clamp(value, -kMax, kMax));
}

// Sums of a 2D point set for its mean and (population) covariance.
struct Moments2 {
  double n = 0, su = 0, sv = 0, suu = 0, suv = 0, svv = 0;

  void Add(double u, double v) {
    n += 1;
    su += u;
    sv += v;
    suu += u * u;
    suv += u * v;
    svv += v * v;
  }
  // Covariance (uu, uv, vv); zero for fewer than two points.
  std::array<double, 3> Covariance() const {
    if (n < 2) return {0, 0, 0};
    const double mu = su / n;
    const double mv = sv / n;
    return {std::max(0.0, suu / n - mu * mu), suv / n - mu * mv, std::max(0.0, svv / n - mv * mv)};
  }
};

// Direction of the major axis and the two eigenvalues (major first) of the symmetric 2x2
// matrix [[uu, uv], [uv, vv]], in closed form. For an isotropic matrix the axis is (1, 0).
struct Axis2 {
  double cos_t, sin_t, major, minor;
};
Axis2 PrincipalAxis(double uu, double uv, double vv) {
  const double t = 0.5 * std::atan2(2.0 * uv, uu - vv);
  const double mean = 0.5 * (uu + vv);
  const double radius = std::hypot(0.5 * (uu - vv), uv);
  return {std::cos(t), std::sin(t), mean + radius, std::max(0.0, mean - radius)};
}

// Cells of a 1D grid of `bins` cells over [lo, lo + extent).
struct Grid1 {
  double lo, scale;  // scale = bins / extent
  int bins;
  Grid1(double lo_, double extent, int bins_) : lo(lo_), scale(bins_ / extent), bins(bins_) {}
  // The cell of x, or -1 outside the grid.
  int operator()(double x) const {
    const double cell = (x - lo) * scale;
    if (!(cell >= 0.0 && cell < bins)) return -1;
    return std::min(bins - 1, static_cast<int>(cell));
  }
};

}  // namespace

std::string_view HumanFeatureLayout() {
  return "navgraph.human_features.v1:f1=1,f2=1,f3=3,f4=6,f5=6,f6=9,f7=30,f8=143,f9=143";
}

std::string Validate(const HumanFeatureConfig& config) {
  std::ostringstream out;
  // The negated comparisons also reject NaN.
  const auto positive_finite = [&](const char* field, float value, const char* positive,
                                   const char* finite) {
    if (!(value > 0.f)) {
      base::AddViolation(out, field, value, positive);
    } else if (std::isinf(value)) {
      base::AddViolation(out, field, value, finite);
    }
  };
  positive_finite("main_grid_width", config.main_grid_width, "main_grid_width > 0",
                  "main_grid_width is finite");
  positive_finite("main_grid_height", config.main_grid_height, "main_grid_height > 0",
                  "main_grid_height is finite");
  positive_finite("secondary_grid_width", config.secondary_grid_width, "secondary_grid_width > 0",
                  "secondary_grid_width is finite");
  positive_finite("secondary_grid_height", config.secondary_grid_height,
                  "secondary_grid_height > 0", "secondary_grid_height is finite");
  if (!(config.block_height >= 0.f)) {
    base::AddViolation(out, "block_height", config.block_height, "block_height >= 0");
  } else if (std::isinf(config.block_height)) {
    base::AddViolation(out, "block_height", config.block_height, "block_height is finite");
  }
  if (!(config.normal_max_neighbour_distance > 0.f)) {
    base::AddViolation(out, "normal_max_neighbour_distance", config.normal_max_neighbour_distance,
                       "normal_max_neighbour_distance > 0");
  }
  return out.str();
}

std::string HumanFeatureConfigKey(const HumanFeatureConfig& config) {
  const std::pair<const char*, float> fields[] = {
      {"main_grid_width", config.main_grid_width},
      {"main_grid_height", config.main_grid_height},
      {"secondary_grid_width", config.secondary_grid_width},
      {"secondary_grid_height", config.secondary_grid_height},
      {"block_height", config.block_height},
      {"normal_max_neighbour_distance", config.normal_max_neighbour_distance},
  };
  std::string key;
  for (const auto& [name, value] : fields) {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "%s%s=%.9g", key.empty() ? "" : ",", name,
                  static_cast<double>(value));
    key += buffer;
  }
  return key;
}

HumanFeatureExtractor::HumanFeatureExtractor(const HumanFeatureConfig& config) : config_(config) {
  if (const std::string error = Validate(config_); !error.empty()) {
    throw std::invalid_argument("HumanFeatureConfig: " + error);
  }
}

void HumanFeatureExtractor::Compute(std::span<const msgs::Point> points,
                                    std::span<const uint32_t> cluster, std::span<float> out) {
  if (out.size() != static_cast<std::size_t>(kHumanFeatureDims)) {
    throw std::invalid_argument("HumanFeatureExtractor::Compute: out.size() = " +
                                std::to_string(out.size()) + ", must be kHumanFeatureDims = 342");
  }

  // The finite points, and their centroid and height range in the sensor frame.
  local_.clear();
  double sx = 0, sy = 0, sz = 0;
  double z_min = std::numeric_limits<double>::infinity();
  double z_max = -z_min;
  for (std::size_t k = 0; k < cluster.size(); ++k) {
    const uint32_t i = cluster[k];
    if (i >= points.size()) {
      throw std::invalid_argument("HumanFeatureExtractor::Compute: cluster[" + std::to_string(k) +
                                  "] = " + std::to_string(i) +
                                  " is not below points.size() = " + std::to_string(points.size()));
    }
    const msgs::Point& p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    local_.push_back({p.x, p.y, p.z, 0.0, p.ring, -1, -1});
    sx += p.x;
    sy += p.y;
    sz += p.z;
    z_min = std::min<double>(z_min, p.z);
    z_max = std::max<double>(z_max, p.z);
  }
  if (local_.empty()) {
    throw std::invalid_argument(
        "HumanFeatureExtractor::Compute: the cluster has no point with finite coordinates "
        "(cluster.size() = " +
        std::to_string(cluster.size()) + ")");
  }
  const std::size_t n = local_.size();
  const double inv_n = 1.0 / static_cast<double>(n);
  const double cx = sx * inv_n, cy = sy * inv_n, cz = sz * inv_n;

  // Main axis u: the principal axis of the x–y spread (Navarro-Serment et al. take the PCA
  // axes of the cluster; with a person upright, the largest is vertical and the next is u).
  double sxx = 0, sxy = 0, syy = 0;
  for (const LocalPoint& p : local_) {
    const double dx = p.a - cx, dy = p.b - cy;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  const Axis2 axis = PrincipalAxis(sxx, sxy, syy);

  // To the cluster frame: a along u, b along v = z x u, both from the centroid; h above the
  // lowest point. Then each axis is turned so that the points' third moment along it is
  // >= 0, a sign that turns with the cluster (a skewless axis is symmetric, so either sign
  // gives the same histograms up to sampling).
  double saaa = 0, sbbb = 0;
  // Extents along u and v (f3), which a sign flip does not change.
  double a_min = std::numeric_limits<double>::infinity(), a_max = -a_min;
  double b_min = a_min, b_max = -a_min;
  bool one_ring = true;
  for (LocalPoint& p : local_) {
    const double dx = p.a - cx, dy = p.b - cy;
    p.a = axis.cos_t * dx + axis.sin_t * dy;
    p.b = -axis.sin_t * dx + axis.cos_t * dy;
    p.h = p.h - z_min;
    saaa += p.a * p.a * p.a;
    sbbb += p.b * p.b * p.b;
    a_min = std::min(a_min, p.a);
    a_max = std::max(a_max, p.a);
    b_min = std::min(b_min, p.b);
    b_max = std::max(b_max, p.b);
    one_ring = one_ring && p.ring == local_[0].ring;
  }
  const bool flip_a = saaa < 0, flip_b = sbbb < 0;
  // The neighbour search sweeps each ring sorted by a key coordinate: a, along which a scan
  // ring spreads; h for a cloud without ring numbers (one run) that is taller than long (a
  // pole), where sorting by a would make the sweep quadratic.
  const double height = z_max - z_min;
  const bool key_is_h = one_ring && height > a_max - a_min;
  for (LocalPoint& p : local_) {
    if (flip_a) p.a = -p.a;
    if (flip_b) p.b = -p.b;
    p.key = key_is_h ? p.h : p.a;
  }

  // A canonical order: everything below sums in it, so the input order cannot matter, and
  // the ring runs sorted by the key are what the neighbour search needs.
  std::sort(local_.begin(), local_.end(), [](const LocalPoint& p, const LocalPoint& q) {
    if (p.ring != q.ring) return p.ring < q.ring;
    if (p.key != q.key) return p.key < q.key;
    if (p.a != q.a) return p.a < q.a;
    if (p.b != q.b) return p.b < q.b;
    return p.h < q.h;
  });

  std::fill(out.begin(), out.end(), 0.f);
  float* const f = out.data();

  // f1: distance from the sensor to the centroid; f2: number of points.
  f[0] = Saturate(std::sqrt(cx * cx + cy * cy + cz * cz));
  f[1] = static_cast<float>(n);

  // f3: size of the box aligned with (u, v, z).
  double ma = 0, mb = 0, mh = 0;
  for (const LocalPoint& p : local_) {
    ma += p.a;
    mb += p.b;
    mh += p.h;
  }
  ma *= inv_n;
  mb *= inv_n;
  mh *= inv_n;
  f[2] = Saturate(a_max - a_min);
  f[3] = Saturate(b_max - b_min);
  f[4] = Saturate(z_max - z_min);

  // f4: 3D covariance of (a, b, h), population (1/n), upper triangle row by row. ab is zero
  // up to rounding: u and v are the x–y principal axes.
  double c[6] = {0, 0, 0, 0, 0, 0};  // aa ab ah bb bh hh
  for (const LocalPoint& p : local_) {
    const double da = p.a - ma, db = p.b - mb, dh = p.h - mh;
    c[0] += da * da;
    c[1] += da * db;
    c[2] += da * dh;
    c[3] += db * db;
    c[4] += db * dh;
    c[5] += dh * dh;
  }
  for (double& v : c) v *= inv_n;
  for (int k = 0; k < 6; ++k) f[5 + k] = Saturate(c[k]);

  // f5: moment of inertia tensor about the centroid, I = sum(|q|^2 1 - q q^T) = n (tr(C) 1 - C),
  // divided by its trace 2 n tr(C). Divided by n alone it would be a linear function of f4;
  // by its trace it is the dimensionless shape of the mass distribution (diagonal in [0, 1/2],
  // summing to 1). Zero for a cluster without spread.
  const double trace = c[0] + c[3] + c[5];
  if (trace > kMinVariance) {
    const double s = 1.0 / (2.0 * trace);
    f[11] = Saturate((trace - c[0]) * s);
    f[12] = Saturate(-c[1] * s);
    f[13] = Saturate(-c[2] * s);
    f[14] = Saturate((trace - c[3]) * s);
    f[15] = Saturate(-c[4] * s);
    f[16] = Saturate((trace - c[5]) * s);
  }

  // f6: Navarro-Serment et al.'s three zones of the main plane (a, h): the upper half (at or
  // above the centroid's height) and the lower half split at the centroid into a < 0 and
  // a >= 0 (the legs); the 2D covariance (aa, ah, hh) of each.
  std::array<Moments2, 3> zones{};
  for (const LocalPoint& p : local_) {
    const int zone = p.h >= mh ? 0 : (p.a < 0 ? 1 : 2);
    zones[zone].Add(p.a, p.h);
  }
  for (int z = 0; z < 3; ++z) {
    const std::array<double, 3> cov = zones[z].Covariance();
    for (int k = 0; k < 3; ++k) f[17 + 3 * z + k] = Saturate(cov[k]);
  }

  // f7: Kidono et al.'s slice feature, per height block: the extents along the block's own
  // horizontal principal axes (width along the major, length along the minor) and the
  // curvature minor / (major + minor) of its x–y spread (0 for a flat wall's slice, up to 1/2
  // for a round one). Horizontal rather than 3D: a block is often a single scan ring, whose
  // 3D spread is flat whatever the shape.
  block_.resize(n);
  const double block_scale = config_.block_height > 0.f ? 1.0 / config_.block_height
                             : height > 0               ? kHumanFeatureBlocks / height
                                                        : 0.0;
  std::array<Moments2, kHumanFeatureBlocks> blocks{};
  for (std::size_t i = 0; i < n; ++i) {
    const LocalPoint& p = local_[i];
    const double slot = p.h * block_scale;
    const int k = slot < kHumanFeatureBlocks ? static_cast<int>(slot) : kHumanFeatureBlocks - 1;
    block_[i] = static_cast<uint8_t>(k);
    blocks[k].Add(p.a, p.b);
  }
  std::array<Axis2, kHumanFeatureBlocks> block_axis{};
  std::array<std::array<double, 4>, kHumanFeatureBlocks> block_box{};  // min/max along, across
  for (int k = 0; k < kHumanFeatureBlocks; ++k) {
    const std::array<double, 3> cov = blocks[k].Covariance();
    block_axis[k] = PrincipalAxis(cov[0], cov[1], cov[2]);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    block_box[k] = {kInf, -kInf, kInf, -kInf};
  }
  for (std::size_t i = 0; i < n; ++i) {
    const LocalPoint& p = local_[i];
    const Axis2& ax = block_axis[block_[i]];
    const double along = ax.cos_t * p.a + ax.sin_t * p.b;
    const double across = -ax.sin_t * p.a + ax.cos_t * p.b;
    std::array<double, 4>& box = block_box[block_[i]];
    box[0] = std::min(box[0], along);
    box[1] = std::max(box[1], along);
    box[2] = std::min(box[2], across);
    box[3] = std::max(box[3], across);
  }
  for (int k = 0; k < kHumanFeatureBlocks; ++k) {
    if (blocks[k].n == 0) continue;
    const Axis2& ax = block_axis[k];
    const std::array<double, 4>& box = block_box[k];
    const double spread = ax.major + ax.minor;
    f[26 + 3 * k] = Saturate(box[1] - box[0]);
    f[27 + 3 * k] = Saturate(box[3] - box[2]);
    f[28 + 3 * k] = spread > kMinVariance ? Saturate(ax.minor / spread) : 0.f;
  }

  // f8: Navarro-Serment et al.'s 2D histograms of point counts over the main plane (14 rows
  // of h by 7 columns of a) and the secondary plane (9 rows of h by 5 columns of b), rows
  // from the lowest point up, columns from -width/2 to +width/2, row-major. Each bin holds
  // its share of all n points, so a cluster that overflows the grids sums to less than 1.
  const Grid1 main_cols(-0.5 * config_.main_grid_width, config_.main_grid_width, kMainGridColumns);
  const Grid1 main_rows(0.0, config_.main_grid_height, kMainGridRows);
  const Grid1 sec_cols(-0.5 * config_.secondary_grid_width, config_.secondary_grid_width,
                       kSecondaryGridColumns);
  const Grid1 sec_rows(0.0, config_.secondary_grid_height, kSecondaryGridRows);
  std::array<int, kHumanFeatureGridBins> count{};
  for (LocalPoint& p : local_) {
    const int main_col = main_cols(p.a);
    const int main_row = main_rows(p.h);
    const int sec_col = sec_cols(p.b);
    const int sec_row = sec_rows(p.h);
    p.main_bin = main_col >= 0 && main_row >= 0 ? main_row * kMainGridColumns + main_col : -1;
    p.secondary_bin = sec_col >= 0 && sec_row >= 0 ? sec_row * kSecondaryGridColumns + sec_col : -1;
    if (p.main_bin >= 0) ++count[p.main_bin];
    if (p.secondary_bin >= 0) ++count[kMainBins + p.secondary_bin];
  }
  for (int k = 0; k < kHumanFeatureGridBins; ++k) {
    f[56 + k] = static_cast<float>(count[k] * inv_n);
  }

  // f9: per bin of the same grids, the mean over its points of the normal-orientation change
  // (the sine of the angle between a point's normal and its neighbours', averaged over the
  // neighbours); 0 for a bin without a point that has a normal.
  FindNeighbours();
  EstimateNormals();
  std::array<double, kHumanFeatureGridBins> sum{};
  count.fill(0);
  for (std::size_t i = 0; i < n; ++i) {
    if (gradient_[i] < 0) continue;
    const LocalPoint& p = local_[i];
    if (p.main_bin >= 0) {
      sum[p.main_bin] += gradient_[i];
      ++count[p.main_bin];
    }
    if (p.secondary_bin >= 0) {
      sum[kMainBins + p.secondary_bin] += gradient_[i];
      ++count[kMainBins + p.secondary_bin];
    }
  }
  for (int k = 0; k < kHumanFeatureGridBins; ++k) {
    if (count[k] > 0) f[199 + k] = Saturate(sum[k] / count[k]);
  }
}

// For each point, its two nearest neighbours on its own scan ring and the nearest point on
// the nearest ring above and below that the cluster holds, all within
// normal_max_neighbour_distance. Exact Euclidean nearest neighbours (so turning the cluster
// changes nothing): each ring's run is sorted by the key coordinate, and a sweep outward from a
// point stops once the gap in the key alone, plus the least height gap to the other ring,
// reaches the best distance so far.
void HumanFeatureExtractor::FindNeighbours() {
  const std::size_t n = local_.size();
  rings_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const LocalPoint& p = local_[i];
    if (i == 0 || p.ring != local_[i - 1].ring) {
      if (!rings_.empty()) rings_.back().end = static_cast<uint32_t>(i);
      rings_.push_back({static_cast<uint32_t>(i), static_cast<uint32_t>(n), p.h, p.h});
    }
    rings_.back().h_min = std::min(rings_.back().h_min, p.h);
    rings_.back().h_max = std::max(rings_.back().h_max, p.h);
  }

  const double limit = config_.normal_max_neighbour_distance;
  const double max_d2 = limit * limit;
  const auto distance2 = [&](std::size_t i, std::size_t j) {
    const double da = local_[i].a - local_[j].a;
    const double db = local_[i].b - local_[j].b;
    const double dh = local_[i].h - local_[j].h;
    return da * da + db * db + dh * dh;
  };
  // The nearest point to i on another ring, or -1. `start` is where i's key would go in the
  // ring's run.
  const auto nearest_on = [&](std::size_t i, const RingRun& ring, std::size_t start) {
    const double key = local_[i].key;
    const double dh = std::max({0.0, ring.h_min - local_[i].h, local_[i].h - ring.h_max});
    const double floor2 = dh * dh;
    double best = max_d2;
    int32_t found = -1;
    const auto consider = [&](std::size_t j) {
      const double d2 = distance2(i, j);
      if (d2 >= kMinNeighbourDistance2 && d2 < best) {
        best = d2;
        found = static_cast<int32_t>(j);
      }
    };
    for (std::size_t j = start; j < ring.end; ++j) {
      const double gap = local_[j].key - key;
      if (gap * gap + floor2 >= best) break;
      consider(j);
    }
    for (std::size_t j = start; j-- > ring.begin;) {
      const double gap = key - local_[j].key;
      if (gap * gap + floor2 >= best) break;
      consider(j);
    }
    return found;
  };

  neighbours_.resize(n);
  for (std::size_t r = 0; r < rings_.size(); ++r) {
    const RingRun& ring = rings_[r];
    // Where each point's key falls in the rings above and below: it only moves forward.
    std::size_t up = r + 1 < rings_.size() ? rings_[r + 1].begin : 0;
    std::size_t down = r > 0 ? rings_[r - 1].begin : 0;
    for (std::size_t i = ring.begin; i < ring.end; ++i) {
      Neighbours& nb = neighbours_[i];
      nb.index = {-1, -1, -1, -1};
      // Two nearest on the same ring: the sweep keeps the second-best distance as its bound.
      double best[2] = {max_d2, max_d2};
      const auto consider = [&](std::size_t j) {
        const double d2 = distance2(i, j);
        if (d2 < kMinNeighbourDistance2) return;
        if (d2 < best[0]) {
          best[1] = best[0];
          nb.index[1] = nb.index[0];
          best[0] = d2;
          nb.index[0] = static_cast<int32_t>(j);
        } else if (d2 < best[1]) {
          best[1] = d2;
          nb.index[1] = static_cast<int32_t>(j);
        }
      };
      for (std::size_t j = i + 1; j < ring.end; ++j) {
        const double gap = local_[j].key - local_[i].key;
        if (gap * gap >= best[1]) break;
        consider(j);
      }
      for (std::size_t j = i; j-- > ring.begin;) {
        const double gap = local_[i].key - local_[j].key;
        if (gap * gap >= best[1]) break;
        consider(j);
      }
      const double key = local_[i].key;
      if (r + 1 < rings_.size()) {
        const RingRun& above = rings_[r + 1];
        while (up < above.end && local_[up].key < key) ++up;
        nb.index[2] = nearest_on(i, above, up);
      }
      if (r > 0) {
        const RingRun& below = rings_[r - 1];
        while (down < below.end && local_[down].key < key) ++down;
        nb.index[3] = nearest_on(i, below, down);
      }
    }
  }
}

// Normal of each point from two tangents, one along its ring (the chord between its two
// ring neighbours when they lie on either side of it, else towards the nearest) and one across
// the rings (from the neighbour below to the one above, or to/from the only one):
// n = t_along x t_across. A point without a usable across tangent (a cluster of one ring, or
// a cloud without ring numbers) takes the normal of a vertical surface through its ring,
// t_along x z. A point without a ring neighbour has none. Then the orientation change of each
// point: the mean over its neighbours with a normal of sin(angle between the normal lines),
// sqrt(1 - (n_i . n_j)^2), in [0, 1], whatever the normals' signs; -1 where undefined.
void HumanFeatureExtractor::EstimateNormals() {
  const std::size_t n = local_.size();
  normals_.resize(n);
  const auto position = [&](int32_t j) {
    const LocalPoint& p = local_[static_cast<std::size_t>(j)];
    return std::array<double, 3>{p.a, p.b, p.h};
  };
  const auto sub = [](const std::array<double, 3>& p, const std::array<double, 3>& q) {
    return std::array<double, 3>{p[0] - q[0], p[1] - q[1], p[2] - q[2]};
  };
  const auto dot = [](const std::array<double, 3>& p, const std::array<double, 3>& q) {
    return p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
  };
  const auto cross = [](const std::array<double, 3>& p, const std::array<double, 3>& q) {
    return std::array<double, 3>{p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2],
                                 p[0] * q[1] - p[1] * q[0]};
  };

  for (std::size_t i = 0; i < n; ++i) {
    const std::array<int32_t, 4>& nb = neighbours_[i].index;
    const std::array<double, 3> p = position(static_cast<int32_t>(i));
    Normal& normal = normals_[i];
    normal = {0, 0, 0, false};
    if (nb[0] < 0) continue;  // no ring neighbour: no along-ring tangent

    std::array<double, 3> along = sub(position(nb[0]), p);
    if (nb[1] >= 0) {
      const std::array<double, 3> second = sub(position(nb[1]), p);
      if (dot(along, second) < 0) along = sub(position(nb[1]), position(nb[0]));
    }
    std::array<double, 3> across{0, 0, 0};
    bool has_across = true;
    if (nb[2] >= 0 && nb[3] >= 0) {
      across = sub(position(nb[2]), position(nb[3]));
    } else if (nb[2] >= 0) {
      across = sub(position(nb[2]), p);
    } else if (nb[3] >= 0) {
      across = sub(p, position(nb[3]));
    } else {
      has_across = false;
    }

    const double along2 = dot(along, along);
    std::array<double, 3> m{0, 0, 0};
    bool ok = false;
    if (has_across) {
      m = cross(along, across);
      ok = dot(m, m) >= kMinTangentSine * kMinTangentSine * along2 * dot(across, across);
    }
    if (!ok) {
      m = cross(along, {0, 0, 1});
      ok = dot(m, m) >= kMinTangentSine * kMinTangentSine * along2;
    }
    if (!ok) continue;
    const double inv = 1.0 / std::sqrt(dot(m, m));
    normal = {m[0] * inv, m[1] * inv, m[2] * inv, true};
  }

  gradient_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    gradient_[i] = -1;
    const Normal& ni = normals_[i];
    if (!ni.valid) continue;
    double sum = 0;
    int used = 0;
    for (const int32_t j : neighbours_[i].index) {
      if (j < 0 || !normals_[static_cast<std::size_t>(j)].valid) continue;
      const Normal& nj = normals_[static_cast<std::size_t>(j)];
      const double cosine = ni.x * nj.x + ni.y * nj.y + ni.z * nj.z;
      sum += std::sqrt(std::max(0.0, 1.0 - cosine * cosine));
      ++used;
    }
    if (used > 0) gradient_[i] = sum / used;
  }
}

}  // namespace navgraph::perception
