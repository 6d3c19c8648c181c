#include "sim/core/register.hpp"

#include "navgraph/engine/node_list.hpp"

// The sim node types, one line each (navgraph/engine/node_list.hpp).
#define NAVGRAPH_SIM_NODES(X) X(Sim) /* drivers.sim: sim_node.cpp */

namespace navgraph::sim {

NAVGRAPH_SIM_NODES(NAVGRAPH_DECLARE_NODE)

void RegisterSimNodes(engine::Registry& registry) { NAVGRAPH_SIM_NODES(NAVGRAPH_REGISTER_NODE) }

}  // namespace navgraph::sim
