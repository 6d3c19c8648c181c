#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::velodyne {

// Registers velodyne.pcap_source, velodyne.udp_source, velodyne.decoder and
// velodyne.pcap_sink (the list in register.cpp).
void RegisterVelodyneNodes(engine::Registry& registry);

}  // namespace navgraph::velodyne
