#include "sim/core/register.hpp"

namespace navgraph::sim {

void RegisterSimNodes(engine::Registry& registry) { RegisterSimNode(registry); }

}  // namespace navgraph::sim
