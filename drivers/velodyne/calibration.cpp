#include "velodyne/calibration.hpp"

#include <tinyxml2.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <optional>
#include <stdexcept>

namespace navgraph::velodyne {
namespace {

// HDL-32E User's Manual, "Laser Firing Sequence": elevation of each laser in firing
// order [deg]. The lasers fire alternately from the lower and the upper half of the fan,
// so that consecutive firings are ≈21° apart (less optical cross-talk).
constexpr std::array<double, kHdl32eLasers> kElevationDeg = {
    -30.67, -9.33,  -29.33, -8.00,  -28.00, -6.67,  -26.67, -5.33,  -25.33, -4.00,  -24.00,
    -2.67,  -22.67, -1.33,  -21.33, 0.00,   -20.00, 1.33,   -18.67, 2.67,   -17.33, 4.00,
    -16.00, 5.33,   -14.67, 6.67,   -13.33, 8.00,   -12.00, 9.33,   -10.67, 10.67};

constexpr double kRadToDeg = 180.0 / M_PI;

// Checks one laser's values; returns "" or what is wrong.
std::string CheckLaser(const LaserCorrection& l) {
  auto bad = [](double v, double limit) { return !std::isfinite(v) || std::abs(v) > limit; };
  if (bad(l.vertical_deg, 90.0))
    return "vertical angle " + std::to_string(l.vertical_deg) + " deg outside [-90, 90]";
  if (bad(l.rotational_deg, 180.0))
    return "rotational correction " + std::to_string(l.rotational_deg) + " deg outside [-180, 180]";
  if (bad(l.distance_m, 10.0))
    return "distance correction " + std::to_string(l.distance_m) + " m outside [-10, 10]";
  if (bad(l.vertical_offset_m, 1.0) || bad(l.horizontal_offset_m, 1.0)) {
    return "offset correction outside [-1, 1] m";
  }
  return "";
}

// Keeps track of which laser ids a file gave.
class LaserSet {
 public:
  explicit LaserSet(std::string file) : file_(std::move(file)) { calibration_.source = file_; }

  void Add(int64_t id, const LaserCorrection& laser, int line) {
    const std::string where = file_ + ":" + std::to_string(line) + ": laser " + std::to_string(id);
    if (id < 0 || id >= kHdl32eLasers) {
      throw std::runtime_error(where + ": id outside 0.." + std::to_string(kHdl32eLasers - 1));
    }
    if (line_[id] != 0) {
      throw std::runtime_error(where + ": given twice (first at line " + std::to_string(line_[id]) +
                               ")");
    }
    if (const std::string why = CheckLaser(laser); !why.empty()) {
      throw std::runtime_error(where + ": " + why);
    }
    calibration_.lasers[id] = laser;
    line_[id] = line;
  }

  Calibration Finish() {
    std::string missing;
    for (int i = 0; i < kHdl32eLasers; ++i) {
      if (line_[i] == 0) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
    }
    if (!missing.empty()) {
      throw std::runtime_error(file_ + ": the HDL-32E needs lasers 0.." +
                               std::to_string(kHdl32eLasers - 1) + "; missing: " + missing);
    }
    calibration_.ComputeRings();
    return calibration_;
  }

 private:
  std::string file_;
  Calibration calibration_;
  std::array<int, kHdl32eLasers> line_{};
};

// ---- db.xml -----------------------------------------------------------------------------

double XmlNumber(const tinyxml2::XMLElement* parent, const char* name, const std::string& file,
                 std::optional<double> fallback = std::nullopt) {
  const tinyxml2::XMLElement* e = parent->FirstChildElement(name);
  const std::string where = file + ":" + std::to_string(e ? e->GetLineNum() : parent->GetLineNum());
  if (e == nullptr) {
    if (fallback) return *fallback;
    throw std::runtime_error(where + ": <" + parent->Name() + "> has no <" + name + ">");
  }
  const char* text = e->GetText();
  char* end = nullptr;
  const double v = text ? std::strtod(text, &end) : 0.0;
  if (text == nullptr || end == text || *end != '\0' || !std::isfinite(v)) {
    throw std::runtime_error(where + ": <" + name + "> is not a number: '" + (text ? text : "") +
                             "'");
  }
  return v;
}

}  // namespace

void Calibration::ComputeRings() {
  std::array<int, kHdl32eLasers> order{};
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return lasers[a].vertical_deg < lasers[b].vertical_deg; });
  for (int r = 0; r < kHdl32eLasers; ++r) ring[order[r]] = static_cast<uint16_t>(r);
}

Calibration Hdl32eCalibration() {
  Calibration c;
  for (int i = 0; i < kHdl32eLasers; ++i) c.lasers[i].vertical_deg = kElevationDeg[i];
  c.ComputeRings();
  return c;
}

