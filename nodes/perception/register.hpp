#pragma once

namespace navgraph::engine {
class Registry;
}
namespace navgraph::cli {
class CommandRegistry;
}

namespace navgraph::perception {

// Registers perception.* node types (the list in register.cpp).
void RegisterPerceptionNodes(engine::Registry& registry);

// Registers the perception verbs: train-svm (perception/tools/).
void RegisterPerceptionCommands(cli::CommandRegistry& commands);

}  // namespace navgraph::perception
