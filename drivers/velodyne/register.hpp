#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::velodyne {

// Registers velodyne.pcap_source, velodyne.udp_source, velodyne.decoder and
// velodyne.pcap_sink: each of the functions below (register.cpp).
void RegisterVelodyneNodes(engine::Registry& registry);

// One per node type, each defined in the adapter file named after the kind.
void RegisterPcapSourceNode(engine::Registry& registry);  // velodyne.pcap_source
void RegisterUdpSourceNode(engine::Registry& registry);   // velodyne.udp_source
void RegisterDecoderNode(engine::Registry& registry);     // velodyne.decoder
void RegisterPcapSinkNode(engine::Registry& registry);    // velodyne.pcap_sink

}  // namespace navgraph::velodyne
