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

namespace navgraph::sim {
namespace {

// Reads the keys of one YAML map into struct fields, collecting every error.
class Section {
 public:
  Section(YAML::Node node, std::string path, const std::string* file,
          const std::map<std::string, std::string>* vars, std::vector<std::string>* errors)
      : node_(std::move(node)), path_(std::move(path)), file_(file), vars_(vars), errors_(errors) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) {
      Error(node_, "", "expected a map of keys");
      node_ = YAML::Node();
    }
  }

  bool present() const { return node_ && node_.IsMap(); }
  // The node of a key (for the line of a message), or of the section.
  YAML::Node At(const char* key) const { return present() && node_[key] ? node_[key] : node_; }
  bool Has(const char* key) const { return present() && node_[key]; }

  template <class T>
  void Get(const char* key, T& field) {
    known_.insert(key);
    if (!present() || !node_[key]) return;
    const YAML::Node v = node_[key];
    if constexpr (std::is_same_v<T, bool>) {
      if (!v.IsScalar() || !ParseBool(v.Scalar(), field)) Error(v, key, "expected true or false");
    } else if constexpr (std::is_integral_v<T>) {
      double d = 0;
      if (!Number(v, d) || d != std::floor(d)) return Error(v, key, "expected an integer");
      if (d < static_cast<double>(std::numeric_limits<T>::min()) ||
          d > static_cast<double>(std::numeric_limits<T>::max()))
        return Error(v, key, "out of range");
      field = static_cast<T>(d);
    } else if constexpr (std::is_floating_point_v<T>) {
      double d = 0;
      if (!Number(v, d)) return Error(v, key, "expected a number");
      field = static_cast<T>(d);
    } else if constexpr (std::is_same_v<T, std::string>) {
      if (!v.IsScalar()) return Error(v, key, "expected a string");
      field = Expand(v, key, v.Scalar());
    } else if constexpr (std::is_same_v<T, Eigen::Vector3d>) {
      std::vector<double> xs;
      if (!Numbers(v, xs) || xs.size() != 3) return Error(v, key, "expected [x, y, z]");
      field = Eigen::Vector3d(xs[0], xs[1], xs[2]);
    } else {
      static_assert(sizeof(T) == 0, "unsupported field type");
    }
  }

  // A list of [x, y] points.
  void GetPoints(const char* key, std::vector<Eigen::Vector2d>& out) {
    known_.insert(key);
    if (!present() || !node_[key]) return;
    const YAML::Node v = node_[key];
    if (!v.IsSequence()) return Error(v, key, "expected a list of [x, y] points");
    out.clear();
    for (const auto& p : v) {
      std::vector<double> xs;
      if (!Numbers(p, xs) || xs.size() != 2) return Error(p, key, "expected [x, y]");
      out.emplace_back(xs[0], xs[1]);
    }
  }

  void GetNumbers(const char* key, std::vector<double>& out) {
    known_.insert(key);
    if (!present() || !node_[key]) return;
    if (!Numbers(node_[key], out)) Error(node_[key], key, "expected a list of numbers");
  }

  // A sub-map; `false` / absent gives an empty section. `enabled` says whether it is on.
  Section Child(const char* key, bool* enabled = nullptr) {
    known_.insert(key);
    YAML::Node v = present() ? node_[key] : YAML::Node();
    if (enabled && v && v.IsScalar()) {
      bool b = true;
      if (ParseBool(v.Scalar(), b)) {
        *enabled = b;
        return Section(YAML::Node(), Join(key), file_, vars_, errors_);
      }
    }
    if (enabled && v) *enabled = true;
    return Section(v, Join(key), file_, vars_, errors_);
  }

  // Reports the keys not read by Get/Child.
  void Finish() {
    if (!present()) return;
    for (const auto& kv : node_) {
      const std::string k = kv.first.Scalar();
      if (known_.count(k)) continue;
      std::string list;
      for (const auto& n : known_) list += (list.empty() ? "" : ", ") + n;
      Error(kv.first, k, "unknown key (known here: " + list + ")");
    }
  }

  void Error(const YAML::Node& at, const std::string& key, const std::string& message) const {
    std::ostringstream s;
    s << *file_;
    if (at.Mark().line >= 0) s << ":" << at.Mark().line + 1 << ":" << at.Mark().column + 1;
    const std::string where = key.empty() ? path_ : Join(key);
    s << ": " << (where.empty() ? "" : where + ": ") << message;
    errors_->push_back(s.str());
  }

