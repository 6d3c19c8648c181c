#pragma once

// Runs a validated GraphSpec on a tbb::flow::graph. TBB headers stay in the .cpp.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "navgraph/engine/graph_spec.hpp"
#include "navgraph/engine/stats.hpp"

namespace navgraph::engine {

// Sees every message one output port sends, in the order the port sends them (one call
// at a time per port), before any consumer does; a source's port is seen as emitted,
// before a live source's drops. Record taps are how a running graph is logged.
struct PortTap {
  std::string node;
  std::string port;
  std::function<void(const TypedMessage&)> on_message;
  // Optional: the port sends no more — for a source when its Poll loop ends, for other
  // nodes once they have closed.
  std::function<void()> on_end;
};

struct RunOptions {
  int threads = 0;        // worker threads; 0 = all cores
  bool profile = false;   // collect latencies and a trace
  bool progress = false;  // print a progress line on stderr every 0.5 s
  // Set from outside (e.g. a signal handler) to request a clean stop; polled.
  const std::atomic<bool>* stop_flag = nullptr;
  size_t max_trace_events = 2'000'000;  // the trace keeps the first N events
  // Taps on output ports; an unknown node or port makes the Runtime constructor throw
  // std::invalid_argument. A tap that throws fails the run (phase "record").
  std::vector<PortTap> taps;
  // Source nodes run with another implementation, by node name: a log player stands in
  // for a driver in replay. They run in replay mode (back-pressure, never a drop)
  // whatever their type's mode. An unknown name makes the constructor throw.
  std::map<std::string, std::function<std::unique_ptr<SourceNode>()>> replace_sources;
};

// A node failure as reported to the user.
struct NodeError {
  std::string node;
  std::string kind;
  int64_t stamp_ns = -1;  // stamp of the message being processed, -1 if none
  std::string phase;      // "open", "process", "poll", "flush", "close", "record"
  std::string what;
  std::string ToString() const;
};

struct RunReport {
  bool ok = true;                 // no node failed under on_error: stop, none failed to open
  bool interrupted = false;       // stopped by the stop flag or RequestStop
  std::vector<NodeError> errors;  // every failure, skipped ones included
  RunStats stats;
};

// Thread-safe: RequestStop may be called from any thread while Run runs. Run may be
// called once.
class Runtime {
 public:
  Runtime(const GraphSpec& graph, RunOptions options);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // Opens every node, runs until all sources end or a stop is requested, drains,
  // closes every node (sinks flush). Never throws for node failures.
  RunReport Run();
  void RequestStop();

  // After Run: profiling outputs (require RunOptions::profile).
  void WriteTrace(const std::filesystem::path& file) const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navgraph::engine
