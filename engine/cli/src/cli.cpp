// navgraph::cli: the command registry, the one parse of the command line, and the stop
// signals. Exit codes in command.hpp and docs/cli.md.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <ctime>
#include <stdexcept>

#include "navgraph/cli/command.hpp"

namespace navgraph::cli {
namespace {

// Written by the signal handler, read by the runtime's monitor loop and the simulator.
std::atomic<bool> g_stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free);

// CLOCK_MONOTONIC of the first signal [ns]; 0 = none yet.
std::atomic<int64_t> g_first_signal_ns{0};
static_assert(std::atomic<int64_t>::is_always_lock_free);

// A stop request flushes every sink and closes the log; a second Ctrl-C at least a
// second later ends the process at once. Signals within that second are the same
// request (`timeout -s INT` and a terminal both signal the whole process group, so one
// request can arrive twice).
extern "C" void OnSignal(int) {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);  // async-signal-safe
  const int64_t ns = int64_t{now.tv_sec} * 1'000'000'000 + now.tv_nsec;
  int64_t first = 0;
  if (g_first_signal_ns.compare_exchange_strong(first, ns)) {
    g_stop_requested.store(true);
    return;
  }
  if (ns - first >= 1'000'000'000) _exit(kInterrupted);
}

}  // namespace

void CommandRegistry::Add(CommandSpec spec) {
  if (spec.name.empty() || !spec.setup)
    throw std::logic_error("command '" + spec.name + "' has no name or no setup");
  for (const auto& c : commands_) {
    if (c.name == spec.name) throw std::logic_error("command '" + spec.name + "' added twice");
  }
  commands_.push_back(std::move(spec));
}

void InstallStopHandlers() {
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
}

void RestoreDefaultSignals() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

int Main(int argc, char** argv, const engine::Registry& nodes, const CommandRegistry& commands) {
  CLI::App app{"navgraph: dataflow graphs of typed nodes for robot navigation and mapping"};
  app.require_subcommand(1);
  app.footer(
      "Exit codes: 0 ok, 1 run failed, 2 usage, 3 invalid graph, 4 output failed, 130 "
      "interrupted.");
  std::vector<std::pair<CLI::App*, CommandAction>> actions;
  for (const auto& spec : commands.All()) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.summary);
    actions.emplace_back(sub, spec.setup(*sub));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kOk : kUsage;
  }
  const CommandContext context{nodes, &g_stop_requested};
  for (const auto& [sub, action] : actions) {
    if (*sub) return action(context);
  }
  return kUsage;
}

}  // namespace navgraph::cli
