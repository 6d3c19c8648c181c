#pragma once

namespace navgraph::engine {
class Registry;
}
namespace navgraph::cli {
class CommandRegistry;
}

namespace navgraph::mapping {

// Registers mapping.* node types: each of the functions below (register.cpp).
void RegisterMappingNodes(engine::Registry& registry);

// One per node type, each defined in the adapter file named after the kind.
void RegisterMapperNode(engine::Registry& registry);  // mapping.mapper

// Registers the mapping verbs: eval, merge, optimize (mapping/tools/).
void RegisterMappingCommands(cli::CommandRegistry& commands);

}  // namespace navgraph::mapping
