// The mapping domain's verbs: eval, merge, optimize.

#include "mapping/register.hpp"
#include "mapping/tools/eval_command.hpp"
#include "mapping/tools/merge_command.hpp"
#include "mapping/tools/optimize_command.hpp"

namespace navgraph::mapping {

void RegisterMappingCommands(cli::CommandRegistry& commands) {
  commands.Add(cli::OptimizeCommand());
  commands.Add(cli::MergeCommand());
  commands.Add(cli::EvalCommand());
}

}  // namespace navgraph::mapping
