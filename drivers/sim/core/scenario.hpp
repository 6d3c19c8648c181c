#pragma once

// Scenario files (docs/simulator.md, "Scenarios"): YAML, one section per part of the
// simulation, every key optional (the defaults are the Config structs'), unknown keys
// and wrong types reported as FILE:LINE:COL: section.key: message, all at once.
//
//   navgraph_scenario: 1
//   name: default
//   start_time: 2026-06-01T09:00:00Z
//   duration: 0                 # [s]; 0 = until the robot stops at the end of the route
//   world:
//     procedural: {seed: 7, blocks_x: 6, blocks_y: 5}
//     # osm: {file: "${data}/osm/monaco-latest.osm.pbf", bbox: [43.736, 7.418, 43.742, 7.426]}
//     props: {seed: 3}          # or props: false
//     mesh: {ground_cell: 0.2}
//   route: {auto: {length: 1500}}    # or {waypoints: [[x, y], ...]} or {path: [[x, y], ...]}
//   robot: {limits: {...}, follower: {...}}
//   crowd: {seed: 11, pedestrians: 40, moving_cars: 4}   # or crowd: false
//   lidar: {seed: 1, range_noise: 0.02, mount: [0.3, 0, 1.5]}
//   wheels: {...}  gyro: {...}  gnss: {...}  ground_truth: {...}
//
// Strings may use ${scenario_dir} (the file's directory), ${data} (the shared data
// directory given by the caller) and the caller's variables.

#include <map>
#include <string>

#include "sim/core/simulator.hpp"

namespace navgraph::sim {

// Throws std::runtime_error with every problem found, one per line.
Scenario LoadScenario(const std::string& path,
                      const std::map<std::string, std::string>& variables = {});
Scenario ParseScenario(const std::string& text, const std::string& file,
                       const std::map<std::string, std::string>& variables = {});

// "2026-06-01T09:00:00Z" (or with .fff and +hh:mm) -> ns since the epoch; throws
// std::invalid_argument.
int64_t ParseUtc(const std::string& text);

}  // namespace navgraph::sim
