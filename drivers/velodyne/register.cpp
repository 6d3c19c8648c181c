#include "velodyne/register.hpp"

namespace navgraph::velodyne {

void RegisterVelodyneNodes(engine::Registry& registry) {
  RegisterPcapSourceNode(registry);
  RegisterUdpSourceNode(registry);
  RegisterDecoderNode(registry);
  RegisterPcapSinkNode(registry);
}

}  // namespace navgraph::velodyne
