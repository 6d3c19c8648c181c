#include "perception/cluster_split.hpp"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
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

constexpr float kInf = std::numeric_limits<float>::infinity();
// Profiles longer than this many bins get wider bins (a 100 m wall at 0.05 m is 2000).
constexpr std::size_t kMaxBins = 1 << 14;
// Line refinements of a wall (step 2): the first fit is pulled toward a person in front of
// the wall; two refits on the band alone settle on the wall.
constexpr int kWallRefits = 2;
// The line refits of step 2 use at most about this many points of a wall.
constexpr std::size_t kWallSample = 2048;

void RequirePositive(std::ostringstream& out, const char* field, float value) {
  // The negated comparison also rejects NaN.
  if (!(value > 0.f) || std::isinf(value)) {
    base::AddViolation(out, field, value, (std::string(field) + " > 0 and finite").c_str());
  }
}

}  // namespace

std::string Validate(const ClusterSplitConfig& config) {
  std::ostringstream out;
  RequirePositive(out, "person_min_height", config.person_min_height);
  RequirePositive(out, "person_max_height", config.person_max_height);
  if (config.person_min_height > config.person_max_height) {
    std::ostringstream both;
    both << config.person_min_height << ", person_max_height = " << config.person_max_height;
    base::AddViolation(out, "person_min_height", both.str(),
                       "person_min_height <= person_max_height");
  }
  if (!(config.person_min_span >= 0.f) || config.person_min_span > config.person_max_height) {
    base::AddViolation(out, "person_min_span", config.person_min_span,
                       "0 <= person_min_span <= person_max_height");
  }
  RequirePositive(out, "person_max_length", config.person_max_length);
  if (!(config.person_min_length >= 0.f) || config.person_min_length > config.person_max_length) {
    base::AddViolation(out, "person_min_length", config.person_min_length,
                       "0 <= person_min_length <= person_max_length");
  }
  RequirePositive(out, "person_max_width", config.person_max_width);
  if (!(config.slice_margin >= 0.f) || std::isinf(config.slice_margin)) {
    base::AddViolation(out, "slice_margin", config.slice_margin, "slice_margin >= 0 and finite");
  }
  RequirePositive(out, "bin_width", config.bin_width);
  RequirePositive(out, "min_gap", config.min_gap);
  if (!(config.min_gap_angle >= 0.f) || std::isinf(config.min_gap_angle)) {
    base::AddViolation(out, "min_gap_angle", config.min_gap_angle, "min_gap_angle >= 0 and finite");
  }
  if (!(config.max_vertical_gap >= 0.f) || std::isinf(config.max_vertical_gap)) {
    base::AddViolation(out, "max_vertical_gap", config.max_vertical_gap,
                       "max_vertical_gap >= 0 and finite");
  }
  if (config.min_part_points < 1) {
    base::AddViolation(out, "min_part_points", config.min_part_points, "min_part_points >= 1");
  }
  RequirePositive(out, "min_wall_length", config.min_wall_length);
  RequirePositive(out, "wall_band", config.wall_band);
  if (!(config.min_wall_fraction >= 0.f && config.min_wall_fraction <= 1.f)) {
    base::AddViolation(out, "min_wall_fraction", config.min_wall_fraction,
                       "0 <= min_wall_fraction <= 1");
  }
  if (!(config.min_protrusion_offset >= config.wall_band) ||
      std::isinf(config.min_protrusion_offset)) {
    base::AddViolation(out, "min_protrusion_offset", config.min_protrusion_offset,
                       "wall_band <= min_protrusion_offset, finite");
  }
  return out.str();
}

ClusterSplitter::ClusterSplitter(const ClusterSplitConfig& config) : config_(config) {
  if (const std::string error = Validate(config_); !error.empty()) {
    throw std::invalid_argument("ClusterSplitConfig: " + error);
  }
}

