#include "sim/core/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/read_file.hpp"
#include "navgraph/base/yaml_reader.hpp"

namespace navgraph::sim {
namespace {

using base::YamlReader;

#define BIND(section, object, field) section.Get(#field, object.field)

void ReadCity(YamlReader s, CityConfig& c) {
  BIND(s, c, seed);
  BIND(s, c, name);
  BIND(s, c, blocks_x);
  BIND(s, c, blocks_y);
  BIND(s, c, block_min);
  BIND(s, c, block_max);
  BIND(s, c, intersection_jitter);
  BIND(s, c, avenue_lanes);
  BIND(s, c, avenue_lane_width);
  BIND(s, c, street_lanes);
  BIND(s, c, street_lane_width);
  BIND(s, c, sidewalk_min);
  BIND(s, c, sidewalk_max);
  BIND(s, c, kerb_min);
  BIND(s, c, kerb_max);
  BIND(s, c, crossing_width);
  BIND(s, c, crossing_setback);
  BIND(s, c, height_min);
  BIND(s, c, height_max);
  BIND(s, c, tower_share);
  BIND(s, c, tower_height_max);
  BIND(s, c, setback_max);
  BIND(s, c, lot_min);
  BIND(s, c, lot_max);
  BIND(s, c, alley_share);
  BIND(s, c, alley_width_max);
  BIND(s, c, courtyard_block_share);
  BIND(s, c, park);
  BIND(s, c, squares);
  BIND(s, c, edge_depth);
  BIND(s, c, margin);
  BIND(s, c, latitude);
  BIND(s, c, longitude);
  s.Finish();
}

void ReadOsm(YamlReader s, OsmConfig& c) {
  BIND(s, c, file);
  BIND(s, c, seed);
  BIND(s, c, level_height);
  BIND(s, c, min_seeded_levels);
  BIND(s, c, max_seeded_levels);
  BIND(s, c, sidewalk_width);
  BIND(s, c, kerb_height);
  BIND(s, c, name);
  std::vector<double> box, origin;
  s.GetNumbers("bbox", box);
  if (!box.empty()) {
    if (box.size() != 4)
      s.Error(s.At("bbox"), "bbox", "expected [min_lat, min_lon, max_lat, max_lon]");
    else
      c.bbox = LatLonBox{box[0], box[1], box[2], box[3]};
  }
  s.GetNumbers("origin", origin);
  if (!origin.empty()) {
    if (origin.size() != 2)
      s.Error(s.At("origin"), "origin", "expected [lat, lon]");
    else
      c.origin = LatLon{origin[0], origin[1]};
  }
  s.Finish();
}

// world.digital_map: exact | realistic, or the error model's numbers (exact's zeros
// where not given).
void ReadMapErrors(YamlReader& world, digital_map::MapErrorConfig& c) {
  if (world.Has("digital_map") && world.At("digital_map").IsScalar()) {
    std::string setting;
    world.Get("digital_map", setting);
    if (setting == "exact") {
      c = digital_map::ExactMap();
    } else if (setting == "realistic") {
      c = digital_map::RealisticMap();
    } else {
      world.Error(world.At("digital_map"), "digital_map",
                  "expected exact, realistic or a map of the error model's keys");
    }
    return;
  }
  YamlReader s = world.Child("digital_map");
  BIND(s, c, offset_sigma);
  BIND(s, c, rotation_sigma_deg);
  BIND(s, c, simplify);
  BIND(s, c, missing_share);
  BIND(s, c, gone_share);
  BIND(s, c, seed);
  s.Finish();
}

void ReadProps(YamlReader s, PropConfig& c) {
  BIND(s, c, seed);
  BIND(s, c, tree_spacing_min);
  BIND(s, c, tree_spacing_max);
  BIND(s, c, tree_gap_share);
  BIND(s, c, tree_kerb_offset);
  BIND(s, c, tree_height_min);
  BIND(s, c, tree_height_max);
  BIND(s, c, crown_radius_min);
  BIND(s, c, crown_radius_max);
  BIND(s, c, pole_spacing_min);
  BIND(s, c, pole_spacing_max);
  BIND(s, c, pole_kerb_offset);
  BIND(s, c, pole_height_min);
  BIND(s, c, pole_height_max);
  BIND(s, c, crossing_bollards);
  BIND(s, c, square_bollards);
  BIND(s, c, bench_spacing);
  BIND(s, c, bench_share);
  BIND(s, c, parked_car_share);
  BIND(s, c, parked_car_kerb_gap);
  BIND(s, c, parked_car_clearance);
  BIND(s, c, car_length_min);
  BIND(s, c, car_length_max);
  BIND(s, c, car_width_min);
  BIND(s, c, car_width_max);
  BIND(s, c, car_height_min);
  BIND(s, c, car_height_max);
  BIND(s, c, park_tree_spacing);
  BIND(s, c, park_tree_density);
  BIND(s, c, park_trees_max);
  BIND(s, c, min_gap);
  s.Finish();
}

void ReadMesh(YamlReader s, MeshConfig& c) {
  BIND(s, c, ground_cell);
  BIND(s, c, tile_cells);
  BIND(s, c, ground_elevation);
  BIND(s, c, max_ground_cells);
  BIND(s, c, stripe_width);
  BIND(s, c, stripe_gap);
  BIND(s, c, dropped_kerbs);
  BIND(s, c, floor_height);
  BIND(s, c, window_bottom);
  BIND(s, c, window_top);
  BIND(s, c, window_width);
  BIND(s, c, pier_width);
  BIND(s, c, roofs);
  s.Finish();
}

void ReadRoute(YamlReader s, RouteSpec& r) {
  int kinds = 0;
  if (s.Has("auto")) {
    ++kinds;
    r.kind = RouteSpec::Kind::kAuto;
  }
  YamlReader a = s.Child("auto");
  a.Get("length", r.length);
  a.Finish();
  if (s.Has("waypoints")) {
    ++kinds;
    r.kind = RouteSpec::Kind::kWaypoints;
    s.GetPoints("waypoints", r.points);
  } else {
    s.GetPoints("waypoints", r.points);
  }
  if (s.Has("path")) {
    ++kinds;
    r.kind = RouteSpec::Kind::kPath;
  }
  std::vector<Eigen::Vector2d> path;
  s.GetPoints("path", path);
  if (r.kind == RouteSpec::Kind::kPath) r.points = path;
  YamlReader o = s.Child("options");
  BIND(o, r.options, lateral_offset);
  BIND(o, r.options, join_tolerance);
  BIND(o, r.options, snap_distance);
  BIND(o, r.options, corner_radius);
  BIND(o, r.options, min_radius);
  BIND(o, r.options, uturn_radius);
  BIND(o, r.options, spacing);
  BIND(o, r.options, respect_oneway);
  o.Finish();
  if (kinds > 1) s.Error(s.At("path"), "", "give one of auto, waypoints, path");
  s.Finish();
}

void ReadLidar(YamlReader s, LidarConfig& c) {
  BIND(s, c, calibration);
  BIND(s, c, rotation_hz);
  BIND(s, c, min_range);
  BIND(s, c, max_range);
  BIND(s, c, range_noise);
  BIND(s, c, detection_s50);
  BIND(s, c, detection_softness);
  BIND(s, c, max_incidence_deg);
  BIND(s, c, intensity_noise);
  BIND(s, c, intensity_gain);
  BIND(s, c, mount);
  BIND(s, c, mount_yaw);
  BIND(s, c, seed);
  s.Finish();
}

}  // namespace

int64_t ParseUtc(const std::string& text) {
  // YYYY-MM-DD(T| )hh:mm:ss[.f{1,9}](Z|+hh:mm|-hh:mm), read by position.
  const auto bad = [&text]() {
    return std::invalid_argument("'" + text + "' is not a UTC time like 2026-06-01T09:00:00Z");
  };
  auto digits = [&text](size_t at, size_t n, int* out) {
    if (at + n > text.size()) return false;
    int v = 0;
    for (size_t k = at; k < at + n; ++k) {
      if (!std::isdigit(static_cast<unsigned char>(text[k]))) return false;
      v = v * 10 + (text[k] - '0');
    }
    *out = v;
    return true;
  };
  int year, month, day, hour, minute, second;
  if (!digits(0, 4, &year) || text.size() < 19 || text[4] != '-' || !digits(5, 2, &month) ||
      text[7] != '-' || !digits(8, 2, &day) || (text[10] != 'T' && text[10] != ' ') ||
      !digits(11, 2, &hour) || text[13] != ':' || !digits(14, 2, &minute) || text[16] != ':' ||
      !digits(17, 2, &second))
    throw bad();
  size_t at = 19;
  int64_t fraction_ns = 0;
  if (at < text.size() && text[at] == '.') {
    size_t n = 0;
    int64_t scale = 100'000'000;
    for (++at; at < text.size() && std::isdigit(static_cast<unsigned char>(text[at])); ++at, ++n) {
      if (n == 9) throw bad();
      fraction_ns += (text[at] - '0') * scale;
      scale /= 10;
    }
    if (n == 0) throw bad();
  }
  int64_t zone_s = 0;
  if (at < text.size() && text[at] == 'Z') {
    ++at;
  } else if (at < text.size() && (text[at] == '+' || text[at] == '-')) {
    int zh, zm;
    if (!digits(at + 1, 2, &zh) || at + 3 >= text.size() || text[at + 3] != ':' ||
        !digits(at + 4, 2, &zm))
      throw bad();
    zone_s = (text[at] == '+' ? 1 : -1) * (zh * 3600 + zm * 60);
    at += 6;
  } else {
    throw bad();
  }
  if (at != text.size()) throw bad();
  if (month < 1 || month > 12 || day < 1 || day > 31 || hour > 23 || minute > 59 || second > 60)
    throw std::invalid_argument("'" + text + "' has a field out of range");
  std::tm tm{};
  tm.tm_year = year - 1900;
  tm.tm_mon = month - 1;
  tm.tm_mday = day;
  tm.tm_hour = hour;
  tm.tm_min = minute;
  tm.tm_sec = second;
  return (static_cast<int64_t>(timegm(&tm)) - zone_s) * 1'000'000'000 + fraction_ns;
}

Scenario ParseScenario(const std::string& text, const std::string& file,
                       const std::map<std::string, std::string>& variables) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file + ":" + std::to_string(e.mark.line + 1) + ":" +
                             std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  std::map<std::string, std::string> vars = variables;
  vars.emplace("scenario_dir", std::filesystem::path(file).parent_path().string());
  std::vector<std::string> errors;
  Scenario sc;
  sc.file = file;
  YamlReader top(root, "", file, &errors, &vars);
  if (!top.present()) throw std::runtime_error(file + ": a scenario is a YAML map");
  int version = 0;
  top.Get("navgraph_scenario", version);
  if (version != 1)
    top.Error(root["navgraph_scenario"] ? root["navgraph_scenario"] : root, "navgraph_scenario",
              "must be 1 (the scenario format version)");
  top.Get("name", sc.name);
  top.Get("description", sc.description);
  std::string start = "2026-06-01T09:00:00Z";
  top.Get("start_time", start);
  try {
    sc.start_time_ns = ParseUtc(start);
  } catch (const std::exception& e) {
    top.Error(root["start_time"], "start_time", e.what());
  }
  top.Get("duration", sc.duration);
  top.Get("max_duration", sc.max_duration);

