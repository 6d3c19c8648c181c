#pragma once

// Replay: every source node of a graph that has channels in a log is replaced by a
// player that emits the recorded messages on the same ports, in log-time order (ties in
// file order), as fast as possible or at k times the recorded rate. The graph file is
// not edited; downstream nodes run exactly as they would live.

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "navgraph/engine/graph_spec.hpp"
#include "navgraph/engine/node.hpp"

namespace navgraph::log {

struct ReplayOptions {
  double rate = 0.0;        // k times the recorded rate; 0 = as fast as possible
  double start_s = 0.0;     // skip the first seconds of the log
  double duration_s = 0.0;  // replay this long (log time); 0 = to the end
  bool loop = false;        // start again at the end (stamps keep increasing)
};

struct ReplayPlan {
  // Source nodes to replace, for RunOptions::replace_sources.
  std::map<std::string, std::function<std::unique_ptr<engine::SourceNode>()>> sources;
  std::vector<std::string> kept;    // source nodes with nothing in the log: run as they are
  std::vector<std::string> errors;  // e.g. a channel whose type does not match its port
  std::vector<std::string> unused;  // log topics no node of the graph takes
  std::vector<std::string> notes;   // e.g. a replayed node's port that is not in the log
};

// Reads the log's channels and matches them to the graph's source nodes; the window
// (start, duration) and the pacing origin are measured on the replayed channels' own
// messages (one pass over them), so channels of another clock or a log without
// statistics do not shift them. An empty window is an error. Throws McapError if the
// log cannot be read at all.
ReplayPlan PlanReplay(const std::filesystem::path& log, const engine::GraphSpec& graph,
                      const ReplayOptions& options);

}  // namespace navgraph::log
