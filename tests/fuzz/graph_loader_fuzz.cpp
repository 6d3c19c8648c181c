// Fuzz target: the YAML graph loader must turn any text into a graph or diagnostics,
// never crash or throw.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "navgraph/engine/graph_spec.hpp"
#include "support/test_nodes.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const navgraph::engine::Registry* registry = [] {
    auto* r = new navgraph::engine::Registry();
    navgraph::testing::RegisterTestNodes(*r, std::make_shared<navgraph::testing::Recorder>());
    return r;
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Includes resolve against a directory with no graph files, so a fuzzed include
  // reports "cannot open" instead of reading the tree.
  const auto result = navgraph::engine::LoadGraphString(text, "fuzz.yaml", *registry, {},
                                                        "/nonexistent-navgraph-fuzz");
  (void)result;
  return 0;
}
