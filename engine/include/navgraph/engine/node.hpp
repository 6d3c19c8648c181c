#pragma once

// The node contract. A node type declares typed ports, a parameter schema and its
// concurrency (see registry.hpp); an instance goes through Open -> Process* -> Close.
// Nodes read time only from message stamps.

#include <memory>
#include <stdexcept>
#include <stop_token>
#include <string>
#include <string_view>
#include <vector>

#include "navgraph/msgs/message_types.hpp"

namespace navgraph::engine {

// Identity of a message type on a port. One constant instance per type; ports match
// when they point to the same instance.
struct MessageType {
  std::string_view name;
};

// The message types and their names (navgraph/msgs/message_types.hpp).
using msgs::MessageTraits;

template <class T>
const MessageType& TypeOf() {
  static const MessageType type{MessageTraits<T>::kName};
  return type;
}

using MessagePtr = std::shared_ptr<const msgs::Message>;

// A message and the type it was sent as.
struct TypedMessage {
  MessagePtr message;
  const MessageType* type = nullptr;
  explicit operator bool() const { return message != nullptr; }
};

// Where a node sends its outputs. Output ports are addressed by their index in the
// node type's declaration.
class Emitter {
 public:
  virtual ~Emitter() = default;

  template <class T>
  void Emit(int port, std::shared_ptr<const T> message) {
    EmitTyped(port, TypedMessage{std::move(message), &TypeOf<T>()});
  }
  template <class T>
  void Emit(int port, std::shared_ptr<T> message) {
    Emit<T>(port, std::shared_ptr<const T>(std::move(message)));
  }

  // Checks the port's declared type; a mismatch is a programming error (logic_error).
  virtual void EmitTyped(int port, TypedMessage message) = 0;
};

// What Process sees: the messages on its input ports and an emitter.
// For a node without a join, exactly one port holds a message: `port()`.
// For a joined node, each input port holds the message the join policy matched
// (optional ports may be empty); `port()` is the primary (first) port.
class ProcessContext : public Emitter {
 public:
  int port() const { return port_; }
  const std::string& node_name() const { return *node_name_; }

  bool Has(int port) const { return port < static_cast<int>(inputs_.size()) && inputs_[port]; }

  template <class T>
  std::shared_ptr<const T> Input(int port) const {
    if (!Has(port)) return nullptr;
    const TypedMessage& m = inputs_[port];
    if (m.type != &TypeOf<T>()) {
      throw std::logic_error("node '" + *node_name_ + "' reads input " + std::to_string(port) +
                             " as " + std::string(MessageTraits<T>::kName) + " but it holds " +
                             std::string(m.type->name));
    }
    return std::static_pointer_cast<const T>(m.message);
  }

  // The header of the primary input.
  const msgs::Header& header() const { return inputs_.at(port_).message->header; }

 protected:
  const std::string* node_name_ = nullptr;
  int port_ = 0;
  std::vector<TypedMessage> inputs_;
};

// A processing node. Process may be called concurrently only if the node type is
// declared parallel; serial nodes keep their state in members.
class Node {
 public:
  virtual ~Node() = default;
  // Called once before the first message; throw to refuse to start (e.g. file missing).
  virtual void Open() {}
  virtual void Process(ProcessContext& ctx) = 0;
  // Called once after the last message, also after a stop: flush what was produced.
  // May emit final outputs (e.g. an accumulated cloud).
  virtual void Close(Emitter& out) { (void)out; }
};

enum class PollResult { kMore, kEnd };

// A node without inputs: the engine calls Poll on a dedicated thread until it returns
// kEnd or the stop token is set. Poll must return promptly (well under a second) once
// stop is requested; a source that waits on I/O waits with a timeout and checks it.
class SourceNode {
 public:
  virtual ~SourceNode() = default;
  virtual void Open() {}
  virtual PollResult Poll(Emitter& out, const std::stop_token& stop) = 0;
  // Called once after the Poll loop ends (end of input, a stop or a failure), before
  // Close: emit what the source still holds, e.g. a GNSS epoch that waited for a
  // sentence that will not come. What it emits reaches the graph like any message.
  virtual void Flush(Emitter& out) { (void)out; }
  virtual void Close() {}
};

}  // namespace navgraph::engine