 private:
  std::string Join(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  static bool ParseBool(const std::string& s, bool& out) {
    if (s == "true" || s == "yes" || s == "on") return out = true, true;
    if (s == "false" || s == "no" || s == "off") return out = false, true;
    return false;
  }
  static bool Number(const YAML::Node& v, double& out) {
    if (!v.IsScalar()) return false;
    const std::string& s = v.Scalar();
    char* end = nullptr;
    out = std::strtod(s.c_str(), &end);
    return !s.empty() && end == s.c_str() + s.size() && std::isfinite(out);
  }
  static bool Numbers(const YAML::Node& v, std::vector<double>& out) {
    if (!v.IsSequence()) return false;
    out.clear();
    for (const auto& x : v) {
      double d = 0;
      if (!Number(x, d)) return false;
      out.push_back(d);
    }
    return true;
  }
  // ${NAME} (NAME = [A-Za-z_][A-Za-z0-9_]*) replaced by the variable; other text kept.
  std::string Expand(const YAML::Node& at, const std::string& key, const std::string& s) const {
    std::string out;
    size_t i = 0;
    while (i < s.size()) {
      const size_t open = s.find("${", i);
      if (open == std::string::npos) break;
      const size_t close = s.find('}', open + 2);
      const std::string name =
          close == std::string::npos ? std::string() : s.substr(open + 2, close - open - 2);
      const bool valid = !name.empty() && !std::isdigit(static_cast<unsigned char>(name[0])) &&
                         std::all_of(name.begin(), name.end(), [](char c) {
                           return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                         });
      if (!valid) {  // not a variable: the text stays as it is
        out += s.substr(i, open + 2 - i);
        i = open + 2;
        continue;
      }
      out += s.substr(i, open - i);
      const auto found = vars_->find(name);
      if (found == vars_->end())
        Error(at, key, "unknown variable ${" + name + "}");
      else
        out += found->second;
      i = close + 1;
    }
    return out + s.substr(std::min(i, s.size()));
  }

  YAML::Node node_;
  std::string path_;
  const std::string* file_;
  const std::map<std::string, std::string>* vars_;
  std::vector<std::string>* errors_;
  std::set<std::string> known_;
};

#define BIND(section, object, field) section.Get(#field, object.field)

void ReadCity(Section s, CityConfig& c) {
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

void ReadOsm(Section s, OsmConfig& c) {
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

void ReadProps(Section s, PropConfig& c) {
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

void ReadMesh(Section s, MeshConfig& c) {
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

void ReadRoute(Section s, RouteSpec& r) {
  int kinds = 0;
  if (s.Has("auto")) {
    ++kinds;
    r.kind = RouteSpec::Kind::kAuto;
  }
  Section a = s.Child("auto");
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
  Section o = s.Child("options");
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

void ReadLidar(Section s, LidarConfig& c) {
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
  Section top(root, "", &file, &vars, &errors);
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

  Section world = top.Child("world");
  const bool procedural = world.Has("procedural"), osm = world.Has("osm");
  if (procedural && osm) world.Error(root["world"], "", "give one of procedural, osm");
  sc.world.source = osm ? WorldSpec::Source::kOsm : WorldSpec::Source::kProcedural;
  ReadCity(world.Child("procedural"), sc.world.city);
  ReadOsm(world.Child("osm"), sc.world.osm);
  ReadProps(world.Child("props", &sc.world.props), sc.world.prop_config);
  ReadMesh(world.Child("mesh"), sc.world.mesh);
  world.Finish();

  ReadRoute(top.Child("route"), sc.route);

  Section robot = top.Child("robot");
  Section limits = robot.Child("limits");
  BIND(limits, sc.limits, max_speed);
  BIND(limits, sc.limits, max_acceleration);
  BIND(limits, sc.limits, max_deceleration);
  BIND(limits, sc.limits, max_curvature);
  BIND(limits, sc.limits, max_curvature_rate);
  limits.Finish();
  Section follower = robot.Child("follower");
  BIND(follower, sc.follower, cruise_speed);
  BIND(follower, sc.follower, lookahead);
  BIND(follower, sc.follower, max_lateral_accel);
  BIND(follower, sc.follower, goal_tolerance);
  follower.Finish();
  robot.Get("physics_step", sc.physics_step);
  robot.Finish();

  Section crowd = top.Child("crowd", &sc.crowd_enabled);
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

  Section wheels = top.Child("wheels");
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

  Section gyro = top.Child("gyro");
  BIND(gyro, sc.gyro, bias);
  BIND(gyro, sc.gyro, bias_walk_sigma);
  BIND(gyro, sc.gyro, noise_sigma);
  BIND(gyro, sc.gyro, scale_error);
  BIND(gyro, sc.gyro, seed);
  gyro.Get("rate_hz", sc.gyro_rate_hz);
  gyro.Finish();

  Section gnss = top.Child("gnss");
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

  Section truth = top.Child("ground_truth");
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