SplitStats ClusterSplitter::Split(std::span<const msgs::Point> points, const Clusters& in,
                                  Clusters* out) {
  if (out == &in) throw std::invalid_argument("ClusterSplitter::Split: out must not be &in");
  out->clear();
  out->indices.reserve(in.indices.size());
  SplitStats stats;
  for (std::size_t k = 0; k < in.size(); ++k) {
    const std::span<const uint32_t> cluster = in[k];
    const std::size_t n = cluster.size();
    x_.resize(n);
    y_.resize(n);
    z_.resize(n);
    ring_.resize(n);
    bool finite = true;
    float lowest = kInf;
    double sum_x = 0.0, sum_y = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const uint32_t i = cluster[j];
      if (i >= points.size()) {
        throw std::out_of_range("ClusterSplitter::Split: cluster " + std::to_string(k) +
                                " holds point index " + std::to_string(i) + " of " +
                                std::to_string(points.size()));
      }
      const msgs::Point& p = points[i];
      finite = finite && std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
      x_[j] = p.x;
      y_[j] = p.y;
      z_[j] = p.z;
      ring_[j] = uint64_t{1} << std::min<uint16_t>(p.ring, 63);
      lowest = std::min(lowest, p.z);
      sum_x += p.x;
      sum_y += p.y;
    }
    if (!finite || n < 2 * static_cast<std::size_t>(config_.min_part_points)) {
      out->Add(cluster);
      continue;
    }
    for (float& z : z_) z -= lowest;
    // The rings' spacing at the cluster's range lowers the height a person's top must reach.
    const double range = std::hypot(sum_x, sum_y) / static_cast<double>(n);
    const auto spacing =
        static_cast<float>(range * std::tan(static_cast<double>(config_.ring_step)));
    min_height_ = std::clamp(config_.person_min_stature - 2.f * spacing, config_.person_min_span,
                             config_.person_min_height);
    min_span_ = config_.person_min_span;
    if (!NeedsExamination()) {
      out->Add(cluster);
      continue;
    }
    ++stats.examined;
    const uint32_t parts = SplitCluster();
    if (parts <= 1) {
      out->Add(cluster);
      continue;
    }
    ++stats.split;
    stats.parts += parts;

    // Parts by smallest index: number them in order of first appearance, then a counting
    // pass keeps each part's indices in the cluster's (ascending) order.
    part_rank_.assign(parts, std::numeric_limits<uint32_t>::max());
    part_offsets_.assign(parts + 1, 0);
    uint32_t next = 0;
    for (std::size_t j = 0; j < n; ++j) {
      uint32_t& rank = part_rank_[part_[j]];
      if (rank == std::numeric_limits<uint32_t>::max()) rank = next++;
      ++part_offsets_[rank + 1];
    }
    for (uint32_t r = 0; r < parts; ++r) part_offsets_[r + 1] += part_offsets_[r];
    part_indices_.resize(n);
    for (std::size_t j = 0; j < n; ++j) {
      part_indices_[part_offsets_[part_rank_[part_[j]]]++] = cluster[j];
    }
    // part_offsets_[r] now holds the end of part r.
    uint32_t begin = 0;
    for (uint32_t r = 0; r < parts; ++r) {
      out->Add({part_indices_.data() + begin, part_indices_.data() + part_offsets_[r]});
      begin = part_offsets_[r];
    }
  }
  return stats;
}

bool ClusterSplitter::NeedsExamination() {
  const float top = *std::max_element(z_.begin(), z_.end());
  if (top < min_height_) return false;               // holds no person
  if (top > config_.person_max_height) return true;  // taller than one
  // The x–y bounding box along the principal axes.
  all_.resize(x_.size());
  for (uint32_t j = 0; j < all_.size(); ++j) all_[j] = j;
  const Axis axis = PrincipalAxis(all_);
  Segment box;
  Measure(all_, axis, &box, false);
  return box.s_max - box.s_min > std::min(config_.person_max_length, config_.group_min_length) ||
         box.t_max - box.t_min > config_.person_max_width;
}

ClusterSplitter::Axis ClusterSplitter::PrincipalAxis(std::span<const uint32_t> members) const {
  // Sec. 4.1's PCA, in x–y: the eigenvector of the largest eigenvalue of the covariance.
  double mx = 0.0, my = 0.0;
  for (const uint32_t j : members) {
    mx += x_[j];
    my += y_[j];
  }
  const double count = static_cast<double>(members.size());
  mx /= count;
  my /= count;
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  for (const uint32_t j : members) {
    const double dx = x_[j] - mx;
    const double dy = y_[j] - my;
    covariance(0, 0) += dx * dx;
    covariance(0, 1) += dx * dy;
    covariance(1, 1) += dy * dy;
  }
  covariance(1, 0) = covariance(0, 1);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver;
  solver.computeDirect(covariance);
  const Eigen::Vector2d u = solver.eigenvectors().col(1);  // eigenvalues ascending
  Axis axis;
  axis.cx = static_cast<float>(mx);
  axis.cy = static_cast<float>(my);
  const double norm = u.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) {
    axis.ux = 1.f;  // all points on one spot: any axis
    axis.uy = 0.f;
  } else {
    axis.ux = static_cast<float>(u.x() / norm);
    axis.uy = static_cast<float>(u.y() / norm);
  }
  return axis;
}

