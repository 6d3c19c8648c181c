#include "stream/line_splitter.hpp"

namespace navgraph::stream {

void LineSplitter::Feed(std::string_view bytes, const OnLine& on_line,
                        const OnOverlong& on_overlong) {
  while (!bytes.empty()) {
    const size_t nl = bytes.find('\n');
    const std::string_view chunk = bytes.substr(0, nl);
    if (!overlong_) {
      // The limit applies to the text without "\r\n".
      if (partial_.size() + chunk.size() > max_ + 1) {
        overlong_ = true;
        partial_.clear();
      } else {
        partial_.append(chunk);
      }
    }
    if (nl == std::string_view::npos) {
      offset_ += bytes.size();
      return;
    }
    offset_ += nl + 1;
    bytes.remove_prefix(nl + 1);
    EndLine(on_line, on_overlong);
  }
}

void LineSplitter::EndLine(const OnLine& on_line, const OnOverlong& on_overlong) {
  ++line_;
  if (!partial_.empty() && partial_.back() == '\r') partial_.pop_back();
  if (overlong_ || partial_.size() > max_) {
    if (on_overlong) on_overlong(line_, start_);
  } else if (!partial_.empty()) {
    on_line(Piece{partial_, line_, start_});
  }
  partial_.clear();
  overlong_ = false;
  start_ = offset_;
}

bool LineSplitter::Finish(const OnLine& on_line, const OnOverlong& on_overlong) {
  if (partial_.empty() && !overlong_) return false;
  EndLine(on_line, on_overlong);
  return true;
}

size_t LineSplitter::Discard() {
  const size_t n = partial_.size();
  partial_.clear();
  overlong_ = false;
  start_ = offset_;
  return n;
}

}  // namespace navgraph::stream
