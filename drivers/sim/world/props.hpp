#pragma once

// Street furniture for any world description (procedural or OpenStreetMap): trees and
// street lamps on the sidewalks near the kerb, bollards at the ends of crossings and at the
// entrances of squares, benches along park paths and in squares, cars parked at the kerb of
// residential streets, and trees in parks. Nothing is placed inside a building, on a
// crossing or over another prop (props already in the description count as obstacles).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/world/world.hpp"

namespace navgraph::sim {

struct PropConfig {
  uint64_t seed = 1;  // all random draws

  // Street trees on the sidewalks.
  double tree_spacing_min = 12.0;  // [m] between successive trees along a kerb
  double tree_spacing_max = 20.0;  // [m]
  double tree_gap_share = 0.2;     // share of tree positions left empty
  double tree_kerb_offset = 0.9;   // [m] trunk centre behind the kerb line
  double tree_height_min = 5.0;    // [m]
  double tree_height_max = 11.0;   // [m]
  double crown_radius_min = 1.5;   // [m] (shrunk to keep clear of buildings)
  double crown_radius_max = 3.0;   // [m]

  // Street lamps.
  double pole_spacing_min = 25.0;  // [m] along a kerb
  double pole_spacing_max = 35.0;  // [m]
  double pole_kerb_offset = 0.4;   // [m] behind the kerb line
  double pole_height_min = 6.0;    // [m]
  double pole_height_max = 9.0;    // [m]

  // Bollards, benches.
  bool crossing_bollards = true;  // two at each end of every crossing
  int square_bollards = 5;        // per entrance group at the edge midpoints of squares
  double bench_spacing = 18.0;    // [m] along park paths and square edges
  double bench_share = 0.6;       // share of bench positions used

  // Parked cars at the kerb of residential streets.
  double parked_car_share = 0.35;     // share of the eligible kerb length with cars
  double parked_car_kerb_gap = 0.2;   // [m] between the car's side and the kerb
  double parked_car_clearance = 6.0;  // [m] kept free beyond crossings and junctions
  double car_length_min = 4.0, car_length_max = 4.9;  // [m]
  double car_width_min = 1.7, car_width_max = 1.82;   // [m]
  double car_height_min = 1.4, car_height_max = 1.7;  // [m]

  // Park trees, on grass areas.
  double park_tree_spacing = 9.0;    // [m] smallest distance between park trees
  double park_tree_density = 0.004;  // trees per square metre of lawn (before rejection)
  int park_trees_max = 400;          // per area

  double min_gap = 0.3;  // [m] between the ground footprints of any two props
};

// "" if valid, else a message naming the field, its value and the violated constraint.
std::string Validate(const PropConfig& config);

// Appends props to world.props with fresh instance ids (above every id in the world).
// Trees and poles stand on the sidewalk (base_z = the road's kerb height), parked cars on
// the carriageway (base_z = 0, heading along the road, right-hand traffic), park trees on
// their area (base_z = its elevation). Deterministic in the seed. Throws
// std::invalid_argument with Validate's message.
void PlaceProps(WorldDescription& world, const PropConfig& config);

// The ground footprint of a prop's solid parts as a convex counter-clockwise ring (a
// 12-gon for trunks, poles and bollards; a rectangle for benches and cars).
std::vector<Eigen::Vector2d> PropFootprint(const Prop& prop);

}  // namespace navgraph::sim
