#pragma once

// The list of message types that travel on ports, each with the name a port shows
// (`navgraph nodes`, graph errors, the log's schema names). A new message type is
// declared in messages.hpp and named here, once; the engine knows types only through
// this list.

#include <string_view>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::msgs {

template <class T>
struct MessageTraits;  // specialised with `static constexpr std::string_view kName`

#define NAVGRAPH_MESSAGE_TYPE(T, NAME)              \
  template <>                                       \
  struct MessageTraits<T> {                         \
    static constexpr std::string_view kName = NAME; \
  }

NAVGRAPH_MESSAGE_TYPE(PointCloud, "PointCloud");
NAVGRAPH_MESSAGE_TYPE(RawPacket, "RawPacket");
NAVGRAPH_MESSAGE_TYPE(Imu, "Imu");
NAVGRAPH_MESSAGE_TYPE(WheelOdometry, "WheelOdometry");
NAVGRAPH_MESSAGE_TYPE(GnssFix, "GnssFix");
NAVGRAPH_MESSAGE_TYPE(PoseStamped, "PoseStamped");
NAVGRAPH_MESSAGE_TYPE(Path, "Path");
NAVGRAPH_MESSAGE_TYPE(Detections, "Detections");
NAVGRAPH_MESSAGE_TYPE(Grid2D, "Grid2D");
NAVGRAPH_MESSAGE_TYPE(PointLabels, "PointLabels");

}  // namespace navgraph::msgs
