#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::nmea {

// Registers gnss.nmea_source (live: tcp://, tcp-listen://, udp://, or a file) and
// gnss.nmea_file_source (replay of a log file: never drops).
void RegisterGnssNodes(engine::Registry& registry);

}  // namespace navgraph::nmea
