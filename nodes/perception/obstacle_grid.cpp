#include "perception/obstacle_grid.hpp"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "navgraph/base/violation.hpp"

namespace navgraph::perception {
namespace {

constexpr uint32_t kNoCell = std::numeric_limits<uint32_t>::max();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kRadToDeg = 57.29577951308232;

// The material histogram: ln(corrected intensity) in [0, kLnMax), kBinWidth wide bins. A
// corrected intensity reaches 255 / 0.05 (the smallest incidence gain), ln ≈ 8.5.
constexpr float kBinWidth = 0.05f;
constexpr float kLnMax = 9.f;
constexpr int kBins = static_cast<int>(kLnMax / kBinWidth);
// Pass 1 (the ground votes) reads every third point: a cell's lowest point needs few, and an
// odd stride does not alias with the 16/32/64 lasers of a firing order.
constexpr uint32_t kGroundSampleStride = 3;
// The ground's height needs this many votes in the corridor along the robot's path, else
// it is the fit's through all the votes.
constexpr std::size_t kMinCorridorVotes = 5;
// Half-width of the band of the last ground fit [m]: below the 10–15 cm of a curb, above
// the ≈2 cm spread of the lowest points of a level surface's cells.
constexpr float kSingleLevelBand = 0.06f;
// The incidence gain is clamped here so that grazing returns are not blown up without bound.
constexpr float kMinIncidenceGain = 0.05f;

// Checks lo < value < hi (or <=, per flag); the negated tests also reject NaN.
void CheckRange(std::ostringstream& out, const char* field, float value, float lo, bool lo_open,
                float hi, bool hi_open, const char* constraint) {
  const bool above = lo_open ? value > lo : value >= lo;
  const bool below = hi_open ? value < hi : value <= hi;
  if (!(above && below)) base::AddViolation(out, field, value, constraint);
}

void CheckPositiveFinite(std::ostringstream& out, const char* field, float value,
                         const char* constraint) {
  if (!(value > 0.f && std::isfinite(value))) base::AddViolation(out, field, value, constraint);
}

uint32_t CellsPerSide(const ObstacleGridConfig& config) {
  // The tolerance keeps 2 * 20 / 0.2 at 200 cells despite rounding.
  const double n = std::ceil(2.0 * config.half_size / config.resolution - 1e-6);
  return static_cast<uint32_t>(std::max(1.0, n));
}

float Logistic(float x) { return 1.f / (1.f + std::exp(-x)); }

// tanh to 1e-4, a few times cheaper than std::tanh (three calls per cell): Lambert's continued
// fraction to x^7 / x^6, clamped where it reaches 1 − 1e-4.
float Tanh(float x) {
  const float c = std::clamp(x, -4.97f, 4.97f);
  const float c2 = c * c;
  return c * (135135.f + c2 * (17325.f + c2 * (378.f + c2))) /
         (135135.f + c2 * (62370.f + c2 * (3150.f + c2 * 28.f)));
}

float Logit(float p) {
  const float q = std::clamp(p, 1e-6f, 1.f - 1e-6f);
  return std::log(q / (1.f - q));
}

// A cue's evidence: its log-odds relative to the prior, log-odds(P(non-traversable |
// feature f)) − log-odds(prior). The cue is neutral (says the prior) at f = threshold; the
// evidence follows tanh((f − threshold) / softness), scaled to reach the log-odds of
// cue_obstacle_probability above the threshold and of cue_free_probability below it. So the
// threshold is the decision boundary of the cue alone, and ±2 softness gets 96% of the way
// to either end.
class CueShape {
 public:
  CueShape(float free, float prior, float obstacle)
      : up_(Logit(obstacle) - Logit(prior)), down_(Logit(prior) - Logit(free)) {}
  float operator()(float feature, float threshold, float softness) const {
    const float w = Tanh((feature - threshold) / softness);
    return w * (w > 0.f ? up_ : down_);
  }

