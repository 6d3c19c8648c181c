#pragma once

// Routes along the streets of a world description, for the simulated robot to follow:
// shortest paths on the road graph through waypoints, kept to the right of the centerline,
// with rounded corners a vehicle with curvature limit 1 /m can drive.

#include <Eigen/Core>
#include <limits>
#include <span>
#include <vector>

#include "sim/world/world.hpp"

namespace navgraph::sim {

struct RouteOptions {
  // [m] to the right of the centerline (negative: left). NaN = by road: the centre of the
  // rightmost lane on roads of 3 or more lanes (and one-way roads of 2 or more), a sixth of
  // a lane right of the centre on two-lane streets (clear of cars parked at the kerb), the
  // centerline on single-lane roads.
  double lateral_offset = std::numeric_limits<double>::quiet_NaN();
  double join_tolerance = 0.5;  // [m] centerline vertices this close are one graph vertex
  double snap_distance = 30.0;  // [m] a waypoint farther than this from every road is an error
  double corner_radius = 5.0;   // [m] turns are arcs of this radius, smaller where the
                                // streets' segments are too short (see min_radius)
  double min_radius = 2.0;      // [m] the radius a corner is not shrunk below unless its
                                // segments leave no room
  double uturn_radius = 1.5;    // [m] arcs of the U-turns (a "bulb" turn) at reversals
  double spacing = 1.0;         // [m] largest distance between consecutive route points
  bool respect_oneway = false;  // forbid driving one-way roads backwards
};

// The route through the waypoints (each snapped to the nearest point of a road
// centerline): shortest paths on the road graph (Dijkstra; vertices of centerlines joined
// within join_tolerance, edges the centerline segments) between consecutive waypoints,
// offset to the right, corners rounded, densified to `spacing`. Throws
// std::invalid_argument naming the waypoint when it is farther than snap_distance from
// every road or when no path joins it to the next one, and for bad options.
std::vector<Eigen::Vector2d> StreetRoute(const WorldDescription& world,
                                         std::span<const Eigen::Vector2d> waypoints,
                                         const RouteOptions& options = {});

// A route of about target_length [m] around a rectangular circuit of blocks of a grid city
// (the procedural city) that drives its first street again at the end: a loop that
// revisits a street it already drove, for loop closure (the paper's Sec. 5). Clockwise,
// with RouteOptions' defaults. Throws std::invalid_argument when the world has no
// rectangular circuit of straight streets.
std::vector<Eigen::Vector2d> DefaultCityRoute(const WorldDescription& city,
                                              double target_length = 1500.0);

}  // namespace navgraph::sim
