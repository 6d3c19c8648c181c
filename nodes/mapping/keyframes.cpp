#include "mapping/keyframes.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/violation.hpp"

namespace navgraph::mapping {

std::string Validate(const KeyframeConfig& c) {
  std::ostringstream out;
  if (!(c.min_distance > 0))
    base::AddViolation(out, "min_distance", c.min_distance, "min_distance > 0");
  if (!(c.min_rotation > 0))
    base::AddViolation(out, "min_rotation", c.min_rotation, "min_rotation > 0");
  if (!(c.max_interval >= 0))
    base::AddViolation(out, "max_interval", c.max_interval, "max_interval >= 0");
  return out.str();
}

KeyframeSelector::KeyframeSelector(const KeyframeConfig& config) : config_(config) {
  if (const auto error = Validate(config); !error.empty()) throw std::invalid_argument(error);
}

bool KeyframeSelector::Accept(int64_t stamp_ns, const Eigen::Isometry3d& pose) {
  bool accept = !has_last_;
  if (!accept) {
    const Eigen::Isometry3d delta = last_.inverse() * pose;
    const double distance = delta.translation().norm();
    const double angle = Eigen::AngleAxisd(delta.rotation()).angle();
    accept = distance >= config_.min_distance || angle >= config_.min_rotation;
    if (!accept && config_.max_interval > 0 && (distance > 1e-3 || angle > 1e-4)) {
      accept = double(stamp_ns - last_stamp_) * 1e-9 >= config_.max_interval;
    }
  }
  if (accept) {
    has_last_ = true;
    last_stamp_ = stamp_ns;
    last_ = pose;
  }
  return accept;
}

std::string Validate(const LoopCandidateConfig& c) {
  std::ostringstream out;
  if (!(c.search_radius > 0))
    base::AddViolation(out, "search_radius", c.search_radius, "search_radius > 0");
  if (!(c.min_travel >= 0)) base::AddViolation(out, "min_travel", c.min_travel, "min_travel >= 0");
  if (c.max_candidates < 1)
    base::AddViolation(out, "max_candidates", c.max_candidates, "max_candidates >= 1");
  if (!(c.min_spacing >= 0))
    base::AddViolation(out, "min_spacing", c.min_spacing, "min_spacing >= 0");
  return out.str();
}

std::vector<uint32_t> LoopCandidates(std::span<const KeyframePlace> keyframes, uint32_t query,
                                     const LoopCandidateConfig& config) {
  std::vector<uint32_t> out;
  if (query >= keyframes.size()) return out;
  const KeyframePlace& q = keyframes[query];
  const double r2 = config.search_radius * config.search_radius;
  std::vector<std::pair<double, uint32_t>> near;  // (squared distance, index)
  for (uint32_t i = 0; i < query; ++i) {
    if (q.travelled - keyframes[i].travelled < config.min_travel) continue;
    const double d2 = (keyframes[i].position - q.position).squaredNorm();
    if (d2 <= r2) near.emplace_back(d2, i);
  }
  std::sort(near.begin(), near.end());
  for (const auto& [d2, i] : near) {
    if (out.size() >= static_cast<size_t>(config.max_candidates)) break;
    const bool close_to_taken = std::any_of(out.begin(), out.end(), [&](uint32_t j) {
      return std::abs(keyframes[i].travelled - keyframes[j].travelled) < config.min_spacing;
    });
    if (!close_to_taken) out.push_back(i);
  }
  return out;
}

}  // namespace navgraph::mapping
