#include "register_all.hpp"

#include "io/register.hpp"
#include "localization/register.hpp"
#include "perception/register.hpp"

namespace navgraph {

void RegisterAllNodes(engine::Registry& registry) {
  io::RegisterIoNodes(registry);
  perception::RegisterPerceptionNodes(registry);
  localization::RegisterLocalizationNodes(registry);
}

}  // namespace navgraph
