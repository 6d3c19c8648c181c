#pragma once

// Adapter support: what several perception.* adapters share (not API, and no algorithm
// includes it). The labels they write into msgs::Detection::label, and the sub-cloud of
// a list of point indices (ground removal's and the human remover's two outputs).

#include <cstdint>
#include <memory>
#include <span>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::perception {

inline constexpr uint16_t kUnknownLabel = static_cast<uint16_t>(msgs::PointLabel::kUnknown);
inline constexpr uint16_t kObstacleLabel = static_cast<uint16_t>(msgs::PointLabel::kObstacle);
inline constexpr uint16_t kPedestrianLabel = static_cast<uint16_t>(msgs::PointLabel::kPedestrian);

// The points of `cloud` at `indices`, in that order, under the cloud's header.
inline std::shared_ptr<msgs::PointCloud> SelectPoints(const msgs::PointCloud& cloud,
                                                      std::span<const uint32_t> indices) {
  auto out = std::make_shared<msgs::PointCloud>();
  out->header = cloud.header;
  out->points.reserve(indices.size());
  for (uint32_t i : indices) out->points.push_back(cloud.points[i]);
  return out;
}

}  // namespace navgraph::perception
