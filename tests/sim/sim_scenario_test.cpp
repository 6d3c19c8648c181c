// Scenario files: defaults, every section read, and errors with file:line and the key.
#include <gtest/gtest.h>

#include <string>

#include "sim/core/scenario.hpp"

namespace navgraph::sim {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseScenario(text, "s.yaml");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(SimScenario, ShippedScenariosLoad) {
  for (const char* name : {"default", "small", "monaco"}) {
    SCOPED_TRACE(name);
    const Scenario s =
        LoadScenario(std::string(NAVGRAPH_SOURCE_DIR) + "/graphs/scenarios/" + name + ".yaml");
    EXPECT_EQ(s.name, name);
    EXPECT_GT(s.start_time_ns, 0);
  }
  const Scenario d = LoadScenario(NAVGRAPH_SOURCE_DIR "/graphs/scenarios/default.yaml");
  EXPECT_EQ(d.world.source, WorldSpec::Source::kProcedural);
  EXPECT_EQ(d.world.city.seed, 7u);
  EXPECT_GE(d.crowd.pedestrians, 30);
  EXPECT_EQ(d.route.kind, RouteSpec::Kind::kAuto);
  EXPECT_DOUBLE_EQ(d.route.length, 1500.0);
  EXPECT_DOUBLE_EQ(d.lidar.mount.z(), 1.5);
  const Scenario m = LoadScenario(NAVGRAPH_SOURCE_DIR "/graphs/scenarios/monaco.yaml");
  EXPECT_EQ(m.world.source, WorldSpec::Source::kOsm);
  ASSERT_TRUE(m.world.osm.bbox.has_value());
  EXPECT_EQ(m.route.kind, RouteSpec::Kind::kWaypoints);
  // The merge example's runs and the memory scenario: the default city, other routes and
  // hours (the merge needs distinct times: navgraph eval refuses runs that overlap).
  int64_t last_start = 0;
  for (const char* file : {"merge/run1", "merge/run2", "merge/run3", "memory/two_laps"}) {
    SCOPED_TRACE(file);
    const Scenario s =
        LoadScenario(std::string(NAVGRAPH_SOURCE_DIR) + "/graphs/scenarios/" + file + ".yaml");
    EXPECT_EQ(s.world.city.seed, 7u);
    EXPECT_EQ(s.route.kind, RouteSpec::Kind::kWaypoints);
    if (std::string(file).starts_with("merge/")) {
      EXPECT_GT(s.start_time_ns, last_start);
    }
    last_start = s.start_time_ns;
  }
}

TEST(SimScenario, SectionsSetTheirConfigs) {
  const Scenario s = ParseScenario(R"(navgraph_scenario: 1
name: t
start_time: 2026-06-01T09:00:00.5Z
duration: 12
world:
  osm: {file: "${scenario_dir}/x.osm", bbox: [43.7, 7.4, 43.8, 7.5], seed: 4}
  props: false
route: {waypoints: [[0, 0], [10, 5]], options: {lateral_offset: 1.5}}
robot: {limits: {max_speed: 1.1}, follower: {lookahead: 2.5}}
crowd: false
lidar: {mount: [0.1, 0.2, 1.8], range_noise: 0.03}
wheels: {rate_hz: 20, scale_error_left: 0.01}
gyro: {bias: 0.004}
gnss: {rate_hz: 2, talker: GP}
ground_truth: {min_range: 0.5}
)",
                                   "dir/s.yaml");
  EXPECT_EQ(s.start_time_ns, 1'780'304'400'500'000'000);
  EXPECT_DOUBLE_EQ(s.duration, 12.0);
  EXPECT_EQ(s.world.source, WorldSpec::Source::kOsm);
  EXPECT_EQ(s.world.osm.file, "dir/x.osm");
  EXPECT_DOUBLE_EQ(s.world.osm.bbox->max_lon, 7.5);
  EXPECT_FALSE(s.world.props);
  EXPECT_FALSE(s.crowd_enabled);
  ASSERT_EQ(s.route.points.size(), 2u);
  EXPECT_DOUBLE_EQ(s.route.points[1].y(), 5.0);
  EXPECT_DOUBLE_EQ(s.route.options.lateral_offset, 1.5);
  EXPECT_DOUBLE_EQ(s.limits.max_speed, 1.1);
  EXPECT_DOUBLE_EQ(s.follower.lookahead, 2.5);
  EXPECT_DOUBLE_EQ(s.lidar.mount.z(), 1.8);
  EXPECT_DOUBLE_EQ(s.wheel_rate_hz, 20.0);
  EXPECT_DOUBLE_EQ(s.wheels.scale_error_left, 0.01);
  EXPECT_DOUBLE_EQ(s.gyro.bias, 0.004);
  EXPECT_EQ(s.gnss.talker, "GP");
  EXPECT_DOUBLE_EQ(s.truth_decoder.min_range, 0.5);
}