 private:
  float up_;
  float down_;
};

// The material reference is smoothed at kKernelLevels kernel widths, kernel_sigma ·
// kKernelStep^level, for cells of different noise.
constexpr int kKernelLevels = 6;
constexpr float kKernelStep = 1.5f;
float KernelSigma(const MaterialCueConfig& config, int level) {
  return config.kernel_sigma * std::pow(kKernelStep, static_cast<float>(level));
}

// The material histogram's bin of a corrected intensity.
std::size_t BinOf(float intensity) {
  const float u = std::log(std::max(intensity, 1.f)) / kBinWidth;
  return static_cast<std::size_t>(std::min(u, static_cast<float>(kBins - 1)));
}

// The eigenvalues of a symmetric positive semi-definite 3×3 matrix, ascending, and their sum.
struct Eigenvalues3 {
  double small, mid, large, total;
};

// Newton's method from 0 on the characteristic polynomial f(λ) = det(A − λI) finds the
// smallest eigenvalue λ0 from below without overshoot (f is decreasing and convex on
// [0, λ0] because λ0 is below the mean eigenvalue), in one or two steps when λ0 is much the
// smallest — the plane-like neighbourhoods this is for. The other two follow from the
// trace and the sum of the principal 2×2 minors. Costs a quarter of the closed form with
// its atan2 and sincos (Eigen's computeDirect), which runs for every occupied cell.
Eigenvalues3 SymmetricEigenvalues(const Eigen::Matrix3d& a) {
  const double trace = a.trace();
  const double minors = a(0, 0) * a(1, 1) - a(0, 1) * a(0, 1) + a(0, 0) * a(2, 2) -
                        a(0, 2) * a(0, 2) + a(1, 1) * a(2, 2) - a(1, 2) * a(1, 2);
  const double det = a.determinant();
  double l0 = 0.0;
  for (int i = 0; i < 16; ++i) {
    const double f = det - l0 * (minors - l0 * (trace - l0));
    const double df = -minors + l0 * (2.0 * trace - 3.0 * l0);
    if (!(df < 0.0)) break;  // λ0 is a repeated root, or the matrix is zero
    const double step = f / df;
    l0 -= step;
    if (!(std::abs(step) > 1e-12 * trace)) break;
  }
  l0 = std::clamp(l0, 0.0, trace / 3.0);
  // λ1 + λ2 = trace − λ0 and λ1 λ2 = minors − λ0 (λ1 + λ2).
  const double sum = trace - l0;
  const double product = minors - l0 * sum;
  const double root = std::sqrt(std::max(sum * sum - 4.0 * product, 0.0));
  return {l0, std::max(0.5 * (sum - root), l0), 0.5 * (sum + root), trace};
}

// The ground plane z = a x + b y + c in the sensor frame; inv_norm = 1 / |(−a, −b, 1)|.
struct GroundPlane {
  float a = 0.f;
  float b = 0.f;
  float c = 0.f;
  float inv_norm = 1.f;
  bool estimated = false;
};

// Least squares z = a x + b y + c through the votes within band of the plane; false (plane
// unchanged) with fewer than min_votes of them, when they do not spread in x and in y (the
// smaller eigenvalue of their 2D covariance below (1 m)^2), or for a tilt above max_slope.
bool FitPlaneInBand(const std::vector<Eigen::Vector3f>& votes, float band, int min_votes,
                    double max_slope, GroundPlane* plane) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& v : votes) {
    if (std::abs(v.z() - (plane->a * v.x() + plane->b * v.y() + plane->c)) > band) continue;
    const Eigen::Vector3d row(v.x(), v.y(), 1.0);
    normal.noalias() += row * row.transpose();
    rhs += row * static_cast<double>(v.z());
  }
  const double n = normal(2, 2);
  if (n < min_votes) return false;
  const Eigen::Vector2d mean(normal(0, 2) / n, normal(1, 2) / n);
  const Eigen::Matrix2d cov = normal.topLeftCorner<2, 2>() / n - mean * mean.transpose();
  if (Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(cov).eigenvalues()(0) < 1.0) return false;
  const Eigen::Vector3d abc = normal.ldlt().solve(rhs);
  if (!abc.allFinite() || std::hypot(abc(0), abc(1)) > max_slope) return false;
  plane->a = static_cast<float>(abc(0));
  plane->b = static_cast<float>(abc(1));
  plane->c = static_cast<float>(abc(2));
  return true;
}

// Fits the ground plane to the lowest points of the cells near the robot (x, y of the cell
// centre, z of its lowest point). The tilt: the median height, then least-squares planes
// through the votes within a shrinking band around the last one, so that the obstacles'
// cells drop out (an obstacle's cell usually holds the road at its foot as well). A street
// has several levels, though — a road between raised sidewalks and lawns — and the votes
// around the robot may be mostly of another level than the one it stands on; so the height
// is then taken from the votes in the corridor along the robot's path (the median of their
// height above the tilted plane), and a last fit in a band narrower than a curb keeps the
// votes of that level only. A tilt above ground_max_tilt_deg, or votes that do not span
// the plane, keep the level plane through the median. Reorders *votes; *scratch is working space.
GroundPlane FitGroundPlane(const ObstacleGridConfig& config, std::vector<Eigen::Vector3f>* votes,
                           std::vector<float>* scratch) {
  GroundPlane plane;
  if (votes->size() < static_cast<std::size_t>(config.ground_min_cells)) {
    plane.c = config.ground_z_fallback;
    return plane;
  }
  plane.estimated = true;
  auto median = [](std::vector<float>* values) {
    const auto mid = values->begin() + static_cast<std::ptrdiff_t>(values->size() / 2);
    std::nth_element(values->begin(), mid, values->end());
    return *mid;
  };
  std::vector<float>& heights = *scratch;
  heights.clear();
  for (const Eigen::Vector3f& v : *votes) heights.push_back(v.z());
  plane.c = median(&heights);
  const double max_slope = std::tan(config.ground_max_tilt_deg / kRadToDeg);
  for (const float band : {0.5f, 0.2f, 0.1f}) {
    if (!FitPlaneInBand(*votes, band, config.ground_min_cells, max_slope, &plane)) break;
  }
  // The level the robot stands on.
  const float cos_h = std::cos(config.corridor_heading);
  const float sin_h = std::sin(config.corridor_heading);
  heights.clear();
  for (const Eigen::Vector3f& v : *votes) {
    if (std::abs(-v.x() * sin_h + v.y() * cos_h) > config.corridor_half_width) continue;
    heights.push_back(v.z() - plane.a * v.x() - plane.b * v.y());
  }
  if (heights.size() >= kMinCorridorVotes) {
    plane.c = median(&heights);
    FitPlaneInBand(*votes, kSingleLevelBand, config.ground_min_cells, max_slope, &plane);
  }
  plane.inv_norm = 1.f / std::sqrt(1.f + plane.a * plane.a + plane.b * plane.b);
  return plane;
}

// Zeroes the counts of a result before Build fills it anew.
void ResetCounts(ObstacleGridResult* r) {
  r->points_used = r->points_invalid = r->points_outside = r->points_overhead = 0;
  r->known_cells = r->obstacle_cells = 0;
  r->height_cells = r->curvature_cells = r->material_cells = 0;
  r->material_reference_cells = 0;
}

}  // namespace

