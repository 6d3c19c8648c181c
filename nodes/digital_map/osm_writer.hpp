#pragma once

// A digital map written as an OpenStreetMap XML file, as a robot would download it: each
// building a closed way tagged building=yes (a multipolygon relation when it has a
// courtyard), each street a way tagged highway=*, name=*, oneway=yes, every vertex a node
// at 7 decimals (OSM's own precision, ≈ 1 cm), with <bounds>. ReadOsmFile and
// LoadDigitalMap read it back. The simulator writes one per world (digital_map.osm).

#include <string>

#include "digital_map/digital_map.hpp"

namespace navgraph::digital_map {

// The OSM XML text of `map`, in its frame (map.origin); ids count from 1 per kind, in map
// order, so the same map gives the same bytes. Throws std::runtime_error when the frame
// cannot invert a point.
std::string ToOsmXml(const DigitalMap& map);

// Writes ToOsmXml(map) to `path` whole or not at all (base::WriteFileAtomically); throws
// std::runtime_error naming the path when it cannot.
void WriteOsmFile(const DigitalMap& map, const std::string& path);

}  // namespace navgraph::digital_map
