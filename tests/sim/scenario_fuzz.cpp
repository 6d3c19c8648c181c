// Fuzz target: a scenario file's text must give a Scenario or a runtime_error listing its
// problems — never a crash, a hang or another exception.

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "sim/core/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)navgraph::sim::ParseScenario(text, "/nonexistent-navgraph-fuzz/s.yaml");
  } catch (const std::runtime_error&) {
  }
  return 0;
}
