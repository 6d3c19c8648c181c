#pragma once

// `navgraph merge RUN... --out DIR`: one map from the partial maps of several mapping runs
// (paper Sec. 2.3, 6.2; nodes/mapping/merge.hpp, docs/mapping-merge.md).

#include <string>
#include <vector>

#include "navgraph/cli/command.hpp"

namespace navgraph::cli {

struct MergeArgs {
  std::vector<std::string> runs;  // mapping.mapper output directories; the first is the frame
  std::string out;
  bool no_global = false;  // the runs are in one frame already: ICP refinement only
  double voxel_size = 0.1;
  bool carve = true;
  double tile_size = 50.0;
  bool png = true;
  bool quiet = false;
};

// The `merge` verb, registered by mapping::RegisterMappingCommands.
cli::CommandSpec MergeCommand();

// Exit codes as the CLI's: 0 merged, 1 the runs could not be merged (no common territory,
// no verified link), 2 bad input (a run directory, file or option), 4 an output failed.
int RunMerge(const MergeArgs& args);

}  // namespace navgraph::cli
