// YAML maps read into structs (navgraph/base/yaml_reader.hpp): the values, the defaults,
// and every error with its file, line, column and dotted key.
#include "navgraph/base/yaml_reader.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdint>

namespace navgraph::base {
namespace {

struct Config {
  bool on = false;
  int count = 3;
  uint8_t small = 1;
  double gain = 0.5;
  std::string name = "default";
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::array<double, 2> corner{0, 0};
  std::vector<Eigen::Vector2d> points;
  std::vector<double> weights;
  bool extra_enabled = false;
  double extra_level = 1.0;
};

std::vector<std::string> Read(const std::string& text, Config& c,
                              const YamlReader::Variables& vars = {}) {
  std::vector<std::string> errors;
  YamlReader top(YAML::Load(text), "", "c.yaml", &errors, &vars);
  top.Get("on", c.on);
  top.Get("count", c.count);
  top.Get("small", c.small);
  top.Get("gain", c.gain);
  top.Get("name", c.name);
  top.Get("offset", c.offset);
  top.Get("corner", c.corner);
  top.GetPoints("points", c.points);
  top.GetNumbers("weights", c.weights);
  YamlReader extra = top.Child("extra", &c.extra_enabled);
  extra.Get("level", c.extra_level);
  extra.Finish();
  top.Finish();
  return errors;
}

TEST(YamlReader, ReadsEveryFieldTypeAndKeepsDefaultsOfAbsentKeys) {
  Config c;
  const auto errors = Read(
      "on: yes\ncount: -4\ngain: 1e-2\nname: ${who}-x\noffset: [1, 2, 3]\n"
      "corner: [4, 5]\npoints: [[0, 1], [2, 3]]\nweights: [0.5, 1]\nextra: {level: 7}\n",
      c, {{"who", "robot"}});
  ASSERT_TRUE(errors.empty()) << errors.front();
  EXPECT_TRUE(c.on);
  EXPECT_EQ(c.count, -4);
  EXPECT_EQ(c.small, 1);  // absent: the default
  EXPECT_EQ(c.gain, 0.01);
  EXPECT_EQ(c.name, "robot-x");
  EXPECT_EQ(c.offset, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(c.corner, (std::array<double, 2>{4, 5}));
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_EQ(c.points[1], Eigen::Vector2d(2, 3));
  EXPECT_EQ(c.weights, (std::vector<double>{0.5, 1}));
  EXPECT_TRUE(c.extra_enabled);
  EXPECT_EQ(c.extra_level, 7);
}

TEST(YamlReader, ASectionSwitchedOnOrOffByABool) {
  Config on, off;
  EXPECT_TRUE(Read("extra: true\n", on).empty());
  EXPECT_TRUE(on.extra_enabled);
  EXPECT_EQ(on.extra_level, 1.0);
  off.extra_enabled = true;
  EXPECT_TRUE(Read("extra: off\n", off).empty());
  EXPECT_FALSE(off.extra_enabled);
}

TEST(YamlReader, EveryErrorIsCollectedWithItsPlace) {
  Config c;
  const auto errors = Read(
      "on: 2\ncount: 5.0\nsmall: 300\ngain: fast\nname: [a]\noffset: [1, 2]\n"
      "points: [[0, 1], [2]]\nweights: {a: 1}\nextra: {level: 1, levle: 2}\nnmae: x\n"
      "corner: ${nope}\n",
      c);
  const std::vector<std::string> expected = {
      "c.yaml:1:5: on: expected true or false",
      "c.yaml:2:8: count: expected an integer",
      "c.yaml:3:8: small: out of range",
      "c.yaml:4:7: gain: expected a number",
      "c.yaml:5:7: name: expected a string",
      "c.yaml:6:9: offset: expected [x, y, z]",
      "c.yaml:11:9: corner: expected [x, y]",
      "c.yaml:7:18: points: expected [x, y]",
      "c.yaml:8:10: weights: expected a list of numbers",
      "c.yaml:9:19: extra.levle: unknown key (known here: level)",
      "c.yaml:10:1: nmae: unknown key (known here: corner, count, extra, gain, name, offset, "
      "on, points, small, weights)",
  };
  EXPECT_EQ(errors, expected);
  EXPECT_EQ(c.count, 3);  // a bad value leaves the field as it was
  EXPECT_EQ(c.gain, 0.5);
}

TEST(YamlReader, UnknownVariablesAreErrorsAndOtherDollarsStay) {
  Config c;
  const auto errors = Read("name: ${missing} costs $5 ${not a var}\n", c);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "c.yaml:1:7: name: unknown variable ${missing}");
  EXPECT_EQ(c.name, " costs $5 ${not a var}");
}

TEST(YamlReader, AMapIsExpected) {
  std::vector<std::string> errors;
  YamlReader top(YAML::Load("[1, 2]"), "robot", "c.yaml", &errors);
  EXPECT_FALSE(top.present());
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0], "c.yaml:1:1: robot: expected a map of keys");
}

}  // namespace
}  // namespace navgraph::base
