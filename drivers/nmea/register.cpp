#include "nmea/register.hpp"

namespace navgraph::nmea {

void RegisterGnssNodes(engine::Registry& registry) { RegisterNmeaSourceNode(registry); }

}  // namespace navgraph::nmea
