#pragma once

// The lines of a text file held in memory, numbered from 1 for messages, each without its
// '\n' and without a trailing '\r' (files written on Windows read the same):
//
//   for (base::TextLines lines(text); lines.Next();) Parse(lines.line(), lines.number());

#include <cstddef>
#include <string_view>

namespace navgraph::base {

class TextLines {
 public:
  explicit TextLines(std::string_view text) : text_(text) {}

  // Moves to the next line; false after the last (a final '\n' opens no empty line).
  bool Next() {
    if (pos_ >= text_.size()) return false;
    size_t eol = text_.find('\n', pos_);
    if (eol == std::string_view::npos) eol = text_.size();
    line_ = text_.substr(pos_, eol - pos_);
    if (!line_.empty() && line_.back() == '\r') line_.remove_suffix(1);
    pos_ = eol + 1;
    ++number_;
    return true;
  }

  std::string_view line() const { return line_; }
  size_t number() const { return number_; }

 private:
  std::string_view text_;
  std::string_view line_;
  size_t pos_ = 0;
  size_t number_ = 0;
};

}  // namespace navgraph::base
