#pragma once

namespace navgraph::engine {
class Registry;
}
namespace navgraph::cli {
class CommandRegistry;
}

namespace navgraph::sim {

// Registers the simulator's node types (the list in register.cpp).
void RegisterSimNodes(engine::Registry& registry);

// Registers the simulator's verb: sim (sim/tools/).
void RegisterSimCommands(cli::CommandRegistry& commands);

}  // namespace navgraph::sim
