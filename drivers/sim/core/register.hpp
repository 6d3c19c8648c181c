#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::sim {

// drivers.sim: the simulator as a source node (an in-process simulation).
void RegisterSimNodes(engine::Registry& registry);

}  // namespace navgraph::sim
