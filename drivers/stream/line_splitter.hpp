#pragma once

// Cuts a byte stream into lines with a bounded buffer. Shared by every LineSource.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

namespace navgraph::stream {

// Thread-compatible. Lines end at '\n'; a '\r' before it is dropped, so "\r\n" (what
// NMEA 0183 mandates) and "\n" both work. A line longer than max_line_bytes is
// discarded up to its '\n' and counted; it never grows the buffer.
class LineSplitter {
 public:
  struct Piece {
    std::string_view text;  // without the terminator
    uint64_t line_number;   // 1-based, counting every terminated line (empty, overlong too)
    uint64_t byte_offset;   // of the line's first byte from the start of the stream
  };
  using OnLine = std::function<void(const Piece&)>;
  using OnOverlong = std::function<void(uint64_t line_number, uint64_t byte_offset)>;

  explicit LineSplitter(size_t max_line_bytes) : max_(max_line_bytes) {}

  // Calls on_line for each complete, non-empty line in `bytes`, on_overlong for each
  // overlong one (once, when its end is seen or at the next Finish).
  void Feed(std::string_view bytes, const OnLine& on_line, const OnOverlong& on_overlong);

  // Ends the current line as if a '\n' followed (end of a file or a datagram). Returns
  // true if there was an unterminated partial line.
  bool Finish(const OnLine& on_line, const OnOverlong& on_overlong);

  // Drops a partial line (a connection closed mid-line). Returns its length.
  size_t Discard();

  uint64_t bytes_seen() const { return offset_; }
  uint64_t lines_seen() const { return line_; }

 private:
  void EndLine(const OnLine& on_line, const OnOverlong& on_overlong);

  size_t max_;
  std::string partial_;
  bool overlong_ = false;  // the current line went past max_: skipping to its '\n'
  uint64_t line_ = 0;      // lines terminated so far
  uint64_t offset_ = 0;    // bytes fed so far
  uint64_t start_ = 0;     // offset of the current line's first byte
};

}  // namespace navgraph::stream
