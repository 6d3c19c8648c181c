// libFuzzer target for the MCAP reader: any bytes must give either McapError (not MCAP
// at all) or a reader whose issues() explain what it skipped — never a crash, a hang or
// an unbounded allocation. The image is read from memory, with both the summary path
// and, when that fails, the scan.

#include <cstddef>
#include <cstdint>
#include <span>

#include "navgraph/log/mcap.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using navgraph::log::McapError;
  using navgraph::log::McapReader;
  try {
    McapReader reader(std::span<const uint8_t>(data, size), "fuzz.mcap");
    uint64_t checksum = 0;
    navgraph::log::ReadOptions options;
    reader.ReadMessages(options, [&](const navgraph::log::MessageView& m) {
      for (uint8_t b : m.data) checksum += b;  // touch every byte handed out
      checksum += m.channel->topic.size() + (m.schema ? m.schema->data.size() : 0);
      return true;
    });
    options.topics = {"/a"};  // and a filtered read, which skips chunks by their index
    options.start_time = 10;
    reader.ReadMessages(options, [](const navgraph::log::MessageView&) { return true; });
    if (checksum == 0xFFFFFFFFFFFFFFFFull) return 1;  // keeps the loop from being elided
  } catch (const McapError&) {
  }
  return 0;
}
