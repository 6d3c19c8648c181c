#include "mapping/register.hpp"

namespace navgraph::mapping {

void RegisterMappingNodes(engine::Registry& registry) { RegisterMapperNode(registry); }

}  // namespace navgraph::mapping
