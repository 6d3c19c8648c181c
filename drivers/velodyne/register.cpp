#include "velodyne/register.hpp"

#include "navgraph/engine/node_list.hpp"

// The velodyne node types, one line each (navgraph/engine/node_list.hpp).
#define NAVGRAPH_VELODYNE_NODES(X)                               \
  X(PcapSource) /* velodyne.pcap_source: pcap_source_node.cpp */ \
  X(UdpSource)  /* velodyne.udp_source: udp_source_node.cpp */   \
  X(Decoder)    /* velodyne.decoder: decoder_node.cpp */         \
  X(PcapSink)   /* velodyne.pcap_sink: pcap_sink_node.cpp */

namespace navgraph::velodyne {

NAVGRAPH_VELODYNE_NODES(NAVGRAPH_DECLARE_NODE)

void RegisterVelodyneNodes(engine::Registry& registry) {
  NAVGRAPH_VELODYNE_NODES(NAVGRAPH_REGISTER_NODE)
}

}  // namespace navgraph::velodyne