void ClusterSplitter::Measure(std::span<const uint32_t> members, const Axis& axis, Segment* segment,
                              bool classify) const {
  Segment m{kInf, -kInf, kInf, -kInf, -kInf, kInf, 0, 0, false};
  for (const uint32_t j : members) {
    const float dx = x_[j] - axis.cx;
    const float dy = y_[j] - axis.cy;
    const float s = dx * axis.ux + dy * axis.uy;
    const float t = dy * axis.ux - dx * axis.uy;
    m.s_min = std::min(m.s_min, s);
    m.s_max = std::max(m.s_max, s);
    m.t_min = std::min(m.t_min, t);
    m.t_max = std::max(m.t_max, t);
    m.top = std::max(m.top, z_[j]);
    m.bottom = std::min(m.bottom, z_[j]);
    m.rings |= ring_[j];
  }
  m.count = static_cast<uint32_t>(members.size());
  m.person = classify && PersonLike(m, axis);
  *segment = m;
}

bool ClusterSplitter::PersonLike(const Segment& segment, const Axis& axis) const {
  const bool shape =
      segment.count >= config_.min_part_points &&
      segment.s_max - segment.s_min >= config_.person_min_length &&
      segment.s_max - segment.s_min <= config_.person_max_length &&
      segment.t_max - segment.t_min <= config_.person_max_width && segment.top >= min_height_ &&
      segment.top <= config_.person_max_height && segment.top - segment.bottom >= min_span_ &&
      static_cast<uint32_t>(std::popcount(segment.rings)) >= config_.person_min_rings;
  if (!shape) return false;
  // Nothing of the cluster continues above it within max_vertical_gap: a pole or a trunk
  // whose slice happens to end below person_max_height has its next rings above the slice,
  // a person under a tree's crown has a clear space above the head.
  constexpr float kMargin = 0.05f;  // [m] around the footprint
  for (const uint32_t j : above_) {
    if (z_[j] > segment.top + config_.max_vertical_gap) continue;
    const float dx = x_[j] - axis.cx;
    const float dy = y_[j] - axis.cy;
    const float s = dx * axis.ux + dy * axis.uy;
    const float t = dy * axis.ux - dx * axis.uy;
    if (s >= segment.s_min - kMargin && s <= segment.s_max + kMargin &&
        t >= segment.t_min - kMargin && t <= segment.t_max + kMargin) {
      return false;
    }
  }
  return true;
}

bool ClusterSplitter::Significant(const Segment& segment) const {
  // Standing on something: a tree's crown dipping into the slice in front of its trunk is
  // no object of its own.
  return segment.count >= config_.min_part_points && segment.top >= min_height_ &&
         segment.bottom <= min_height_;
}

