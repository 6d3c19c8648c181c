// Fuzz target: any byte stream cut into lines (with the line limit) and fed to the
// NMEA decoder must give fixes or issues, never a crash, a sanitizer report or an
// exception; a fix either has no position or a valid one.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>
#include <vector>

#include "nmea/decoder.hpp"
#include "stream/line_splitter.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using navgraph::nmea::Decoder;
  const bool require_checksum = size > 0 && (data[0] & 1);
  Decoder decoder(navgraph::nmea::DecoderConfig{require_checksum});
  navgraph::stream::LineSplitter splitter(4096);
  std::vector<navgraph::msgs::GnssFix> fixes;
  const auto on_line = [&](const navgraph::stream::LineSplitter::Piece& p) {
    decoder.Feed(p.text, p.line_number, 0, fixes);
  };
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  splitter.Feed(bytes, on_line, nullptr);
  splitter.Finish(on_line, nullptr);
  decoder.Flush(fixes);
  for (const auto& f : fixes) {
    const bool ok =
        std::isnan(f.latitude) || (std::abs(f.latitude) <= 90 && std::abs(f.longitude) <= 180);
    if (!ok) std::abort();
  }
  return 0;
}
