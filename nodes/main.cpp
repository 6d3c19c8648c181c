// navgraph: the command line (docs/cli.md), composed of every domain's nodes and verbs.

#include "navgraph/engine/registry.hpp"
#include "register_all.hpp"

int main(int argc, char** argv) {
  navgraph::engine::Registry nodes;
  navgraph::RegisterAllNodes(nodes);
  navgraph::cli::CommandRegistry commands;
  navgraph::RegisterAllCommands(commands);
  return navgraph::cli::Main(argc, argv, nodes, commands);
}