uint32_t ClusterSplitter::SplitCluster() {
  const std::size_t n = x_.size();
  const float slice_top = config_.person_max_height + config_.slice_margin;
  slice_.clear();
  above_.clear();
  for (uint32_t j = 0; j < n; ++j) (z_[j] <= slice_top ? slice_ : above_).push_back(j);
  part_.assign(n, 0);
  if (slice_.size() < 2 * static_cast<std::size_t>(config_.min_part_points)) return 1;

  // Step 1: the profile along the slice's principal axis; one part per kept segment.
  const Axis axis = PrincipalAxis(slice_);
  const std::size_t num_segments = ProfileSplit(slice_, axis);
  for (std::size_t m = 0; m < slice_.size(); ++m) part_[slice_[m]] = segment_[m];
  top_segments_ = segments_;
  auto next_part = static_cast<uint32_t>(num_segments);

  // Step 2: person-like protrusions of the wall-like segments.
  for (uint32_t g = 0; g < top_segments_.size(); ++g) {
    const Segment& segment = top_segments_[g];
    if (segment.person || segment.s_max - segment.s_min < config_.min_wall_length) continue;
    wall_.clear();
    for (const uint32_t j : slice_) {
      if (part_[j] == g) wall_.push_back(j);
    }
    WallSplit(wall_, &next_part);
  }

  // Points above the slice join the nearest segment along the axis that is not person-like
  // (any segment when all are).
  const bool any_other = std::any_of(top_segments_.begin(), top_segments_.end(),
                                     [](const Segment& s) { return !s.person; });
  for (const uint32_t j : above_) {
    const float s = (x_[j] - axis.cx) * axis.ux + (y_[j] - axis.cy) * axis.uy;
    uint32_t best = 0;
    float best_distance = kInf;
    for (uint32_t g = 0; g < top_segments_.size(); ++g) {
      const Segment& segment = top_segments_[g];
      if (any_other && segment.person) continue;
      const float distance = std::max({segment.s_min - s, s - segment.s_max, 0.f});
      if (distance < best_distance) {
        best_distance = distance;
        best = g;
      }
    }
    part_[j] = best;
  }

  // Compact the part numbers (a wall whose every point became a protrusion leaves none).
  part_rank_.assign(next_part, 0);
  for (const uint32_t p : part_) part_rank_[p] = 1;
  uint32_t parts = 0;
  for (uint32_t& rank : part_rank_) rank = rank != 0 ? parts++ : 0;
  for (uint32_t& p : part_) p = part_rank_[p];
  return parts;
}

std::size_t ClusterSplitter::BinOf(float s) const {
  return std::min(static_cast<std::size_t>((s - profile_s_min_) / profile_bin_), bins_.size() - 1);
}

std::size_t ClusterSplitter::ProfileSplit(std::span<const uint32_t> members, const Axis& axis) {
  // Position of each member along the axis; the bins.
  s_.resize(x_.size());
  float s_min = kInf, s_max = -kInf;
  for (const uint32_t j : members) {
    const float s = (x_[j] - axis.cx) * axis.ux + (y_[j] - axis.cy) * axis.uy;
    s_[j] = s;
    s_min = std::min(s_min, s);
    s_max = std::max(s_max, s);
  }
  float bin = config_.bin_width;
  std::size_t num_bins = static_cast<std::size_t>((s_max - s_min) / bin) + 1;
  if (num_bins > kMaxBins) {
    num_bins = kMaxBins;
    bin = (s_max - s_min) / static_cast<float>(kMaxBins - 1);
  }
  bins_.assign(num_bins, Bin{0, -kInf, kInf, -kInf, kInf, -kInf});
  profile_s_min_ = s_min;
  profile_bin_ = bin;
  // In a cluster of a group's size, points on the floor join their segment but fill no gap.
  float top = -kInf;
  for (const uint32_t j : members) top = std::max(top, z_[j]);
  const float floor = s_max - s_min <= config_.group_max_length && top <= config_.person_max_height
                          ? config_.floor_height
                          : -kInf;
  profile_floor_ = floor;
  for (const uint32_t j : members) {
    if (z_[j] <= floor) continue;
    Bin& b = bins_[BinOf(s_[j])];
    ++b.count;
    b.top = std::max(b.top, z_[j]);
    b.s_min = std::min(b.s_min, s_[j]);
    b.s_max = std::max(b.s_max, s_[j]);
  }

  // Candidate cuts. Gaps: min_gap or more between the last point before some empty bins
  // and the first after them, measured on the points rather than the bins.
  cuts_.clear();
  occluded_.clear();
  occupied_.clear();
  gaps_.clear();
  for (std::size_t b = 0; b < num_bins; ++b) {
    if (bins_[b].count > 0) occupied_.push_back(static_cast<uint32_t>(b));
  }
  for (std::size_t k = 1; k < occupied_.size(); ++k) {
    if (bins_[occupied_[k]].s_min - bins_[occupied_[k - 1]].s_max >= config_.min_gap) {
      gaps_.push_back(static_cast<uint32_t>(k));
    }
  }
  if (!gaps_.empty()) AddSeenThroughGaps(members, axis);
  return KeepCuts(members, axis);
}