std::string Validate(const ObstacleGridConfig& config) {
  std::ostringstream out;
  CheckPositiveFinite(out, "resolution", config.resolution, "0 < resolution < inf");
  CheckPositiveFinite(out, "half_size", config.half_size, "0 < half_size < inf");
  if (!(config.min_range >= 0.f && std::isfinite(config.min_range))) {
    base::AddViolation(out, "min_range", config.min_range, "0 <= min_range < inf");
  }
  if (!(config.ground_min_radius >= 0.f)) {
    base::AddViolation(out, "ground_min_radius", config.ground_min_radius,
                       "ground_min_radius >= 0");
  }
  if (!(config.ground_max_radius > config.ground_min_radius &&
        std::isfinite(config.ground_max_radius))) {
    base::AddViolation(out, "ground_max_radius", config.ground_max_radius,
                       "ground_min_radius < ground_max_radius < inf");
  }
  if (!(config.ground_min_cells >= 1)) {
    base::AddViolation(out, "ground_min_cells", config.ground_min_cells, "ground_min_cells >= 1");
  }
  CheckRange(out, "ground_max_tilt_deg", config.ground_max_tilt_deg, 0.f, false, 45.f, false,
             "0 <= ground_max_tilt_deg <= 45");
  if (!std::isfinite(config.ground_z_fallback)) {
    base::AddViolation(out, "ground_z_fallback", config.ground_z_fallback,
                       "ground_z_fallback is finite");
  }
  CheckPositiveFinite(out, "max_obstacle_height", config.max_obstacle_height,
                      "0 < max_obstacle_height < inf");
  if (!std::isfinite(config.corridor_heading)) {
    base::AddViolation(out, "corridor_heading", config.corridor_heading,
                       "corridor_heading is finite");
  }
  CheckPositiveFinite(out, "corridor_half_width", config.corridor_half_width,
                      "0 < corridor_half_width < inf");

  const HeightCueConfig& h = config.height;
  CheckPositiveFinite(out, "height.spread_threshold", h.spread_threshold,
                      "0 < height.spread_threshold < inf");
  CheckPositiveFinite(out, "height.spread_softness", h.spread_softness,
                      "0 < height.spread_softness < inf");
  if (!(h.min_points >= 1)) {
    base::AddViolation(out, "height.min_points", h.min_points, "height.min_points >= 1");
  }

  const CurvatureCueConfig& c = config.curvature;
  if (!(c.radius_cells >= 0 && c.radius_cells <= 8)) {
    base::AddViolation(out, "curvature.radius_cells", c.radius_cells,
                       "0 <= curvature.radius_cells <= 8");
  }
  if (!(c.min_points >= 3)) {
    base::AddViolation(out, "curvature.min_points", c.min_points, "curvature.min_points >= 3");
  }
  CheckRange(out, "curvature.curvature_threshold", c.curvature_threshold, 0.f, true, 1.f / 3.f,
             false, "0 < curvature.curvature_threshold <= 1/3");
  CheckPositiveFinite(out, "curvature.curvature_softness", c.curvature_softness,
                      "0 < curvature.curvature_softness < inf");
  CheckRange(out, "curvature.slope_threshold_deg", c.slope_threshold_deg, 0.f, true, 90.f, true,
             "0 < curvature.slope_threshold_deg < 90");
  CheckPositiveFinite(out, "curvature.slope_softness_deg", c.slope_softness_deg,
                      "0 < curvature.slope_softness_deg < inf");
  if (!(c.min_cell_spread >= 0.f)) {
    base::AddViolation(out, "curvature.min_cell_spread", c.min_cell_spread,
                       "curvature.min_cell_spread >= 0");
  }
  CheckRange(out, "curvature.min_planarity", c.min_planarity, 0.f, false, 1.f, false,
             "0 <= curvature.min_planarity <= 1");

  const MaterialCueConfig& m = config.material;
  CheckRange(out, "material.incidence_floor", m.incidence_floor, 0.f, false, 1.f, false,
             "0 <= material.incidence_floor <= 1");
  if (!(m.min_points >= 1)) {
    base::AddViolation(out, "material.min_points", m.min_points, "material.min_points >= 1");
  }
  CheckPositiveFinite(out, "material.max_spread", m.max_spread, "0 < material.max_spread < inf");
  if (!(m.reference_min_range >= 0.f)) {
    base::AddViolation(out, "material.reference_min_range", m.reference_min_range,
                       "material.reference_min_range >= 0");
  }
  if (!(m.reference_max_range > m.reference_min_range && std::isfinite(m.reference_max_range))) {
    base::AddViolation(out, "material.reference_max_range", m.reference_max_range,
                       "material.reference_min_range < material.reference_max_range < inf");
  }
  CheckPositiveFinite(out, "material.ground_tolerance", m.ground_tolerance,
                      "0 < material.ground_tolerance < inf");
  if (!(m.min_reference_cells >= 1)) {
    base::AddViolation(out, "material.min_reference_cells", m.min_reference_cells,
                       "material.min_reference_cells >= 1");
  }
  CheckRange(out, "material.learning_rate", m.learning_rate, 0.f, true, 1.f, false,
             "0 < material.learning_rate <= 1");
  CheckRange(out, "material.kernel_sigma", m.kernel_sigma, 0.01f, false, 3.f, false,
             "0.01 <= material.kernel_sigma <= 3");
  CheckPositiveFinite(out, "material.distance_threshold", m.distance_threshold,
                      "0 < material.distance_threshold < inf");
  CheckPositiveFinite(out, "material.distance_softness", m.distance_softness,
                      "0 < material.distance_softness < inf");

  CheckRange(out, "prior", config.prior, 0.f, true, 1.f, true, "0 < prior < 1");
  if (!(config.cue_free_probability > 0.f && config.cue_free_probability < config.prior)) {
    base::AddViolation(out, "cue_free_probability", config.cue_free_probability,
                       "0 < cue_free_probability < prior");
  }
  if (!(config.cue_obstacle_probability > config.prior && config.cue_obstacle_probability < 1.f)) {
    base::AddViolation(out, "cue_obstacle_probability", config.cue_obstacle_probability,
                       "prior < cue_obstacle_probability < 1");
  }
  const char* kWeightConstraint = "0 <= weight < inf";
  if (!(config.height_weight >= 0.f && std::isfinite(config.height_weight))) {
    base::AddViolation(out, "height_weight", config.height_weight, kWeightConstraint);
  }
  if (!(config.curvature_weight >= 0.f && std::isfinite(config.curvature_weight))) {
    base::AddViolation(out, "curvature_weight", config.curvature_weight, kWeightConstraint);
  }
  if (!(config.material_weight >= 0.f && std::isfinite(config.material_weight))) {
    base::AddViolation(out, "material_weight", config.material_weight, kWeightConstraint);
  }
  CheckRange(out, "obstacle_threshold", config.obstacle_threshold, 0.f, false, 1.f, false,
             "0 <= obstacle_threshold <= 1");

  if (out.tellp() == 0) {
    const double side = std::ceil(2.0 * config.half_size / config.resolution - 1e-6);
    if (side > kMaxObstacleGridCellsPerSide) {
      std::ostringstream both;
      both << config.half_size << ", resolution = " << config.resolution;
      base::AddViolation(out, "half_size", both.str(),
                         "2 * half_size / resolution <= 4096 (kMaxObstacleGridCellsPerSide)");
    }
  }
  return out.str();
}

