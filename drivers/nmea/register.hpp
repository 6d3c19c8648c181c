#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::nmea {

// Registers gnss.nmea_source (live: tcp://, tcp-listen://, udp://, or a file) and
// gnss.nmea_file_source (replay of a log file: never drops)
// (the list in register.cpp; a live kind and its replay twin *_file_source are one type).
void RegisterGnssNodes(engine::Registry& registry);

}  // namespace navgraph::nmea
