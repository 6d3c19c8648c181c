#pragma once

namespace navgraph::engine {
class Registry;
}
namespace navgraph::cli {
class CommandRegistry;
}

namespace navgraph::sim {

// drivers.sim: the simulator as a source node (an in-process simulation).
void RegisterSimNodes(engine::Registry& registry);

// Registers the simulator's verb: sim (sim/tools/).
void RegisterSimCommands(cli::CommandRegistry& commands);

}  // namespace navgraph::sim
