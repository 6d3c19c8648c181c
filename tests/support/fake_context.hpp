#pragma once

// A ProcessContext with given inputs that keeps what the node emits: a node adapter
// tested alone, on hand-made messages (Holoscan's test_harness in miniature).

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "navgraph/engine/node.hpp"

namespace navgraph::testing {

class FakeContext : public engine::ProcessContext {
 public:
  FakeContext(const std::string& name, std::vector<engine::TypedMessage> inputs) : name_(name) {
    node_name_ = &name_;
    port_ = 0;
    inputs_ = std::move(inputs);
  }
  void EmitTyped(int port, engine::TypedMessage message) override {
    emitted.emplace_back(port, std::move(message));
  }
  // The first message emitted on port, or null.
  template <class T>
  std::shared_ptr<const T> Out(int port) const {
    for (const auto& [p, m] : emitted) {
      if (p == port) return std::static_pointer_cast<const T>(m.message);
    }
    return nullptr;
  }
  std::vector<std::pair<int, engine::TypedMessage>> emitted;

 private:
  std::string name_;
};

template <class T>
engine::TypedMessage Msg(std::shared_ptr<T> m) {
  return {std::shared_ptr<const T>(std::move(m)), &engine::TypeOf<T>()};
}

}  // namespace navgraph::testing
