#pragma once

// A graph as loaded from YAML and validated against the registry: what the runtime
// builds. Every element keeps the file:line it came from for diagnostics.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "navgraph/engine/params.hpp"
#include "navgraph/engine/registry.hpp"

namespace navgraph::engine {

struct SourceLocation {
  std::string file;
  int line = 0;    // 1-based; 0 = unknown
  int column = 0;  // 1-based
  std::string ToString() const;
};

// One error found in a graph file: where, which node/key path, and what is wrong.
struct Diagnostic {
  SourceLocation where;
  std::string path;  // "nodes.ground.params.cell_size"
  std::string message;
  std::string ToString() const;  // "file:line:col: error: path: message"
};

enum class OnError { kSkip, kStop };
enum class QueuePolicy {
  kBlock,       // back-pressure: sources upstream wait while the queue is full
  kDropOldest,  // the oldest queued message is dropped (and counted) to make room
};
const char* OnErrorName(OnError e);
const char* QueuePolicyName(QueuePolicy p);

struct JoinSpec {
  JoinPolicy policy = JoinPolicy::kNone;
  double tolerance_s = 0.05;  // kNearestStamp: largest |stamp difference| accepted [s]
  int history = 64;           // messages kept per secondary port while waiting
};

struct NodeSpec {
  std::string name;
  std::string kind;
  const NodeType* type = nullptr;
  ParamValues params;  // validated, defaults filled
  Concurrency concurrency = Concurrency::kSerial;
  OnError on_error = OnError::kStop;
  JoinSpec join;
  SourceLocation where;
};

struct EdgeSpec {
  std::string from_node, from_port;
  std::string to_node, to_port;
  int queue = 4;  // capacity of the edge's queue [messages]
  QueuePolicy policy = QueuePolicy::kBlock;
  SourceLocation where;
  std::string ToString() const {
    return from_node + "." + from_port + " -> " + to_node + "." + to_port;
  }
};

// An output port named in a graph file, e.g. by `record:`.
struct PortRef {
  std::string node, port;
  SourceLocation where;
  std::string ToString() const { return node + "." + port; }
};

// `record:` — log ports of the running graph to an MCAP file (the CLI's --record FILE
// takes precedence over `file`). Without `ports`, every output of every source node is
// recorded: the sensor streams, from which a replay rebuilds everything else.
struct RecordSpec {
  bool present = false;
  std::string file;                  // "" = only with --record
  std::vector<PortRef> ports;        // validated: existing output ports
  std::string compression = "zstd";  // none | zstd | lz4
  int64_t chunk_size = 4 << 20;      // [bytes], uncompressed
  SourceLocation where;
};

struct GraphSpec {
  std::string file;  // the top-level file
  std::vector<NodeSpec> nodes;
  std::vector<EdgeSpec> edges;
  RecordSpec record;

  const NodeSpec* FindNode(const std::string& name) const;
};

struct LoadOptions {
  std::map<std::string, std::string> vars;  // --set k=v, override the files' defaults
};

struct LoadResult {
  GraphSpec graph;
  std::vector<Diagnostic> errors;  // all errors of all files; empty = valid
  bool ok() const { return errors.empty(); }
};

// Loads, expands (includes, ${var}) and validates a graph file. Never throws for bad
// input: every problem becomes a Diagnostic.
LoadResult LoadGraphFile(const std::filesystem::path& file, const Registry& registry,
                         const LoadOptions& options = {});
// The same from a YAML text; `name` stands for the file in diagnostics and includes
// are resolved relative to `base_dir`.
LoadResult LoadGraphString(const std::string& yaml, const std::string& name,
                           const Registry& registry, const LoadOptions& options = {},
                           const std::filesystem::path& base_dir = ".");

// Drawings of a graph, port types on the edges.
std::string GraphToDot(const GraphSpec& graph);
std::string GraphToMermaid(const GraphSpec& graph);

}  // namespace navgraph::engine