ObstacleGridBuilder::ObstacleGridBuilder(const ObstacleGridConfig& config) : config_(config) {
  if (const std::string error = Validate(config_); !error.empty()) {
    throw std::invalid_argument("ObstacleGridConfig: " + error);
  }
  side_ = CellsPerSide(config_);
  const std::size_t cells = static_cast<std::size_t>(side_) * side_;
  cells_.assign(cells, Cell{});
  raw_min_z_.assign(cells, kInf);
  occupied_bits_.assign((cells + 63) / 64, 0);
  occupied_.reserve(cells);
  revolution_.assign(kBins, 0.f);
}

void ObstacleGridBuilder::ResetMaterialReference() {
  reference_.clear();
  distance_lut_.clear();
  reference_mode_ = 0.f;
}

ObstacleGridResult ObstacleGridBuilder::Build(std::span<const msgs::Point> cloud) {
  ObstacleGridResult result;
  Build(cloud, &result);
  return result;
}

void ObstacleGridBuilder::LearnReference(std::size_t samples) {
  const MaterialCueConfig& mc = config_.material;
  const float w = 1.f / static_cast<float>(samples);
  if (reference_.empty()) {
    reference_.resize(kBins);
    for (int b = 0; b < kBins; ++b) reference_[b] = revolution_[b] * w;
  } else {
    const float alpha = mc.learning_rate;
    for (int b = 0; b < kBins; ++b) {
      reference_[b] = (1.f - alpha) * reference_[b] + alpha * revolution_[b] * w;
    }
  }
  // Per kernel level: smooth, then d = sqrt(2 ln(peak / density)) per bin.
  std::vector<float>& density = revolution_;  // no longer needed: reused as scratch
  std::vector<float>& kernel = kernel_;
  distance_lut_.resize(static_cast<std::size_t>(kKernelLevels) * kBins);
  for (int level = 0; level < kKernelLevels; ++level) {
    const float sigma = KernelSigma(mc, level);
    const int reach = static_cast<int>(std::ceil(4.f * sigma / kBinWidth));
    kernel.resize(static_cast<std::size_t>(reach) + 1);
    for (int j = 0; j <= reach; ++j) {
      const float du = static_cast<float>(j) * kBinWidth / sigma;
      kernel[j] = std::exp(-0.5f * du * du);
    }
    float peak = 0.f;
    int peak_bin = 0;
    for (int b = 0; b < kBins; ++b) {
      float sum = 0.f;
      for (int j = std::max(b - reach, 0); j <= std::min(b + reach, kBins - 1); ++j) {
        sum += reference_[j] * kernel[std::abs(b - j)];
      }
      density[b] = sum;
      if (sum > peak) {
        peak = sum;
        peak_bin = b;
      }
    }
    float* lut = &distance_lut_[static_cast<std::size_t>(level) * kBins];
    const float min_density = peak * 1e-30f;
    for (int b = 0; b < kBins; ++b) {
      lut[b] = std::sqrt(2.f * std::log(peak / std::max(density[b], min_density)));
    }
    if (level == 0) reference_mode_ = std::exp((static_cast<float>(peak_bin) + 0.5f) * kBinWidth);
  }
}

// What the stages of one Build call share besides the builder's buffers: the grid's geometry,
// the cues' shape and, once FitGround has run, the ground plane.
struct ObstacleGridBuilder::Revolution {
  Revolution(const ObstacleGridConfig& cfg, uint32_t cells_per_side)
      : side(cells_per_side),
        side_f(static_cast<float>(cells_per_side)),
        res(cfg.resolution),
        h(cfg.half_size),
        inv_res(1.f / cfg.resolution),
        min_range2(cfg.min_range * cfg.min_range),
        shape(cfg.cue_free_probability, cfg.prior, cfg.cue_obstacle_probability) {}

