#pragma once

// The composition root: the one place that lists every domain. Each domain brings its
// node types and its command-line verbs through its own registration (<domain>/register.hpp);
// a new domain adds one line to each function below and its libraries to
// navgraph::nodes / navgraph::commands (nodes/CMakeLists.txt). Inline, so that a program
// that registers only the nodes (a test, a downstream project) links only the nodes.

#include "io/register.hpp"
#include "localization/register.hpp"
#include "mapping/register.hpp"
#include "navgraph/cli/command.hpp"
#include "nmea/register.hpp"
#include "odometry/register.hpp"
#include "perception/register.hpp"
#include "sim/core/register.hpp"
#include "velodyne/register.hpp"

namespace navgraph {

// Every node type that ships with navgraph (what `navgraph` itself offers).
inline void RegisterAllNodes(engine::Registry& registry) {
  io::RegisterIoNodes(registry);
  perception::RegisterPerceptionNodes(registry);
  localization::RegisterLocalizationNodes(registry);
  mapping::RegisterMappingNodes(registry);
  velodyne::RegisterVelodyneNodes(registry);
  nmea::RegisterGnssNodes(registry);
  odometry::RegisterOdometryNodes(registry);
  sim::RegisterSimNodes(registry);
}

// Every verb of the navgraph binary: the engine's, then each domain's.
inline void RegisterAllCommands(cli::CommandRegistry& commands) {
  cli::RegisterEngineCommands(commands);
  sim::RegisterSimCommands(commands);
  perception::RegisterPerceptionCommands(commands);
  mapping::RegisterMappingCommands(commands);
}

}  // namespace navgraph
