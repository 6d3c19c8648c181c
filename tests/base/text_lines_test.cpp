// Numbered lines of a text (navgraph/base/text_lines.hpp).
#include "navgraph/base/text_lines.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace navgraph::base {
namespace {

std::vector<std::string> Lines(std::string_view text) {
  std::vector<std::string> out;
  for (TextLines lines(text); lines.Next();)
    out.push_back(std::to_string(lines.number()) + ":" + std::string(lines.line()));
  return out;
}

TEST(TextLines, NumbersLinesAndDropsLineEnds) {
  EXPECT_EQ(Lines("a\nb\r\n\nc"), (std::vector<std::string>{"1:a", "2:b", "3:", "4:c"}));
  EXPECT_EQ(Lines("a\n"), (std::vector<std::string>{"1:a"}));  // no empty line after the last
  EXPECT_EQ(Lines("\n\n"), (std::vector<std::string>{"1:", "2:"}));
  EXPECT_TRUE(Lines("").empty());
  EXPECT_EQ(Lines("x\r"), (std::vector<std::string>{"1:x"}));
  EXPECT_EQ(Lines("a\rb\n"), (std::vector<std::string>{"1:a\rb"}));  // a lone \r is text
}

}  // namespace
}  // namespace navgraph::base