  // The cell of a point from (fx, fy) = ((x, y) + half_size) / resolution, or kNoCell. The
  // comparisons are written so that NaN and infinite x and y fail them; fx >= 0, so the
  // conversion is the floor.
  uint32_t CellOf(const msgs::Point& p, float fx, float fy) const {
    const float range2 = p.x * p.x + p.y * p.y + p.z * p.z;
    if (fx >= 0.f && fx < side_f && fy >= 0.f && fy < side_f && range2 >= min_range2 &&
        std::isfinite(p.z) && std::isfinite(p.intensity)) {
      return static_cast<uint32_t>(fy) * side + static_cast<uint32_t>(fx);
    }
    return kNoCell;
  }

  Eigen::Vector2f Centre(uint32_t c) const {
    return Eigen::Vector2f((static_cast<float>(c % side) + 0.5f) * res - h,
                           (static_cast<float>(c / side) + 0.5f) * res - h);
  }

  uint32_t side;
  float side_f;
  float res;
  float h;
  float inv_res;
  float min_range2;
  CueShape shape;
  GroundPlane ground;
  std::array<float, 3> normal{0.f, 0.f, 1.f};  // the ground's unit normal, as in the result
};

// The summed moments of the points of a cell's (2 radius_cells + 1)^2 neighbourhood, each
// cell's moments shifted from its centre to the centre of the cell in the middle.
struct ObstacleGridBuilder::NeighbourhoodMoments {
  double n = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
  double si = 0, sii = 0;
};

void ObstacleGridBuilder::Build(std::span<const msgs::Point> cloud, ObstacleGridResult* out) {
  if (cloud.size() >= kNoCell) {
    throw std::length_error("ObstacleGridBuilder::Build: more than 2^32 - 1 points");
  }
  ObstacleGridResult& r = *out;
  ResetCounts(&r);
  Revolution rev(config_, side_);
  CollectGroundVotes(cloud, rev);
  FitGround(&rev, &r);
  AccumulateMoments(cloud, rev, &r);
  ListOccupiedCells(&r);
  CorrectIncidence(rev);
  ComputeHeightAndCurvatureCues(rev);
  UpdateMaterialReference(rev, &r);
  PrepareOutputs(&r);
  FuseCues(rev, &r);
}

// Sec. 4.2, the ground plane the cues' heights are measured from: pass 1, on every
// kGroundSampleStride-th point, the lowest point of each cell near the robot.
void ObstacleGridBuilder::CollectGroundVotes(std::span<const msgs::Point> cloud,
                                             const Revolution& rev) {
  // Empty the ground votes of the previous revolution (cheaper than clearing the grid).
  for (const uint32_t c : touched_) raw_min_z_[c] = kInf;
  touched_.clear();
  const auto num_points = static_cast<uint32_t>(cloud.size());
  const float vote_reach = config_.ground_max_radius + rev.res;
  for (uint32_t i = 0; i < num_points; i += kGroundSampleStride) {
    const msgs::Point& p = cloud[i];
    if (!(std::abs(p.x) <= vote_reach && std::abs(p.y) <= vote_reach)) continue;
    const uint32_t c = rev.CellOf(p, (p.x + rev.h) * rev.inv_res, (p.y + rev.h) * rev.inv_res);
    if (c == kNoCell) continue;
    if (raw_min_z_[c] == kInf) touched_.push_back(c);
    raw_min_z_[c] = std::min(raw_min_z_[c], p.z);
  }
}

// Sec. 4.2, the ground plane: fitted to the lowest points of the cells near the robot.
void ObstacleGridBuilder::FitGround(Revolution* rev, ObstacleGridResult* r) {
  const ObstacleGridConfig& cfg = config_;
  votes_.clear();
  const float g_lo2 = cfg.ground_min_radius * cfg.ground_min_radius;
  const float g_hi2 = cfg.ground_max_radius * cfg.ground_max_radius;
  for (const uint32_t c : touched_) {
    const Eigen::Vector2f q = rev->Centre(c);
    const float d2 = q.squaredNorm();
    if (d2 >= g_lo2 && d2 <= g_hi2) votes_.emplace_back(q.x(), q.y(), raw_min_z_[c]);
  }
  rev->ground = FitGroundPlane(cfg, &votes_, &heights_);
  const GroundPlane& ground = rev->ground;
  r->ground_estimated = ground.estimated;
  r->ground_z = ground.c;
  r->ground_normal = {-ground.a * ground.inv_norm, -ground.b * ground.inv_norm, ground.inv_norm};
  r->ground_tilt_deg = static_cast<float>(std::acos(ground.inv_norm) * kRadToDeg);
  rev->normal = r->ground_normal;
}