void ClusterSplitter::AddSeenThroughGaps(std::span<const uint32_t> members, const Axis& axis) {
  // A gap is a cut when its two sides lie min_gap_angle apart in bearing seen from the
  // sensor: one can see through it. A surface at a grazing angle (a car's side) has gaps
  // along it between its columns of returns, but the surfaces behind fill every bearing.
  // Bearings: the tangent of the angle from the members' mean direction (no trigonometry
  // per point), or the angle itself when some member lies more than 84° away from it.
  bearing_.resize(x_.size());
  const float ref_sq = axis.cx * axis.cx + axis.cy * axis.cy;
  bool tangent = ref_sq > 0.f;
  for (std::size_t m = 0; tangent && m < members.size(); ++m) {
    const uint32_t j = members[m];
    const float dot = axis.cx * x_[j] + axis.cy * y_[j];
    // cos(angle) > 0.1
    tangent = dot > 0.f && dot * dot > 0.01f * ref_sq * (x_[j] * x_[j] + y_[j] * y_[j]);
  }
  for (const uint32_t j : members) {
    const float cross = axis.cx * y_[j] - axis.cy * x_[j];
    const float dot = axis.cx * x_[j] + axis.cy * y_[j];
    bearing_[j] = tangent ? cross / dot : std::atan2(cross, dot);
  }

  for (const uint32_t j : members) {
    if (z_[j] <= profile_floor_) continue;
    Bin& b = bins_[BinOf(s_[j])];
    b.bearing_min = std::min(b.bearing_min, bearing_[j]);
    b.bearing_max = std::max(b.bearing_max, bearing_[j]);
  }
  // Bearing intervals of all bins up to b (before_) and from b on (after_).
  const std::size_t num_bins = bins_.size();
  before_.resize(num_bins);
  after_.resize(num_bins);
  std::pair<float, float> bearings{kInf, -kInf};
  for (std::size_t k = 0; k < num_bins; ++k) {
    bearings = {std::min(bearings.first, bins_[k].bearing_min),
                std::max(bearings.second, bins_[k].bearing_max)};
    before_[k] = bearings;
  }
  bearings = {kInf, -kInf};
  for (std::size_t k = num_bins; k-- > 0;) {
    bearings = {std::min(bearings.first, bins_[k].bearing_min),
                std::max(bearings.second, bins_[k].bearing_max)};
    after_[k] = bearings;
  }
  auto angle = [&](float bearing) { return tangent ? std::atan(bearing) : bearing; };
  // The empty angle between the two sides of a cut, seen from the sensor (<= 0: they
  // overlap, one behind the other).
  auto see_through = [&](std::size_t last_before, std::size_t first_after) {
    const auto [l_min, l_max] = before_[last_before];
    const auto [r_min, r_max] = after_[first_after];
    return std::max(angle(r_min) - angle(l_max), angle(l_min) - angle(r_max));
  };

  for (const uint32_t k : gaps_) {
    const Bin& before = bins_[occupied_[k - 1]];
    const Bin& after = bins_[occupied_[k]];
    const float angle_gap = see_through(occupied_[k - 1], occupied_[k]);
    const bool seen_through = angle_gap >= config_.min_gap_angle;
    if (seen_through || -angle_gap >= config_.min_occlusion_angle) {
      cuts_.push_back(0.5f * (before.s_max + after.s_min));
      occluded_.push_back(seen_through ? 0 : 1);
    }
  }
}

std::size_t ClusterSplitter::KeepCuts(std::span<const uint32_t> members, const Axis& axis) {
  // Keep a cut when one side is person-like and the other an object of its own; drop the
  // others and look again, since merged segments are larger (and less person-like).
  segment_.resize(members.size());
  while (true) {
    const std::size_t num_segments = cuts_.size() + 1;
    segments_.assign(num_segments, Segment{kInf, -kInf, kInf, -kInf, -kInf, kInf, 0, 0, false});
    for (std::size_t m = 0; m < members.size(); ++m) {
      const uint32_t j = members[m];
      const auto g = static_cast<uint32_t>(std::upper_bound(cuts_.begin(), cuts_.end(), s_[j]) -
                                           cuts_.begin());
      segment_[m] = g;
      Segment& segment = segments_[g];
      const float t = (y_[j] - axis.cy) * axis.ux - (x_[j] - axis.cx) * axis.uy;
      segment.s_min = std::min(segment.s_min, s_[j]);
      segment.s_max = std::max(segment.s_max, s_[j]);
      segment.t_min = std::min(segment.t_min, t);
      segment.t_max = std::max(segment.t_max, t);
      segment.top = std::max(segment.top, z_[j]);
      segment.bottom = std::min(segment.bottom, z_[j]);
      segment.rings |= ring_[j];
      ++segment.count;
    }
    for (Segment& segment : segments_) segment.person = PersonLike(segment, axis);
    keep_.assign(cuts_.size(), 0);
    bool all_kept = true;
    for (std::size_t c = 0; c < cuts_.size(); ++c) {
      const Segment& left = segments_[c];
      const Segment& right = segments_[c + 1];
      // Behind one another, the person's top must reach person_min_height itself: a car's
      // bonnet seen end-on (0.85–0.97 m) lies in front of its roof.
      auto person = [&](const Segment& segment) {
        return segment.person && (occluded_[c] == 0 ||
                                  (segment.top >= config_.person_min_height &&
                                   segment.s_max - segment.s_min <= config_.occluded_max_length));
      };
      const bool kept =
          (person(left) && Significant(right)) || (person(right) && Significant(left));
      keep_[c] = kept ? 1 : 0;
      all_kept = all_kept && kept;
    }
    if (all_kept) return num_segments;
    std::size_t kept = 0;
    for (std::size_t c = 0; c < cuts_.size(); ++c) {
      if (keep_[c] == 0) continue;
      occluded_[kept] = occluded_[c];
      cuts_[kept++] = cuts_[c];
    }
    cuts_.resize(kept);
    occluded_.resize(kept);
  }
}

