#include "stream/checked_line.hpp"

#include <cstdio>

namespace navgraph::stream {
namespace {

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

uint8_t XorChecksum(std::string_view body) {
  uint8_t sum = 0;
  for (char c : body) sum ^= static_cast<uint8_t>(c);
  return sum;
}

Unwrapped UnwrapChecked(std::string_view line, bool require_checksum, std::string_view what,
                        std::string_view noun) {
  Unwrapped out;
  // NMEA 0183 allows printable ASCII only (0x20..0x7E); anything else is line noise.
  for (size_t i = 0; i < line.size(); ++i) {
    const auto c = static_cast<unsigned char>(line[i]);
    if (c < 0x20 || c > 0x7e) {
      char text[64];
      std::snprintf(text, sizeof text, "non-printable byte 0x%02X at column %zu", c, i + 1);
      out.error = text;
      return out;
    }
  }
  if (line.empty() || line[0] != '$') {
    out.error = "not " + std::string(what) + " (does not start with '$')";
    return out;
  }
  std::string_view body = line.substr(1);
  const size_t star = body.rfind('*');
  if (star == std::string_view::npos) {
    if (require_checksum) out.error = "missing checksum '*hh'";
    out.body = body;
    return out;
  }
  const std::string_view hex = body.substr(star + 1);
  body = body.substr(0, star);
  if (hex.size() != 2 || HexValue(hex[0]) < 0 || HexValue(hex[1]) < 0) {
    out.error = "checksum '" + std::string(hex) + "' is not two hex digits";
    return out;
  }
  const int expected = HexValue(hex[0]) * 16 + HexValue(hex[1]);
  const int actual = XorChecksum(body);
  if (expected != actual) {
    char text[96];
    std::snprintf(text, sizeof text, "bad checksum: the %.*s says %02X, its bytes give %02X",
                  static_cast<int>(noun.size()), noun.data(), expected, actual);
    out.error = text;
    return out;
  }
  out.body = body;
  out.had_checksum = true;
  return out;
}

std::vector<std::string_view> SplitFields(std::string_view body) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t comma = body.find(',', start);
    out.push_back(body.substr(start, comma - start));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

}  // namespace navgraph::stream
