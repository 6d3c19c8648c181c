#pragma once

namespace navgraph::engine {
class Registry;
}
namespace navgraph::cli {
class CommandRegistry;
}

namespace navgraph::perception {

// Registers perception.* node types.
void RegisterPerceptionNodes(engine::Registry& registry);
// perception.cluster, .svm, .tracker, .human_remover (called by RegisterPerceptionNodes).
void RegisterRecognitionNodes(engine::Registry& registry);
// perception.snapshot (called by RegisterPerceptionNodes).
void RegisterSnapshotNode(engine::Registry& registry);
// perception.obstacle_grid (called by RegisterPerceptionNodes).
void RegisterObstacleGridNode(engine::Registry& registry);

// Registers the perception verbs: train-svm (perception/tools/).
void RegisterPerceptionCommands(cli::CommandRegistry& commands);

}  // namespace navgraph::perception