void ClusterSplitter::WallSplit(std::span<const uint32_t> members, uint32_t* next_part) {
  // The wall's line: PCA, then refits on the points near the densest band across it, on at
  // most kWallSample points (every k-th) so that a building's wall costs two passes.
  const std::size_t stride = (members.size() + kWallSample - 1) / kWallSample;
  sample_.clear();
  for (std::size_t m = 0; m < members.size(); m += stride) sample_.push_back(members[m]);
  Axis axis = PrincipalAxis(sample_);
  const float band = config_.wall_band;
  for (int refit = 0; refit < kWallRefits; ++refit) {
    // The densest band across the line: a histogram of half-band bins.
    float t_min = kInf, t_max = -kInf;
    offsets_.resize(sample_.size());
    for (std::size_t m = 0; m < sample_.size(); ++m) {
      const uint32_t j = sample_[m];
      offsets_[m] = (y_[j] - axis.cy) * axis.ux - (x_[j] - axis.cx) * axis.uy;
      t_min = std::min(t_min, offsets_[m]);
      t_max = std::max(t_max, offsets_[m]);
    }
    const float width = 0.5f * band;
    const std::size_t num_bins =
        std::min(static_cast<std::size_t>((t_max - t_min) / width) + 1, kMaxBins);
    counts_.assign(num_bins, 0);
    for (const float t : offsets_) {
      ++counts_[std::min(static_cast<std::size_t>((t - t_min) / width), num_bins - 1)];
    }
    const auto densest = static_cast<std::size_t>(std::max_element(counts_.begin(), counts_.end()) -
                                                  counts_.begin());
    const float mode = t_min + (static_cast<float>(densest) + 0.5f) * width;
    scratch_.clear();
    for (std::size_t m = 0; m < sample_.size(); ++m) {
      if (std::abs(offsets_[m] - mode) <= 2.f * band) scratch_.push_back(sample_[m]);
    }
    if (scratch_.size() < 2) return;
    axis = PrincipalAxis(scratch_);
  }

  // Is it a wall? Enough of the points within the band, over more than a person's length.
  // One pass over all members: offsets, positions along the wall, the band.
  offsets_.resize(members.size());
  s_.resize(x_.size());
  float band_s_min = kInf, band_s_max = -kInf;
  std::size_t in_band = 0;
  for (std::size_t m = 0; m < members.size(); ++m) {
    const uint32_t j = members[m];
    const float dx = x_[j] - axis.cx;
    const float dy = y_[j] - axis.cy;
    offsets_[m] = dy * axis.ux - dx * axis.uy;
    s_[j] = dx * axis.ux + dy * axis.uy;
    if (std::abs(offsets_[m]) <= band) {
      band_s_min = std::min(band_s_min, s_[j]);
      band_s_max = std::max(band_s_max, s_[j]);
      ++in_band;
    }
  }
  if (static_cast<float>(in_band) <
          config_.min_wall_fraction * static_cast<float>(members.size()) ||
      band_s_max - band_s_min < config_.min_wall_length) {
    return;
  }
  // The sensor's side of the line: where the origin lies.
  const float origin = axis.cx * axis.uy - axis.cy * axis.ux;  // offset of (0, 0)
  if (std::abs(origin) <= band) return;                        // sensor on the wall's line
  const float side = origin > 0.f ? 1.f : -1.f;

  // Protrusions on the sensor's side, grouped along the wall: consecutive ones (in order of
  // s) closer than min_gap share a group. Bins min_gap wide find the same groups without a
  // sort: within a bin points are closer than min_gap, and between occupied bins the gap is
  // measured on their extreme points.
  protrusions_.clear();
  float s_min = kInf, s_max = -kInf;
  for (std::size_t m = 0; m < members.size(); ++m) {
    const float offset = side * offsets_[m];
    if (offset <= band) continue;
    const uint32_t j = members[m];
    protrusions_.push_back({s_[j], offset, j});
    s_min = std::min(s_min, s_[j]);
    s_max = std::max(s_max, s_[j]);
  }
  if (protrusions_.size() < config_.min_part_points) return;
  float width = config_.min_gap;
  std::size_t num_bins = static_cast<std::size_t>((s_max - s_min) / width) + 1;
  if (num_bins > kMaxBins) {
    num_bins = kMaxBins;
    width = (s_max - s_min) / static_cast<float>(kMaxBins - 1);
  }
  bins_.assign(num_bins, Bin{0, -kInf, kInf, -kInf, kInf, -kInf});
  auto bin_of = [&](float s) {
    return std::min(static_cast<std::size_t>((s - s_min) / width), num_bins - 1);
  };
  for (const Protrusion& p : protrusions_) {
    Bin& b = bins_[bin_of(p.s)];
    ++b.count;
    b.s_min = std::min(b.s_min, p.s);
    b.s_max = std::max(b.s_max, p.s);
  }
  // Group number of each occupied bin.
  group_of_bin_.assign(num_bins, 0);
  uint32_t groups = 0;
  const Bin* previous = nullptr;
  for (std::size_t b = 0; b < num_bins; ++b) {
    if (bins_[b].count == 0) continue;
    if (previous != nullptr && bins_[b].s_min - previous->s_max >= config_.min_gap) ++groups;
    group_of_bin_[b] = groups;
    previous = &bins_[b];
  }
  ++groups;
  // Members of each group, by a counting sort.
  group_start_.assign(groups + 1, 0);
  for (const Protrusion& p : protrusions_) ++group_start_[group_of_bin_[bin_of(p.s)] + 1];
  for (uint32_t g = 0; g < groups; ++g) group_start_[g + 1] += group_start_[g];
  grouped_.resize(protrusions_.size());
  {
    cursor_ = group_start_;
    for (const Protrusion& p : protrusions_) grouped_[cursor_[group_of_bin_[bin_of(p.s)]]++] = p;
  }

  for (uint32_t g = 0; g < groups; ++g) {
    const uint32_t begin = group_start_[g];
    const uint32_t end = group_start_[g + 1];
    if (end - begin < config_.min_part_points) continue;
    group_.clear();
    group_offsets_.clear();
    for (uint32_t k = begin; k < end; ++k) {
      group_.push_back(grouped_[k].local);
      group_offsets_.push_back(grouped_[k].offset);
    }
    auto middle = group_offsets_.begin() + static_cast<std::ptrdiff_t>(group_offsets_.size() / 2);
    std::nth_element(group_offsets_.begin(), middle, group_offsets_.end());
    if (*middle < config_.min_protrusion_offset) continue;

    Segment group;
    Measure(group_, axis, &group);
    if (group.person) {
      for (const uint32_t j : group_) part_[j] = *next_part;
      ++*next_part;
    } else if (group.s_max - group.s_min > config_.person_max_length &&
               group_.size() >= 2 * static_cast<std::size_t>(config_.min_part_points)) {
      // People side by side in front of the wall: step 1 on the group alone; its
      // person-like segments become parts, the rest stays with the wall.
      const std::size_t num_segments = ProfileSplit(group_, PrincipalAxis(group_));
      if (num_segments < 2) continue;
      for (std::size_t k = 0; k < num_segments; ++k) {
        if (!segments_[k].person) continue;
        for (std::size_t m = 0; m < group_.size(); ++m) {
          if (segment_[m] == k) part_[group_[m]] = *next_part;
        }
        ++*next_part;
      }
    }
  }
}

}  // namespace navgraph::perception
