#pragma once

// The verbs of the navgraph command line. The engine's own (run, record, validate, nodes,
// graph, info: RegisterEngineCommands) and each domain's (eval, merge, optimize from
// mapping, train-svm from perception, sim from the simulator) are registered the same
// way, by the domain's one registration function, called from the composition root
// (nodes/register_all.hpp). The CLI itself knows no domain.
//
// A command adds its options to its own CLI11 subcommand, bound to state it owns, and
// returns the action to run if the user chose it:
//
//   commands.Add({"optimize", "Optimise a pose graph ...", [](CLI::App& command) {
//     auto args = std::make_shared<OptimizeArgs>();
//     command.add_option("input", args->input, "g2o file")->required();
//     return [args](const CommandContext&) { return RunOptimize(*args); };
//   }});
//
// CLI11 is named here by declaration only; a command's .cpp includes <CLI/CLI.hpp>.

#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace navgraph::engine {
class Registry;
}

namespace navgraph::cli {

// The exit codes of every command (docs/cli.md).
enum ExitCode : int {
  kOk = 0,
  kRunFailed = 1,     // a node failed to open or under on_error: stop; a tool's run failed
  kUsage = 2,         // bad command line or bad input
  kInvalidGraph = 3,  // the graph is invalid (every error printed)
  kOutputFailed = 4,  // an output could not be written
  kInterrupted = 130  // stopped by SIGINT/SIGTERM; every output flushed
};

// What a command's steps throw for a problem of the user's input (exit kUsage) or an
// output it cannot write (kOutputFailed); the message names the file, line or option.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What a command sees when it runs.
struct CommandContext {
  const engine::Registry& nodes;  // every node type of the build
  // Set once SIGINT/SIGTERM arrives, after InstallStopHandlers(); never null.
  const std::atomic<bool>* stop = nullptr;
};

using CommandAction = std::function<int(const CommandContext&)>;

struct CommandSpec {
  std::string name;     // the verb: "eval"
  std::string summary;  // one line for --help
  // Adds the command's options to `command` (its subcommand) and returns what to run.
  std::function<CommandAction(CLI::App& command)> setup;
};

// The commands of a build, in registration order (the order of --help). An ordinary
// object filled by explicit calls, like engine::Registry.
class CommandRegistry {
 public:
  // Throws std::logic_error for an empty name, a missing setup or a name given twice.
  void Add(CommandSpec spec);
  const std::vector<CommandSpec>& All() const { return commands_; }

 private:
  std::vector<CommandSpec> commands_;
};

// run, record, validate, nodes, graph, info.
void RegisterEngineCommands(CommandRegistry& commands);

// Parses the command line and runs the chosen command; returns its exit code (kUsage for
// a bad command line, kOk for --help).
int Main(int argc, char** argv, const engine::Registry& nodes, const CommandRegistry& commands);

// SIGINT/SIGTERM set CommandContext::stop (a second signal a second or more later ends
// the process at once); RestoreDefaultSignals undoes it. Commands that run until stopped
// (run, record, sim --live) install them around their loop.
void InstallStopHandlers();
void RestoreDefaultSignals();

}  // namespace navgraph::cli
