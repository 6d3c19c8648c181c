#include "mapping/register.hpp"

#include "navgraph/engine/node_list.hpp"

// The mapping node types, one line each (navgraph/engine/node_list.hpp).
#define NAVGRAPH_MAPPING_NODES(X) X(Mapper) /* mapping.mapper: mapper_node.cpp */

namespace navgraph::mapping {

NAVGRAPH_MAPPING_NODES(NAVGRAPH_DECLARE_NODE)

void RegisterMappingNodes(engine::Registry& registry) {
  NAVGRAPH_MAPPING_NODES(NAVGRAPH_REGISTER_NODE)
}

}  // namespace navgraph::mapping
