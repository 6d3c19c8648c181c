#include "localization/register.hpp"

#include "navgraph/engine/node_list.hpp"

// The localization node types, one line each (navgraph/engine/node_list.hpp).
#define NAVGRAPH_LOCALIZATION_NODES(X)                                        \
  X(Deskew)        /* localization.deskew: deskew_node.cpp */                 \
  X(DeadReckoning) /* localization.dead_reckoning: dead_reckoning_node.cpp */ \
  X(Localizer)     /* localization.localizer: localizer_node.cpp */

namespace navgraph::localization {

NAVGRAPH_LOCALIZATION_NODES(NAVGRAPH_DECLARE_NODE)

void RegisterLocalizationNodes(engine::Registry& registry) {
  NAVGRAPH_LOCALIZATION_NODES(NAVGRAPH_REGISTER_NODE)
}

}  // namespace navgraph::localization
