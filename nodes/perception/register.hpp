#pragma once

namespace navgraph::engine {
class Registry;
}
namespace navgraph::cli {
class CommandRegistry;
}

namespace navgraph::perception {

// Registers perception.* node types: each of the functions below (register.cpp).
void RegisterPerceptionNodes(engine::Registry& registry);

// One per node type, each defined in the adapter file named after the kind.
void RegisterGroundRemovalNode(engine::Registry& registry);  // perception.ground_removal
void RegisterClusterNode(engine::Registry& registry);        // perception.cluster
void RegisterSvmNode(engine::Registry& registry);            // perception.svm
void RegisterTrackerNode(engine::Registry& registry);        // perception.tracker
void RegisterHumanRemoverNode(engine::Registry& registry);   // perception.human_remover
void RegisterSnapshotNode(engine::Registry& registry);       // perception.snapshot
void RegisterObstacleGridNode(engine::Registry& registry);   // perception.obstacle_grid

// Registers the perception verbs: train-svm (perception/tools/).
void RegisterPerceptionCommands(cli::CommandRegistry& commands);

}  // namespace navgraph::perception
