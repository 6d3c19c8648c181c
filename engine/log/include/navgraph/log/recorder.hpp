#pragma once

// Recording the ports of a running graph into an MCAP log (docs/formats.md, "Message
// encodings in MCAP"). One channel per port, topic "/<node>/<port>", with the node,
// port and message type in the channel metadata so that a replay can hand each message
// back to the same port.
//
// Determinism: ports are tapped on the threads that send them, so arrival order at the
// recorder depends on scheduling. The recorder therefore merges the channels by log
// time (ties by channel order, then send order) and writes a message only once every
// channel still open has something queued or has ended; the file is the same for every
// run and thread count. A channel that stays silent while others flow holds the merge
// back: past `max_buffered_bytes` the oldest message is written anyway and the run is
// reported as not deterministic (`Stats::forced`).

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "navgraph/engine/node.hpp"
#include "navgraph/engine/runtime.hpp"
#include "navgraph/log/mcap.hpp"

namespace navgraph::log {

struct RecordedPort {
  std::string node;
  std::string port;
  const engine::MessageType* type = nullptr;
};

struct RecorderOptions {
  WriterOptions writer;
  size_t max_buffered_bytes = size_t{256} << 20;
  std::map<std::string, std::string> metadata;  // written as the "navgraph" metadata record
};

class Recorder {
 public:
  struct Stats {
    uint64_t messages = 0;
    uint64_t payload_bytes = 0;
    uint64_t forced = 0;  // messages written before the merge could order them
  };

  // Throws std::invalid_argument for a port whose type cannot be logged, McapError if
  // the file cannot be created.
  Recorder(const std::filesystem::path& file, std::vector<RecordedPort> ports,
           RecorderOptions options = {});
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // One tap per recorded port, for RunOptions::taps. Valid while the recorder lives.
  std::vector<engine::PortTap> Taps();
  // Writes everything still buffered and closes the file (summary, footer). Idempotent.
  void Close();
  Stats stats() const;
  const std::filesystem::path& path() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

// The topic of a recorded port.
std::string TopicOf(const std::string& node, const std::string& port);

}  // namespace navgraph::log
