#include "odometry/register.hpp"

namespace navgraph::odometry {

void RegisterOdometryNodes(engine::Registry& registry) {
  RegisterWheelSourceNode(registry);
  RegisterImuSourceNode(registry);
}

}  // namespace navgraph::odometry
