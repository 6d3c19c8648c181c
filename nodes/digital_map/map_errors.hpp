#pragma once

// How a downloaded map differs from the city it shows: each building drawn a little off
// (shifted, turned), its outline simplified, some buildings missing from the map (built
// since), some in the map but gone from the city (torn down). The simulator passes the
// truth of every world through this model to write the digital map the localizer reads;
// the removed buildings leave the simulated world, so that they exist only in the map.

#include <cstdint>
#include <string>
#include <vector>

#include "digital_map/digital_map.hpp"

namespace navgraph::digital_map {

struct MapErrorConfig {
  // Per-building offset, each axis N(0, σ²) [m].
  double offset_sigma = 0.0;
  // Per-building rotation about its centroid, N(0, σ²) [deg].
  double rotation_sigma_deg = 0.0;
  // Douglas–Peucker tolerance on every ring [m]; 0 keeps the outlines as they are.
  double simplify = 0.0;
  // Share of the world's buildings left out of the map [0, 1].
  double missing_share = 0.0;
  // Share of the map's buildings that are gone from the world [0, 1].
  double gone_share = 0.0;
  // The draws are a function of (seed, building index) only.
  uint64_t seed = 1;
};

// The two settings that ship: a map equal to the world, and one as wrong as a real
// download (offset σ 0.5 m, rotation σ 1°, simplification 0.5 m, 10 % missing, 5 % gone).
MapErrorConfig ExactMap();
MapErrorConfig RealisticMap();

// "" or one line per violated constraint.
std::string Validate(const MapErrorConfig& config);

struct MapWithErrors {
  DigitalMap map;  // what the robot downloads
  // Indices into the truth's buildings: left out of the map, and gone from the world
  // (in the map, not in the world). Disjoint, ascending.
  std::vector<size_t> missing;
  std::vector<size_t> gone;
};

// Applies the model to `truth` (the world's buildings and streets). Streets are kept as
// they are. Throws std::invalid_argument for an invalid config.
MapWithErrors ApplyMapErrors(const DigitalMap& truth, const MapErrorConfig& config);

// Douglas–Peucker on a closed ring (OpenCV's approxPolyDP); a ring that would fall below
// three vertices is kept as it is.
Ring SimplifyRing(const Ring& ring, double tolerance);

}  // namespace navgraph::digital_map
