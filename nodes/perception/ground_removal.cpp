#include "perception/ground_removal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "navgraph/base/violation.hpp"

namespace navgraph::perception {
namespace {

constexpr uint32_t kUnclassified = std::numeric_limits<uint32_t>::max();
constexpr float kInf = std::numeric_limits<float>::infinity();

// Cells per side of the grid over [-max_range, max_range]; the last cell may reach past
// max_range when 2 * max_range is not a multiple of cell_size. Assumes a valid config.
uint32_t CellsPerSide(const GroundRemovalConfig& config) {
  const double n = std::ceil(2.0 * config.max_range / config.cell_size);
  return static_cast<uint32_t>(std::max(1.0, n));
}

}  // namespace

std::string Validate(const GroundRemovalConfig& config) {
  std::ostringstream out;
  // The negated comparisons also reject NaN.
  if (!(config.cell_size > 0.f)) {
    base::AddViolation(out, "cell_size", config.cell_size, "cell_size > 0");
  } else if (std::isinf(config.cell_size)) {
    base::AddViolation(out, "cell_size", config.cell_size, "cell_size is finite");
  }
  if (!(config.max_height_diff > 0.f)) {
    base::AddViolation(out, "max_height_diff", config.max_height_diff, "max_height_diff > 0");
  }
  if (!(config.max_range > 0.f)) {
    base::AddViolation(out, "max_range", config.max_range, "max_range > 0");
  } else if (std::isinf(config.max_range)) {
    base::AddViolation(out, "max_range", config.max_range, "max_range is finite");
  }
  if (std::isnan(config.ground_z_max)) {
    base::AddViolation(out, "ground_z_max", config.ground_z_max, "ground_z_max is not NaN");
  }
  if (!(config.point_tolerance >= 0.f) || std::isinf(config.point_tolerance)) {
    base::AddViolation(out, "point_tolerance", config.point_tolerance,
                       "0 <= point_tolerance < inf");
  }
  if (!(config.min_points_per_cell >= 1)) {
    base::AddViolation(out, "min_points_per_cell", config.min_points_per_cell,
                       "min_points_per_cell >= 1");
  }
  if (out.tellp() == 0) {
    const double cells_per_side = std::ceil(2.0 * config.max_range / config.cell_size);
    if (cells_per_side > kMaxGridCellsPerSide) {
      std::ostringstream both;
      both << config.max_range << ", cell_size = " << config.cell_size;
      base::AddViolation(out, "max_range", both.str(),
                         "2 * max_range / cell_size <= 4096 (kMaxGridCellsPerSide)");
    }
  }
  return out.str();
}

GroundRemover::GroundRemover(const GroundRemovalConfig& config) : config_(config) {
  if (const std::string error = Validate(config_); !error.empty()) {
    throw std::invalid_argument("GroundRemovalConfig: " + error);
  }
  cells_per_side_ = CellsPerSide(config_);
  cells_.assign(static_cast<std::size_t>(cells_per_side_) * cells_per_side_,
                Cell{kInf, -kInf, 0, 0, -kInf});
}

GroundRemovalResult GroundRemover::Remove(std::span<const msgs::Point> points) {
  GroundRemovalResult result;
  Remove(points, &result);
  return result;
}

void GroundRemover::Remove(std::span<const msgs::Point> points, GroundRemovalResult* result) {
  if (points.size() >= kUnclassified) {
    throw std::length_error("GroundRemover::Remove: more than 2^32 - 1 points");
  }
  const auto num_points = static_cast<uint32_t>(points.size());

  // Empty the cells of the previous scan (cheaper than refilling the whole grid).
  for (const uint32_t c : touched_) cells_[c] = Cell{kInf, -kInf, 0, 0, -kInf};
  touched_.clear();

  // All allocation happens before the grid is written, so touched_ always lists every
  // non-empty cell.
  point_cell_.resize(num_points);
  touched_.reserve(std::min<std::size_t>(num_points, cells_.size()));

  // Sec. 4.1, projection: one pass computes each point's cell and the cell's min and max z.
  const float range = config_.max_range;
  const float inv_cell = 1.f / config_.cell_size;
  const uint32_t last = cells_per_side_ - 1;
  std::size_t unclassified = 0;
  for (uint32_t i = 0; i < num_points; ++i) {
    const msgs::Point& p = points[i];
    // Written so that NaN coordinates fail the test too.
    if (!(std::abs(p.x) <= range && std::abs(p.y) <= range && std::isfinite(p.z))) {
      point_cell_[i] = kUnclassified;
      ++unclassified;
      continue;
    }
    // x + range >= 0 holds exactly in floating point because |x| <= range.
    const uint32_t ix = std::min(static_cast<uint32_t>((p.x + range) * inv_cell), last);
    const uint32_t iy = std::min(static_cast<uint32_t>((p.y + range) * inv_cell), last);
    const uint32_t c = iy * cells_per_side_ + ix;
    point_cell_[i] = c;
    Cell& cell = cells_[c];
    if (cell.count == 0) touched_.push_back(c);
    ++cell.count;
    cell.min_z = std::min(cell.min_z, p.z);
    cell.max_z = std::max(cell.max_z, p.z);
  }

  // Sec. 4.1, cell test: a cell is ground when its height spread is below the threshold.
  // ground_z_max and min_points_per_cell are this library's additions (see the config).
  const auto min_points = static_cast<uint32_t>(config_.min_points_per_cell);
  std::size_t ground_cells = 0;
  std::size_t ground_points = 0;
  for (const uint32_t c : touched_) {
    Cell& cell = cells_[c];
    const bool ground = cell.count >= min_points &&
                        cell.max_z - cell.min_z < config_.max_height_diff &&
                        cell.min_z <= config_.ground_z_max;
    cell.is_ground = ground ? 1u : 0u;
    if (ground) {
      ++ground_cells;
      ground_points += cell.count;
    }
  }

  // Optional refinement (this library's addition, see GroundRemovalConfig::point_tolerance):
  // an obstacle cell next to ground cells keeps its points at the neighbours' ground
  // level as ground, so that a wall's or a kerb's cell does not take the road with it.
  // ref_z is the height at or below which a point of the cell is ground; -inf = none.
  if (config_.point_tolerance > 0.f) {
    const int n = static_cast<int>(cells_per_side_);
    for (const uint32_t c : touched_) {
      Cell& cell = cells_[c];
      cell.ref_z = -kInf;
      if (cell.is_ground != 0) continue;
      const int ix = static_cast<int>(c % cells_per_side_);
      const int iy = static_cast<int>(c / cells_per_side_);
      float ref = -kInf;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = ix + dx, y = iy + dy;
          if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= n || y >= n) continue;
          const Cell& other = cells_[static_cast<std::size_t>(y) * cells_per_side_ + x];
          if (other.count != 0 && other.is_ground != 0) ref = std::max(ref, other.max_z);
        }
      }
      if (ref > -kInf && ref <= config_.ground_z_max) cell.ref_z = ref + config_.point_tolerance;
    }
    for (uint32_t i = 0; i < num_points; ++i) {
      const uint32_t c = point_cell_[i];
      if (c != kUnclassified && cells_[c].is_ground == 0 && points[i].z <= cells_[c].ref_z) {
        ++ground_points;
      }
    }
  }

  // Second pass: every point takes its cell's class; writing through raw pointers into
  // exactly sized vectors keeps the loop free of capacity checks.
  result->ground_indices.resize(ground_points);
  result->obstacle_indices.resize(num_points - ground_points);
  uint32_t* ground_out = result->ground_indices.data();
  uint32_t* obstacle_out = result->obstacle_indices.data();
  const bool refine = config_.point_tolerance > 0.f;
  for (uint32_t i = 0; i < num_points; ++i) {
    const uint32_t c = point_cell_[i];
    if (c != kUnclassified &&
        (cells_[c].is_ground != 0 || (refine && points[i].z <= cells_[c].ref_z))) {
      *ground_out++ = i;
    } else {
      *obstacle_out++ = i;
    }
  }

  result->ground_cells = ground_cells;
  result->obstacle_cells = touched_.size() - ground_cells;
  result->unclassified_points = unclassified;
}

GroundRemovalResult RemoveGround(std::span<const msgs::Point> points,
                                 const GroundRemovalConfig& config) {
  return GroundRemover(config).Remove(points);
}

GroundSplit SplitGround(std::span<const msgs::Point> points, const GroundRemovalConfig& config) {
  const GroundRemovalResult result = RemoveGround(points, config);
  GroundSplit split;
  split.ground.reserve(result.ground_indices.size());
  split.obstacles.reserve(result.obstacle_indices.size());
  for (const uint32_t i : result.ground_indices) split.ground.push_back(points[i]);
  for (const uint32_t i : result.obstacle_indices) split.obstacles.push_back(points[i]);
  return split;
}

}  // namespace navgraph::perception
