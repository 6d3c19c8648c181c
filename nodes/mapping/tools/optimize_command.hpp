#pragma once

// `navgraph optimize`: the pose-graph optimiser of paper Sec. 5.1 on a g2o file (SE2 or
// SE3), with the summary printed and optionally the optimised graph and a JSON summary
// written (docs/mapping-pose-graph.md).

#include <string>

#include "navgraph/cli/command.hpp"

namespace navgraph::cli {

struct OptimizeArgs {
  std::string input;
  std::string output;         // "" = do not write the optimised graph
  std::string method = "gn";  // gn | lm
  int max_iterations = 100;
  bool lm_diagonal_scaling = false;  // --lm-diagonal
  std::string robust = "none";       // none | huber | cauchy
  double robust_delta = 1.0;
  std::string initial_guess = "bfs";  // bfs | odometry, for vertices a file does not give
  std::string summary_json;
  bool quiet = false;
};

// The `optimize` verb, registered by mapping::RegisterMappingCommands.
cli::CommandSpec OptimizeCommand();

// Exit codes as the CLI's: 0 the optimiser ran (converged or not: see the termination),
// 1 it failed (singular system, divergence), 2 bad input, 4 an output could not be written.
int RunOptimize(const OptimizeArgs& args);

}  // namespace navgraph::cli
