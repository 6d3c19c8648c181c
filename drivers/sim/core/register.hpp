#pragma once

namespace navgraph::engine {
class Registry;
}
namespace navgraph::cli {
class CommandRegistry;
}

namespace navgraph::sim {

// Registers the simulator's node types: each of the functions below (register.cpp).
void RegisterSimNodes(engine::Registry& registry);

// One per node type, each defined in the adapter file named after the kind.
void RegisterSimNode(engine::Registry& registry);  // drivers.sim: an in-process simulation

// Registers the simulator's verb: sim (sim/tools/).
void RegisterSimCommands(cli::CommandRegistry& commands);

}  // namespace navgraph::sim
