#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::localization {

// Registers localization.* node types.
void RegisterLocalizationNodes(engine::Registry& registry);

}  // namespace navgraph::localization
