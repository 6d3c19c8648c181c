#include "io/register.hpp"

namespace navgraph::io {

void RegisterIoNodes(engine::Registry& registry) {
  RegisterCloudSourceNode(registry);
  RegisterCloudSinkNode(registry);
}

}  // namespace navgraph::io