// Sec. 4.2, the per-cell statistics all three cues read: pass 2, the moments of each cell's
// points below the overhead cut, relative to the cell's centre and the ground height under
// the sensor (small numbers, so floats suffice).
void ObstacleGridBuilder::AccumulateMoments(std::span<const msgs::Point> cloud,
                                            const Revolution& rev, ObstacleGridResult* r) {
  // Empty the cells of the previous revolution here rather than first: the cells of
  // consecutive revolutions are mostly the same, and pass 2 then finds them in the cache.
  for (const uint32_t c : occupied_) cells_[c] = Cell{};
  occupied_.clear();

  const auto num_points = static_cast<uint32_t>(cloud.size());
  const GroundPlane& ground = rev.ground;
  const float res = rev.res;
  const float h = rev.h;
  const float inv_res = rev.inv_res;
  for (uint32_t i = 0; i < num_points; ++i) {
    const msgs::Point& p = cloud[i];
    const float fx = (p.x + h) * inv_res;
    const float fy = (p.y + h) * inv_res;
    const uint32_t c = rev.CellOf(p, fx, fy);
    if (c == kNoCell) {
      const bool finite = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
                          std::isfinite(p.intensity);
      ++(finite ? r->points_outside : r->points_invalid);
      continue;
    }
    const float above_plane = p.z - ground.a * p.x - ground.b * p.y;  // − ground.c: height
    if (above_plane - ground.c > config_.max_obstacle_height) {
      ++r->points_overhead;
      continue;
    }
    Cell& m = cells_[c];
    if (m.n == 0.f) {
      occupied_bits_[c >> 6] |= uint64_t{1} << (c & 63);
      m.min_z = kInf;
      m.max_z = -kInf;
    }
    const float x = (fx - static_cast<float>(static_cast<uint32_t>(fx)) - 0.5f) * res;
    const float y = (fy - static_cast<float>(static_cast<uint32_t>(fy)) - 0.5f) * res;
    const float z = p.z - ground.c;
    m.n += 1.f;
    m.sx += x;
    m.sy += y;
    m.sz += z;
    m.sxx += x * x;
    m.sxy += x * y;
    m.sxz += x * z;
    m.syy += y * y;
    m.syz += y * z;
    m.szz += z * z;
    m.min_z = std::min(m.min_z, p.z);
    m.max_z = std::max(m.max_z, p.z);
    m.si += p.intensity;
    m.sii += p.intensity * p.intensity;
  }
  r->points_used = num_points - r->points_invalid - r->points_outside - r->points_overhead;
}

// Sec. 4.2, the cells the cues are computed for: the occupied cells in row-major order (the
// bitmap is emptied on the way), so that the neighbourhoods of consecutive cells share their
// cache lines. occupied_ holds capacity for every cell, so this allocates nothing and cannot
// throw.
void ObstacleGridBuilder::ListOccupiedCells(ObstacleGridResult* r) {
  for (std::size_t w = 0; w < occupied_bits_.size(); ++w) {
    for (uint64_t bits = occupied_bits_[w]; bits != 0; bits &= bits - 1) {
      occupied_.push_back(static_cast<uint32_t>(w * 64 + std::countr_zero(bits)));
    }
    occupied_bits_[w] = 0;
  }
  r->known_cells = occupied_.size();
}

// Sec. 4.2, cue 3: the incidence correction of a cell's intensities, I' = I / (a + (1 − a)
// cos θ), with cos θ = |n · p| / |p| at the cell's mean point p for the ground plane's normal
// n (the sensor is at the origin). Across one cell cos θ changes by a few percent at most.
void ObstacleGridBuilder::CorrectIncidence(const Revolution& rev) {
  const float res = rev.res;
  const float h = rev.h;
  const float a = config_.material.incidence_floor;
  for (const uint32_t c : occupied_) {
    Cell& q = cells_[c];
    const float inv_n = 1.f / q.n;
    const float px = (static_cast<float>(c % side_) + 0.5f) * res - h + q.sx * inv_n;
    const float py = (static_cast<float>(c / side_) + 0.5f) * res - h + q.sy * inv_n;
    const float pz = rev.ground.c + q.sz * inv_n;
    const float range = std::sqrt(px * px + py * py + pz * pz);
    const float normal_part =
        std::abs(rev.normal[0] * px + rev.normal[1] * py + rev.normal[2] * pz);
    const float inv_gain =
        range / std::max(a * range + (1.f - a) * normal_part, kMinIncidenceGain * range);
    q.si *= inv_gain;
    q.sii *= inv_gain * inv_gain;
  }
}

// Sec. 4.2, cues 1 and 2 per occupied cell, and the neighbourhood's intensity for cue 3.
void ObstacleGridBuilder::ComputeHeightAndCurvatureCues(const Revolution& rev) {
  const HeightCueConfig& hc = config_.height;
  const CurvatureCueConfig& cc = config_.curvature;
  const MaterialCueConfig& mc = config_.material;
  cues_.resize(occupied_.size());
  for (std::size_t o = 0; o < occupied_.size(); ++o) {
    const uint32_t c = occupied_[o];
    const Cell& m = cells_[c];
    CellCues& cue = cues_[o];
    cue = CellCues{};
    cue.spread = m.max_z - m.min_z;
    // Sec. 4.2, cue 1 (as the min–max test of Sec. 4.1): the height spread of the cell.
    if (m.n >= static_cast<float>(hc.min_points)) {
      cue.evidence[0] = rev.shape(cue.spread, hc.spread_threshold, hc.spread_softness);
    }
    const NeighbourhoodMoments s = SumNeighbourhood(c);
    // The material cue reads the same neighbourhood: more points, a steadier mean.
    if (s.n >= mc.min_points) {
      // The mean and its standard error in ln units, sqrt(var / n) / mean.
      const double mean = s.si / s.n;
      cue.intensity = static_cast<float>(mean);
      cue.intensity_error = static_cast<float>(
          std::sqrt(std::max(s.sii / s.n - mean * mean, 0.0) / s.n) / std::max(mean, 1.0));
    }
    if (s.n < cc.min_points || cue.spread < cc.min_cell_spread) continue;
    CurvatureCue(s, rev, &cue);
  }
}