  YamlReader world = top.Child("world");
  const bool procedural = world.Has("procedural"), osm = world.Has("osm");
  if (procedural && osm) world.Error(root["world"], "", "give one of procedural, osm");
  sc.world.source = osm ? WorldSpec::Source::kOsm : WorldSpec::Source::kProcedural;
  ReadCity(world.Child("procedural"), sc.world.city);
  ReadOsm(world.Child("osm"), sc.world.osm);
  ReadProps(world.Child("props", &sc.world.props), sc.world.prop_config);
  ReadMesh(world.Child("mesh"), sc.world.mesh);
  ReadMapErrors(world, sc.world.map_errors);
  world.Finish();

  ReadRoute(top.Child("route"), sc.route);

  YamlReader robot = top.Child("robot");
  YamlReader limits = robot.Child("limits");
  BIND(limits, sc.limits, max_speed);
  BIND(limits, sc.limits, max_acceleration);
  BIND(limits, sc.limits, max_deceleration);
  BIND(limits, sc.limits, max_curvature);
  BIND(limits, sc.limits, max_curvature_rate);
  limits.Finish();
  YamlReader follower = robot.Child("follower");
  BIND(follower, sc.follower, cruise_speed);
  BIND(follower, sc.follower, lookahead);
  BIND(follower, sc.follower, max_lateral_accel);
  BIND(follower, sc.follower, goal_tolerance);
  follower.Finish();
  robot.Get("physics_step", sc.physics_step);
  robot.Finish();

