#include "perception/register.hpp"

namespace navgraph::perception {

void RegisterPerceptionNodes(engine::Registry& registry) {
  RegisterGroundRemovalNode(registry);
  RegisterClusterNode(registry);
  RegisterSvmNode(registry);
  RegisterTrackerNode(registry);
  RegisterHumanRemoverNode(registry);
  RegisterSnapshotNode(registry);
  RegisterObstacleGridNode(registry);
}

}  // namespace navgraph::perception