// Sec. 4.2, cue 2: the summed moments of cell c's neighbourhood, for its PCA.
ObstacleGridBuilder::NeighbourhoodMoments ObstacleGridBuilder::SumNeighbourhood(uint32_t c) const {
  const float res = config_.resolution;
  const int k = config_.curvature.radius_cells;
  const int side = static_cast<int>(side_);
  const int ix = static_cast<int>(c % side_);
  const int iy = static_cast<int>(c / side_);
  NeighbourhoodMoments s;
  for (int jy = std::max(iy - k, 0); jy <= std::min(iy + k, side - 1); ++jy) {
    const double dy = (jy - iy) * static_cast<double>(res);
    const Cell* row = &cells_[static_cast<std::size_t>(jy) * side_];
    for (int jx = std::max(ix - k, 0); jx <= std::min(ix + k, side - 1); ++jx) {
      const Cell& q = row[jx];
      if (q.n == 0.f) continue;
      const double dx = (jx - ix) * static_cast<double>(res);
      // Σ(x + dx)(y + dy) = Σxy + dx Σy + dy Σx + n dx dy, and so on.
      s.n += q.n;
      s.sx += q.sx + q.n * dx;
      s.sy += q.sy + q.n * dy;
      s.sz += q.sz;
      s.sxx += q.sxx + 2.0 * dx * q.sx + q.n * dx * dx;
      s.sxy += q.sxy + dx * q.sy + dy * q.sx + q.n * dx * dy;
      s.sxz += q.sxz + dx * q.sz;
      s.syy += q.syy + 2.0 * dy * q.sy + q.n * dy * dy;
      s.syz += q.syz + dy * q.sz;
      s.szz += q.szz;
      s.si += q.si;
      s.sii += q.sii;
    }
  }
  return s;
}

// Sec. 4.2, cue 2: the surface variation λ0 / (λ0 + λ1 + λ2) (Pauly et al. 2002) and the tilt
// of the neighbourhood's plane from the ground plane, from the PCA of its summed moments.
void ObstacleGridBuilder::CurvatureCue(const NeighbourhoodMoments& s, const Revolution& rev,
                                       CellCues* cue) const {
  const CurvatureCueConfig& cc = config_.curvature;
  const double inv_n = 1.0 / s.n;
  const double mx = s.sx * inv_n, my = s.sy * inv_n, mz = s.sz * inv_n;
  Eigen::Matrix3d cov;
  cov(0, 0) = s.sxx * inv_n - mx * mx;
  cov(0, 1) = s.sxy * inv_n - mx * my;
  cov(0, 2) = s.sxz * inv_n - mx * mz;
  cov(1, 1) = s.syy * inv_n - my * my;
  cov(1, 2) = s.syz * inv_n - my * mz;
  cov(2, 2) = s.szz * inv_n - mz * mz;
  cov(1, 0) = cov(0, 1);
  cov(2, 0) = cov(0, 2);
  cov(2, 1) = cov(1, 2);
  const Eigenvalues3 lambda = SymmetricEigenvalues(cov);
  // Points on a line (one ring) or on a point have no normal: no evidence.
  if (!(lambda.total > 0.0) || lambda.mid < cc.min_planarity * lambda.large) return;
  // The normal is the null vector of cov − λ0 I: the largest cross product of two rows.
  const Eigen::Matrix3d shifted = cov - Eigen::Matrix3d::Identity() * lambda.small;
  Eigen::Vector3d normal = shifted.row(0).cross(shifted.row(1));
  for (const Eigen::Vector3d& candidate : {Eigen::Vector3d(shifted.row(0).cross(shifted.row(2))),
                                           Eigen::Vector3d(shifted.row(1).cross(shifted.row(2)))}) {
    if (candidate.squaredNorm() > normal.squaredNorm()) normal = candidate;
  }
  if (!(normal.squaredNorm() > 0.0)) return;
  normal.normalize();
  const float variation = static_cast<float>(lambda.small / lambda.total);
  const double nz = std::min(std::abs(normal.x() * rev.normal[0] + normal.y() * rev.normal[1] +
                                      normal.z() * rev.normal[2]),
                             1.0);
  cue->variation = variation;
  cue->slope_deg = static_cast<float>(std::acos(nz) * kRadToDeg);
  cue->evidence[1] =
      std::max(rev.shape(cue->variation, cc.curvature_threshold, cc.curvature_softness),
               rev.shape(cue->slope_deg, cc.slope_threshold_deg, cc.slope_softness_deg));
}

// Sec. 4.2, cue 3: whether a cell sees the material cue — it has a neighbourhood intensity
// and is flat (the cue is about the surface, not about what stands on it).
bool ObstacleGridBuilder::SeesMaterial(const CellCues& cue) const {
  return cue.intensity >= 0.f && cue.spread < config_.material.max_spread;
}

// Sec. 4.2, cue 3, the reference: this revolution's corridor cells — flat, near the ground,
// not at a step — into a histogram of ln I', folded into the moving average.
void ObstacleGridBuilder::UpdateMaterialReference(const Revolution& rev, ObstacleGridResult* r) {
  const ObstacleGridConfig& cfg = config_;
  const MaterialCueConfig& mc = cfg.material;
  const float cos_h = std::cos(cfg.corridor_heading);
  const float sin_h = std::sin(cfg.corridor_heading);
  std::fill(revolution_.begin(), revolution_.end(), 0.f);
  std::size_t reference_cells = 0;
  for (std::size_t o = 0; o < occupied_.size(); ++o) {
    const CellCues& cue = cues_[o];
    if (!SeesMaterial(cue) || cue.evidence[1] > 0.f) continue;
    const uint32_t c = occupied_[o];
    const Eigen::Vector2f q = rev.Centre(c);
    const float along = std::abs(q.x() * cos_h + q.y() * sin_h);
    const float across = std::abs(-q.x() * sin_h + q.y() * cos_h);
    if (along < mc.reference_min_range || along > mc.reference_max_range ||
        across > cfg.corridor_half_width) {
      continue;
    }
    // Mean height of the cell against the plane, both relative to the height under the
    // sensor.
    const float mean_z = cells_[c].sz / cells_[c].n;
    if (std::abs(mean_z - (rev.ground.a * q.x() + rev.ground.b * q.y())) > mc.ground_tolerance) {
      continue;
    }
    revolution_[BinOf(cue.intensity)] += 1.f;
    ++reference_cells;
  }
  r->material_reference_cells = reference_cells;
  if (reference_cells >= static_cast<std::size_t>(mc.min_reference_cells)) {
    LearnReference(reference_cells);
  }
  r->material_reference_ready = !distance_lut_.empty();
  r->material_reference_mode = reference_mode_;
}

