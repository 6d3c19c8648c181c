#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::mapping {

// Registers mapping.* node types.
void RegisterMappingNodes(engine::Registry& registry);

}  // namespace navgraph::mapping
