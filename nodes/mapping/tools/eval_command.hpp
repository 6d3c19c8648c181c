#pragma once

// `navgraph eval`: scores a mapping run's outputs (map, optimised trajectory) against the
// simulator's ground truth — ATE/RPE, map-to-surface error, pedestrian points left in the
// map (paper Sec. 5; docs/mapping-eval.md).

#include <string>
#include <vector>

#include "navgraph/cli/command.hpp"

namespace navgraph::cli {

struct EvalArgs {
  std::string run_dir;  // the mapping run: map.pcd|map.ply|map_tiles/, trajectory.tum
  // The simulator's --out (ground_truth/, summary.json); several for a merged map of several
  // runs (navgraph merge), which must not overlap in time and share one world.
  std::vector<std::string> truth_dirs;
  std::string map;                   // "" = RUN/map.pcd, RUN/map.ply or RUN/map_tiles/
  bool no_map = false;               // trajectory metrics only
  std::string trajectory;            // "" = RUN/trajectory.tum
  std::string truth_frame = "base";  // base (trajectory.tum), lidar (lidar.tum) or auto
  std::string scenario;              // "" = the file named in TRUTH/summary.json
  std::string align = "none";
  double max_time_difference = 0.01;  // [s]
  float off_surface = 1.0f;           // [m]
  std::string report;                 // "" = RUN/eval.json
  std::string png;                    // "" = none
  bool quiet = false;
};

// Exit codes as the CLI's: 0 ok, 1 failed, 2 usage/input errors, 4 output failed.
int RunEval(const EvalArgs& args);

// The `eval` verb (registered by the domain).
cli::CommandSpec EvalCommand();

}  // namespace navgraph::cli
