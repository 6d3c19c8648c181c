// The perception domain's verbs: train-svm.

#include "perception/register.hpp"
#include "perception/tools/train_svm_command.hpp"

namespace navgraph::perception {

void RegisterPerceptionCommands(cli::CommandRegistry& commands) {
  commands.Add(cli::TrainSvmCommand());
}

}  // namespace navgraph::perception