  YamlReader crowd = top.Child("crowd", &sc.crowd_enabled);
  BIND(crowd, sc.crowd, seed);
  BIND(crowd, sc.crowd, pedestrians);
  BIND(crowd, sc.crowd, near_route);
  BIND(crowd, sc.crowd, group_share);
  BIND(crowd, sc.crowd, standing_share);
  BIND(crowd, sc.crowd, next_to_object_share);
  BIND(crowd, sc.crowd, crossing_share);
  BIND(crowd, sc.crowd, moving_cars);
  BIND(crowd, sc.crowd, time_step);
  crowd.Get("refresh", sc.dynamic_refresh);
  crowd.Get("range", sc.dynamic_range);
  crowd.Finish();

  ReadLidar(top.Child("lidar"), sc.lidar);

  YamlReader wheels = top.Child("wheels");
  BIND(wheels, sc.wheels, ticks_per_revolution);
  BIND(wheels, sc.wheels, wheel_radius);
  BIND(wheels, sc.wheels, track_width);
  BIND(wheels, sc.wheels, scale_error_left);
  BIND(wheels, sc.wheels, scale_error_right);
  BIND(wheels, sc.wheels, slip_sigma);
  BIND(wheels, sc.wheels, counter_bits);
  BIND(wheels, sc.wheels, seed);
  wheels.Get("rate_hz", sc.wheel_rate_hz);
  wheels.Finish();

