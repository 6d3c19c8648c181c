#include "odometry/register.hpp"

#include "navgraph/engine/node_list.hpp"

// The odometry node types, one line each (navgraph/engine/node_list.hpp).
#define NAVGRAPH_ODOMETRY_NODES(X)                                                              \
  X(WheelSource) /* odometry.wheel_source, odometry.wheel_file_source: wheel_source_node.cpp */ \
  X(ImuSource)   /* imu.source, imu.file_source: imu_source_node.cpp */

namespace navgraph::odometry {

NAVGRAPH_ODOMETRY_NODES(NAVGRAPH_DECLARE_NODE)

void RegisterOdometryNodes(engine::Registry& registry) {
  NAVGRAPH_ODOMETRY_NODES(NAVGRAPH_REGISTER_NODE)
}

}  // namespace navgraph::odometry
