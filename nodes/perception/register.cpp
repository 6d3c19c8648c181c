#include "perception/register.hpp"

#include "navgraph/engine/node_list.hpp"

// The perception node types, one line each (navgraph/engine/node_list.hpp).
#define NAVGRAPH_PERCEPTION_NODES(X)                                        \
  X(GroundRemoval) /* perception.ground_removal: ground_removal_node.cpp */ \
  X(Cluster)       /* perception.cluster: cluster_node.cpp */               \
  X(Svm)           /* perception.svm: svm_node.cpp */                       \
  X(Tracker)       /* perception.tracker: tracker_node.cpp */               \
  X(HumanRemover)  /* perception.human_remover: human_remover_node.cpp */   \
  X(Snapshot)      /* perception.snapshot: snapshot_node.cpp */             \
  X(ObstacleGrid)  /* perception.obstacle_grid: obstacle_grid_node.cpp */

namespace navgraph::perception {

NAVGRAPH_PERCEPTION_NODES(NAVGRAPH_DECLARE_NODE)

void RegisterPerceptionNodes(engine::Registry& registry) {
  NAVGRAPH_PERCEPTION_NODES(NAVGRAPH_REGISTER_NODE)
}

}  // namespace navgraph::perception
