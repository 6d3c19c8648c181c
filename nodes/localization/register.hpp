#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::localization {

// Registers localization.* node types (the list in register.cpp).
void RegisterLocalizationNodes(engine::Registry& registry);

}  // namespace navgraph::localization
