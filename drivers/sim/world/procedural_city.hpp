#pragma once

// A procedural city: the simulator's embedded default world (no files outside the repo).
//
// Streets on a jittered grid (block sizes drawn per row and column, intersections moved a
// little so that streets are not perfectly straight), one north–south and one east–west
// avenue, residential streets in between and around the edge; blocks filled with
// buildings of varied footprints (rectangles, L- and U-shapes, courtyard buildings, towers)
// separated by gaps and alleys; a park over two blocks (the street between them removed, so
// the network has T-junctions), one or two paved squares, and a row of buildings outside
// the perimeter streets. Every street meets the others at shared centerline vertices, so
// the road network is connected. Deterministic in the seed (own uniform draws on
// std::mt19937_64). Props are placed separately (props.hpp).

#include <cstdint>
#include <string>

#include "sim/world/world.hpp"

namespace navgraph::sim {

struct CityConfig {
  uint64_t seed = 1;                     // all random draws
  std::string name = "procedural city";  // WorldDescription::name
  int blocks_x = 5;                      // blocks west–east, ≥ 2
  int blocks_y = 4;                      // blocks south–north, ≥ 2
  double block_min = 60.0;               // [m] street centre to street centre, smallest
  double block_max = 110.0;              // [m] largest
  double intersection_jitter = 2.5;      // [m] max shift of an interior intersection per axis

  int avenue_lanes = 4;             // lanes of the two avenues (kPrimary N–S, kSecondary E–W)
  double avenue_lane_width = 3.25;  // [m]
  int street_lanes = 2;             // lanes of the residential streets
  double street_lane_width = 3.0;   // [m]
  double sidewalk_min = 2.0;        // [m] sidewalk width, drawn per road
  double sidewalk_max = 4.0;        // [m]
  double kerb_min = 0.10;           // [m] kerb height, drawn per road
  double kerb_max = 0.15;           // [m]
  double crossing_width = 3.5;      // [m] along the road
  double crossing_setback = 1.0;    // [m] from the other road's carriageway edge

  double height_min = 6.0;         // [m] building height
  double height_max = 40.0;        // [m]
  double tower_share = 0.05;       // share of buildings that are towers
  double tower_height_max = 90.0;  // [m] towers: height_max .. tower_height_max
  double setback_max = 2.0;        // [m] building front from the sidewalk edge, 0 .. this
  double lot_min = 12.0;           // [m] smallest lot side
  double lot_max = 40.0;           // [m] lots are split until both sides are below this
  double alley_share = 0.3;        // share of lot splits that leave an alley (else a 1–2 m gap)
  double alley_width_max = 6.0;    // [m] alleys are 3 .. this wide
  double courtyard_block_share = 0.15;  // share of big blocks built as one courtyard block

  bool park = true;          // a park (lawns, gravel paths)
  int squares = 2;           // paved squares, 0–2
  double edge_depth = 26.0;  // [m] row of buildings outside the perimeter streets; 0 = none
  double margin = 12.0;      // [m] bare ground around everything, to the bounds

  double latitude = 35.6812;    // [deg] WGS84 of the local origin (the city centre)
  double longitude = 139.7671;  // [deg]
};

// "" if the config is valid, else a message naming the field, its value and the violated
// constraint ("blocks_x = 1. Violated constraint: blocks_x >= 2").
std::string Validate(const CityConfig& config);

// The city, centred on the local origin. Instance ids: roads first, then buildings, areas
// and crossings, all from 1. Throws std::invalid_argument with Validate's message.
WorldDescription GenerateCity(const CityConfig& config);

}  // namespace navgraph::sim
