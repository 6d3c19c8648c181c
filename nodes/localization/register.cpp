#include "localization/register.hpp"

namespace navgraph::localization {

void RegisterLocalizationNodes(engine::Registry& registry) {
  RegisterDeskewNode(registry);
  RegisterDeadReckoningNode(registry);
}

}  // namespace navgraph::localization
