#include "nmea/register.hpp"

#include "navgraph/engine/node_list.hpp"

// The nmea node types, one line each (navgraph/engine/node_list.hpp).
#define NAVGRAPH_GNSS_NODES(X) \
  X(NmeaSource) /* gnss.nmea_source, gnss.nmea_file_source: nmea_source_node.cpp */

namespace navgraph::nmea {

NAVGRAPH_GNSS_NODES(NAVGRAPH_DECLARE_NODE)

void RegisterGnssNodes(engine::Registry& registry) { NAVGRAPH_GNSS_NODES(NAVGRAPH_REGISTER_NODE) }

}  // namespace navgraph::nmea