  YamlReader gyro = top.Child("gyro");
  BIND(gyro, sc.gyro, bias);
  BIND(gyro, sc.gyro, bias_walk_sigma);
  BIND(gyro, sc.gyro, noise_sigma);
  BIND(gyro, sc.gyro, scale_error);
  BIND(gyro, sc.gyro, seed);
  gyro.Get("rate_hz", sc.gyro_rate_hz);
  gyro.Finish();

  YamlReader gnss = top.Child("gnss");
  BIND(gnss, sc.gnss, talker);
  BIND(gnss, sc.gnss, rate_hz);
  BIND(gnss, sc.gnss, horizontal_sigma);
  BIND(gnss, sc.gnss, vertical_sigma);
  BIND(gnss, sc.gnss, correlated_share);
  BIND(gnss, sc.gnss, correlation_time);
  BIND(gnss, sc.gnss, speed_sigma);
  BIND(gnss, sc.gnss, satellites_open_sky);
  BIND(gnss, sc.gnss, hdop_open_sky);
  BIND(gnss, sc.gnss, multipath_sigma);
  BIND(gnss, sc.gnss, multipath_time);
  BIND(gnss, sc.gnss, no_fix_blocked);
  BIND(gnss, sc.gnss, geoid_separation);
  BIND(gnss, sc.gnss, seed);
  gnss.Get("antenna_height", sc.gnss_antenna_height);
  gnss.Get("ground_altitude", sc.ground_altitude);
  gnss.Get("elevation_mask_deg", sc.sky.elevation_mask_deg);
  gnss.Get("sky_rays", sc.sky.azimuth_rays);
  gnss.Get("sky_range", sc.sky.max_range);
  gnss.Finish();

  YamlReader truth = top.Child("ground_truth");
  truth.Get("pose_rate_hz", sc.truth_rate_hz);
  truth.Get("actors_rate_hz", sc.actors_rate_hz);
  truth.Get("min_range", sc.truth_decoder.min_range);
  truth.Get("max_range", sc.truth_decoder.max_range);
  truth.Get("cut_azimuth_deg", sc.truth_assembler.cut_azimuth_deg);
  truth.Finish();
  top.Finish();

  if (errors.empty()) {
    if (const std::string e = Validate(sc); !e.empty()) {
      std::istringstream lines(e);
      for (std::string line; std::getline(lines, line);) errors.push_back(file + ": " + line);
    }
  }
  if (!errors.empty()) {
    std::string all;
    for (const auto& e : errors) all += (all.empty() ? "" : "\n") + e;
    throw std::runtime_error(all);
  }
  return sc;
}

Scenario LoadScenario(const std::string& path, const std::map<std::string, std::string>& vars) {
  const auto text = base::ReadFile(path);
  if (!text) throw std::runtime_error(path + ": cannot open the scenario file");
  return ParseScenario(*text, path, vars);
}

}  // namespace navgraph::sim
