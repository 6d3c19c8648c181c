#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::localization {

// Registers localization.* node types: each of the functions below (register.cpp).
void RegisterLocalizationNodes(engine::Registry& registry);

// One per node type, each defined in the adapter file named after the kind.
void RegisterDeskewNode(engine::Registry& registry);         // localization.deskew
void RegisterDeadReckoningNode(engine::Registry& registry);  // localization.dead_reckoning

}  // namespace navgraph::localization
