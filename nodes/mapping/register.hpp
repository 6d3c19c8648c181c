#pragma once

namespace navgraph::engine {
class Registry;
}
namespace navgraph::cli {
class CommandRegistry;
}

namespace navgraph::mapping {

// Registers mapping.* node types (the list in register.cpp).
void RegisterMappingNodes(engine::Registry& registry);

// Registers the mapping verbs: eval, merge, optimize (mapping/tools/).
void RegisterMappingCommands(cli::CommandRegistry& commands);

}  // namespace navgraph::mapping
