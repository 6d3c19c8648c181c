// The simulator's verb: sim.

#include "sim/core/register.hpp"
#include "sim/tools/sim_command.hpp"

namespace navgraph::sim {

void RegisterSimCommands(cli::CommandRegistry& commands) { commands.Add(cli::SimCommand()); }

}  // namespace navgraph::sim