Calibration LoadCalibrationXml(const std::string& path) {
  tinyxml2::XMLDocument doc;
  if (doc.LoadFile(path.c_str()) != tinyxml2::XML_SUCCESS) {
    if (doc.ErrorID() == tinyxml2::XML_ERROR_FILE_NOT_FOUND ||
        doc.ErrorID() == tinyxml2::XML_ERROR_FILE_COULD_NOT_BE_OPENED) {
      throw std::runtime_error(path + ": cannot open");
    }
    throw std::runtime_error(path + ":" + std::to_string(doc.ErrorLineNum()) +
                             ": XML error: " + doc.ErrorName());
  }
  const tinyxml2::XMLElement* root = doc.RootElement();
  const tinyxml2::XMLElement* db = root ? root->FirstChildElement("DB") : nullptr;
  const tinyxml2::XMLElement* points = db ? db->FirstChildElement("points_") : nullptr;
  if (points == nullptr) {
    throw std::runtime_error(path + ":" + std::to_string(root ? root->GetLineNum() : 1) +
                             ": not a Velodyne db.xml: no <DB><points_> element");
  }
  LaserSet set(path);
  constexpr double kCm = 0.01;  // db.xml lengths are in centimetres
  for (const auto* item = points->FirstChildElement("item"); item != nullptr;
       item = item->NextSiblingElement("item")) {
    const tinyxml2::XMLElement* px = item->FirstChildElement("px");
    if (px == nullptr) {
      throw std::runtime_error(path + ":" + std::to_string(item->GetLineNum()) +
                               ": <item> of <points_> has no <px>");
    }
    const double id = XmlNumber(px, "id_", path);
    if (id != std::floor(id)) {
      throw std::runtime_error(path + ":" + std::to_string(px->GetLineNum()) +
                               ": <id_> is not an integer");
    }
    if (id >= kHdl32eLasers) continue;  // the unused half of a 64-entry table
    LaserCorrection l;
    l.vertical_deg = XmlNumber(px, "vertCorrection_", path);
    l.rotational_deg = XmlNumber(px, "rotCorrection_", path, 0.0);
    l.distance_m = XmlNumber(px, "distCorrection_", path, 0.0) * kCm;
    l.vertical_offset_m = XmlNumber(px, "vertOffsetCorrection_", path, 0.0) * kCm;
    l.horizontal_offset_m = XmlNumber(px, "horizOffsetCorrection_", path, 0.0) * kCm;
    set.Add(static_cast<int64_t>(id), l, px->GetLineNum());
  }
  return set.Finish();
}

Calibration LoadCalibrationYaml(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot open");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ":" + std::to_string(e.mark.line + 1) +
                             ": YAML error: " + e.msg);
  }
  auto line = [](const YAML::Node& n) { return n.Mark().line + 1; };
  auto where = [&](const YAML::Node& n) { return path + ":" + std::to_string(line(n)) + ": "; };
  if (!root.IsMap() || !root["lasers"]) {
    throw std::runtime_error(where(root) + "no 'lasers' list: not a velodyne_pointcloud YAML");
  }
  if (const YAML::Node n = root["num_lasers"]) {
    int count = 0;
    try {
      count = n.as<int>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(where(n) + "num_lasers is not an integer");
    }
    if (count != kHdl32eLasers) {
      throw std::runtime_error(where(n) + "num_lasers = " + std::to_string(count) +
                               ", the HDL-32E has " + std::to_string(kHdl32eLasers));
    }
  }
  const YAML::Node lasers = root["lasers"];
  if (!lasers.IsSequence()) throw std::runtime_error(where(lasers) + "'lasers' is not a list");
  LaserSet set(path);
  for (const YAML::Node& laser : lasers) {
    if (!laser.IsMap()) throw std::runtime_error(where(laser) + "a laser entry is not a map");
    auto number = [&](const char* key, bool required) -> double {
      const YAML::Node n = laser[key];
      if (!n) {
        if (required) throw std::runtime_error(where(laser) + "laser entry has no '" + key + "'");
        return 0.0;
      }
      try {
        const double v = n.as<double>();
        if (std::isfinite(v)) return v;
      } catch (const YAML::Exception&) {
      }
      throw std::runtime_error(where(n) + "'" + key + "' is not a number");
    };
    const double id = number("laser_id", true);
    if (id != std::floor(id)) throw std::runtime_error(where(laser) + "'laser_id' not an integer");
    LaserCorrection l;
    l.vertical_deg = number("vert_correction", true) * kRadToDeg;
    l.rotational_deg = number("rot_correction", false) * kRadToDeg;
    l.distance_m = number("dist_correction", false);
    l.vertical_offset_m = number("vert_offset_correction", false);
    l.horizontal_offset_m = number("horiz_offset_correction", false);
    set.Add(static_cast<int64_t>(id), l, line(laser));
  }
  return set.Finish();
}

Calibration LoadCalibration(const std::string& path) {
  if (path.empty()) return Hdl32eCalibration();
  const std::string ext = path.substr(std::min(path.size(), path.rfind('.')));
  if (ext == ".xml") return LoadCalibrationXml(path);
  if (ext == ".yaml" || ext == ".yml") return LoadCalibrationYaml(path);
  throw std::runtime_error(path + ": unknown calibration format '" + ext +
                           "' (expected .xml or .yaml)");
}

}  // namespace navgraph::velodyne