TEST(SimScenario, ErrorsNameTheFileLineAndKey) {
  // An unknown key, with what is known there.
  std::string e = ErrorOf("navgraph_scenario: 1\ncrowd: {pedestrains: 3}\n");
  EXPECT_NE(e.find("s.yaml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("crowd.pedestrains: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("pedestrians"), std::string::npos) << e;
  // A wrong type.
  e = ErrorOf("navgraph_scenario: 1\nlidar:\n  range_noise: loud\n");
  EXPECT_NE(e.find("s.yaml:3:16: lidar.range_noise: expected a number"), std::string::npos) << e;
  // Every error at once.
  e = ErrorOf("navgraph_scenario: 1\ngyro: {bias: x}\ngnss: {rate_hz: y}\n");
  EXPECT_NE(e.find("gyro.bias"), std::string::npos) << e;
  EXPECT_NE(e.find("gnss.rate_hz"), std::string::npos) << e;
  // A value the configs reject.
  e = ErrorOf("navgraph_scenario: 1\nlidar: {rotation_hz: 50}\n");
  EXPECT_NE(e.find("lidar.rotation_hz"), std::string::npos) << e;
  // The version, a bad time, two worlds, an unknown variable, bad YAML.
  EXPECT_NE(ErrorOf("name: x\n").find("navgraph_scenario"), std::string::npos);
  EXPECT_NE(ErrorOf("navgraph_scenario: 1\nstart_time: yesterday\n").find("start_time"),
            std::string::npos);
  EXPECT_NE(ErrorOf("navgraph_scenario: 1\nworld: {procedural: {}, osm: {}}\n").find("one of"),
            std::string::npos);
  EXPECT_NE(ErrorOf("navgraph_scenario: 1\nworld: {osm: {file: '${nope}/a'}}\n")
                .find("unknown variable ${nope}"),
            std::string::npos);
  EXPECT_NE(ErrorOf("navgraph_scenario: 1\nlidar: [1, 2\n").find("s.yaml:"), std::string::npos);
  EXPECT_THROW(LoadScenario("/no/such/scenario.yaml"), std::runtime_error);
}

TEST(SimScenario, TheDigitalMapsErrorModel) {
  const std::string head = "navgraph_scenario: 1\nworld:\n  digital_map: ";
  EXPECT_EQ(ParseScenario("navgraph_scenario: 1\n", "s.yaml").world.map_errors.offset_sigma, 0.0);
  const auto realistic = ParseScenario(head + "realistic\n", "s.yaml").world.map_errors;
  EXPECT_EQ(realistic.offset_sigma, 0.5);
  EXPECT_EQ(realistic.rotation_sigma_deg, 1.0);
  EXPECT_EQ(realistic.simplify, 0.5);
  EXPECT_EQ(realistic.missing_share, 0.10);
  EXPECT_EQ(realistic.gone_share, 0.05);
  EXPECT_EQ(ParseScenario(head + "exact\n", "s.yaml").world.map_errors.missing_share, 0.0);
  const auto own = ParseScenario(head + "{offset_sigma: 0.2, gone_share: 0.3, seed: 4}\n", "s.yaml")
                       .world.map_errors;
  EXPECT_EQ(own.offset_sigma, 0.2);
  EXPECT_EQ(own.gone_share, 0.3);
  EXPECT_EQ(own.seed, 4u);
  EXPECT_EQ(own.rotation_sigma_deg, 0.0);  // exact's where not given
  std::string e = ErrorOf(head + "approximate\n");
  EXPECT_NE(e.find("s.yaml:3:16: world.digital_map: expected exact, realistic or a map"),
            std::string::npos)
      << e;
  e = ErrorOf(head + "{ofset_sigma: 1}\n");
  EXPECT_NE(e.find("world.digital_map.ofset_sigma: unknown key"), std::string::npos) << e;
  e = ErrorOf(head + "{missing_share: 1.5}\n");
  EXPECT_NE(e.find("world.digital_map.missing_share = 1.5"), std::string::npos) << e;
}

TEST(SimScenario, UtcTimes) {
  EXPECT_EQ(ParseUtc("1970-01-01T00:00:00Z"), 0);
  EXPECT_EQ(ParseUtc("2026-06-01T09:00:00Z"), 1'780'304'400'000'000'000);
  EXPECT_EQ(ParseUtc("2026-06-01T11:00:00+02:00"), 1'780'304'400'000'000'000);
  EXPECT_EQ(ParseUtc("1970-01-01T00:00:00.000000001Z"), 1);
  EXPECT_THROW(ParseUtc("2026-13-01T00:00:00Z"), std::invalid_argument);
  EXPECT_THROW(ParseUtc("2026-06-01"), std::invalid_argument);
}

}  // namespace
}  // namespace navgraph::sim
