// The scalar grammar shared by graph files and every YAML document (navgraph/base/scalar.hpp).
#include "navgraph/base/scalar.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace navgraph::base {
namespace {

TEST(Scalar, BoolWords) {
  for (const char* t : {"true", "yes", "on"}) EXPECT_EQ(ParseBool(t), true) << t;
  for (const char* t : {"false", "no", "off"}) EXPECT_EQ(ParseBool(t), false) << t;
  for (const char* t : {"", "1", "0", "True", "y", " true", "truex"})
    EXPECT_FALSE(ParseBool(t).has_value()) << t;
}

TEST(Scalar, Numbers) {
  EXPECT_EQ(ParseNumber("1"), 1.0);
  EXPECT_EQ(ParseNumber("-2.5"), -2.5);
  EXPECT_EQ(ParseNumber("+2.5"), 2.5);
  EXPECT_EQ(ParseNumber("1e-3"), 1e-3);
  EXPECT_EQ(ParseNumber(".5"), 0.5);
  EXPECT_EQ(ParseNumber("0.1"), 0.1);  // correctly rounded, as from_chars is
  for (const char* t :
       {"", "+", "-", "+-1", "++1", "1.5m", " 1", "1 ", "0x10", "inf", "-inf", "nan", "1e999"})
    EXPECT_FALSE(ParseNumber(t).has_value()) << t;
}

TEST(Scalar, Integers) {
  EXPECT_EQ(ParseInteger("42"), 42);
  EXPECT_EQ(ParseInteger("-7"), -7);
  EXPECT_EQ(ParseInteger("+3"), 3);
  EXPECT_EQ(ParseInteger("9223372036854775807"), std::numeric_limits<int64_t>::max());
  for (const char* t : {"", "5.0", "1e3", "9223372036854775808", "0x1", "3 ", "+-3"})
    EXPECT_FALSE(ParseInteger(t).has_value()) << t;
}

}  // namespace
}  // namespace navgraph::base
