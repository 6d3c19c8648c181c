#pragma once

namespace navgraph::engine {
class Registry;
}

namespace navgraph::nmea {

// Registers gnss.nmea_source (live: tcp://, tcp-listen://, udp://, or a file) and
// gnss.nmea_file_source (replay of a log file: never drops): each of the functions below
// (register.cpp).
void RegisterGnssNodes(engine::Registry& registry);

// One per node type, each defined in the adapter file named after the kind; a live kind
// and its replay twin (*_file_source) are one type.
void RegisterNmeaSourceNode(engine::Registry& registry);  // gnss.nmea_source, _file_source

}  // namespace navgraph::nmea