// Sec. 4.2, the output: the grid (-1 = no points) and, when asked for, the inspection layers,
// reusing their capacity.
void ObstacleGridBuilder::PrepareOutputs(ObstacleGridResult* r) const {
  const std::size_t num_cells = static_cast<std::size_t>(side_) * side_;
  const float h = config_.half_size;
  msgs::Grid2D& grid = r->grid;
  grid.width = grid.height = side_;
  grid.resolution = config_.resolution;
  grid.origin = {-static_cast<double>(h), -static_cast<double>(h)};
  grid.cells.assign(num_cells, -1.f);
  ObstacleGridLayers& layers = r->layers;
  std::vector<float>* const all_layers[] = {
      &layers.spread,    &layers.surface_variation, &layers.slope_deg,
      &layers.intensity, &layers.material_distance, &layers.height,
      &layers.curvature, &layers.material};
  for (std::vector<float>* layer : all_layers) {
    if (config_.inspection_layers) {
      layer->assign(num_cells, -1.f);
    } else {
      layer->clear();
    }
  }
}

// Sec. 4.2, cue 3 per flat cell, then the combination of the cues: a weighted sum of their
// log-odds relative to the prior (naive Bayes for weights of 1).
void ObstacleGridBuilder::FuseCues(const Revolution& rev, ObstacleGridResult* r) {
  const ObstacleGridConfig& cfg = config_;
  const MaterialCueConfig& mc = cfg.material;
  msgs::Grid2D& grid = r->grid;
  ObstacleGridLayers& layers = r->layers;
  const float prior = Logit(cfg.prior);
  const float weights[3] = {cfg.height_weight, cfg.curvature_weight, cfg.material_weight};
  const float t = cfg.obstacle_threshold;
  // P > t ⇔ log-odds > logit(t); t = 0 and t = 1 are the open ends.
  const float threshold = t <= 0.f ? -kInf : t >= 1.f ? kInf : std::log(t / (1.f - t)) - prior;
  std::size_t* const counts[3] = {&r->height_cells, &r->curvature_cells, &r->material_cells};
  for (std::size_t o = 0; o < occupied_.size(); ++o) {
    CellCues& cue = cues_[o];
    const uint32_t c = occupied_[o];
    if (r->material_reference_ready && SeesMaterial(cue)) {
      cue.distance = MaterialDistance(cue.intensity, cue.intensity_error);
      cue.evidence[2] = rev.shape(cue.distance, mc.distance_threshold, mc.distance_softness);
    }
    float logit = 0.f;
    for (int i = 0; i < 3; ++i) {
      if (std::isnan(cue.evidence[i])) continue;
      logit += weights[i] * cue.evidence[i];
      if (cue.evidence[i] > threshold) ++*counts[i];
    }
    if (logit > threshold) ++r->obstacle_cells;
    grid.cells[c] = Logistic(prior + logit);
    if (!cfg.inspection_layers) continue;
    layers.spread[c] = cue.spread;
    layers.surface_variation[c] = cue.variation;
    layers.slope_deg[c] = cue.slope_deg;
    layers.intensity[c] = cue.intensity;
    layers.material_distance[c] = cue.distance;
    float* const probability[3] = {&layers.height[c], &layers.curvature[c], &layers.material[c]};
    for (int i = 0; i < 3; ++i) {
      if (!std::isnan(cue.evidence[i])) *probability[i] = Logistic(prior + cue.evidence[i]);
    }
  }
}

float ObstacleGridBuilder::MaterialDistance(float intensity, float error) const {
  // The kernel level that covers kernel_sigma and the cell's own error in quadrature
  // (rounded up), then linear interpolation between bin centres.
  const float sigma0 = config_.material.kernel_sigma;
  const float needed = std::sqrt(sigma0 * sigma0 + error * error) / sigma0;
  const int level =
      std::clamp(static_cast<int>(std::ceil(std::log(needed) / std::log(kKernelStep) - 1e-4f)), 0,
                 kKernelLevels - 1);
  const float* lut = &distance_lut_[static_cast<std::size_t>(level) * kBins];
  const float u = std::log(std::max(intensity, 1.f)) / kBinWidth - 0.5f;
  const float clamped = std::clamp(u, 0.f, static_cast<float>(kBins - 1));
  const int b0 = std::min(static_cast<int>(clamped), kBins - 2);
  const float w = clamped - static_cast<float>(b0);
  return (1.f - w) * lut[b0] + w * lut[b0 + 1];
}

ObstacleGridResult BuildObstacleGrid(std::span<const msgs::Point> cloud,
                                     const ObstacleGridConfig& config) {
  return ObstacleGridBuilder(config).Build(cloud);
}

}  // namespace navgraph::perception
