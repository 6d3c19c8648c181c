#include "mapping/eval/dynamic_points.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "navgraph/base/angle.hpp"
#include "navgraph/base/read_file.hpp"
#include "navgraph/base/text_lines.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::mapping {
namespace {

[[noreturn]] void Fail(const std::string& source, size_t line, const std::string& what) {
  throw std::runtime_error(source + ":" + std::to_string(line) + ": " + what);
}

std::vector<std::string_view> SplitCsv(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string_view::npos ? comma : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  for (auto& f : out) {
    while (!f.empty() && (f.front() == ' ' || f.front() == '\t')) f.remove_prefix(1);
    while (!f.empty() && (f.back() == ' ' || f.back() == '\t' || f.back() == '\r'))
      f.remove_suffix(1);
  }
  return out;
}

// An actor's box: centre, unit axis along the heading, half extents (grown), z range.
struct Box {
  Eigen::Vector2f center;
  Eigen::Vector2f axis;  // along the heading
  Eigen::Vector2f half;  // along, across
  float z_min, z_max;
  uint32_t actor;  // index into the per-type actor id table
  ActorType type;
};

bool Inside(const Box& b, const Eigen::Vector3f& p) {
  if (p.z() < b.z_min || p.z() > b.z_max) return false;
  const Eigen::Vector2f d = p.head<2>() - b.center;
  const float along = d.dot(b.axis);
  const float across = b.axis.x() * d.y() - b.axis.y() * d.x();
  return std::abs(along) <= b.half.x() && std::abs(across) <= b.half.y();
}

int64_t Key(int64_t ix, int64_t iy) { return (ix << 32) ^ (iy & 0xFFFFFFFFll); }

}  // namespace

std::vector<ActorSample> ParseActorsCsv(std::string_view text, const std::string& source) {
  std::vector<ActorSample> out;
  std::map<std::string, size_t> column;
  size_t columns = 0;
  static constexpr const char* kNeeded[] = {"stamp_ns", "id",      "kind",   "x",    "y",
                                            "z",        "heading", "height", "width"};
  for (base::TextLines lines(text); lines.Next();) {
    const std::string_view line = lines.line();
    const size_t line_no = lines.number();
    if (line.find_first_not_of(" \t") == std::string_view::npos || line.front() == '#') continue;
    const auto fields = SplitCsv(line);
    if (columns == 0) {
      for (size_t i = 0; i < fields.size(); ++i) column[std::string(fields[i])] = i;
      for (const char* n : kNeeded)
        if (!column.count(n))
          Fail(source, line_no,
               std::string("header has no column '") + n +
                   "' (expected stamp_ns,id,kind,activity,group,x,y,z,heading,vx,vy,height,width)");
      columns = fields.size();
      continue;
    }
    if (fields.size() != columns)
      Fail(source, line_no,
           "expected " + std::to_string(columns) + " fields, found " +
               std::to_string(fields.size()));
    const auto number = [&](const char* name) {
      const std::string s(fields[column[name]]);
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(s.c_str(), &end);
      if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v))
        Fail(source, line_no, std::string(name) + " '" + s + "' is not a finite number");
      return v;
    };
    ActorSample a;
    {
      const std::string s(fields[column["stamp_ns"]]);
      char* end = nullptr;
      errno = 0;
      const long long v = std::strtoll(s.c_str(), &end, 10);
      if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
        Fail(source, line_no, "stamp_ns '" + s + "' is not an integer");
      a.stamp_ns = v;
    }
    const double id = number("id");
    if (id < 0 || id > 4294967295.0 || id != std::floor(id))
      Fail(source, line_no, "id '" + std::string(fields[column["id"]]) + "' is not an actor id");
    a.id = static_cast<uint32_t>(id);
    const std::string_view kind = fields[column["kind"]];
    if (kind == "pedestrian") {
      a.type = ActorType::kPedestrian;
    } else if (kind == "car") {
      a.type = ActorType::kCar;
    } else {
      Fail(source, line_no, "kind '" + std::string(kind) + "' is not pedestrian or car");
    }
    a.position = Eigen::Vector3d(number("x"), number("y"), number("z"));
    a.heading = number("heading");
    a.height = number("height");
    a.width = number("width");
    if (a.height < 0 || a.width < 0) Fail(source, line_no, "negative height or width");
    out.push_back(a);
  }
  if (columns == 0) throw std::runtime_error(source + ": no header line");
  return out;
}

std::vector<ActorSample> ReadActorsCsv(const std::filesystem::path& path) {
  const auto text = base::ReadFile(path);
  if (!text) throw std::runtime_error(path.string() + ": cannot read");
  return ParseActorsCsv(*text, path.string());
}

std::string Validate(const DynamicPointsConfig& c) {
  std::ostringstream out;
  if (!(c.margin >= 0.f && std::isfinite(c.margin)))
    base::AddViolation(out, "margin", c.margin, "0 <= margin");
  if (!(c.min_surface_distance >= 0.f))
    base::AddViolation(out, "min_surface_distance", c.min_surface_distance,
                       "0 <= min_surface_distance");
  if (!(c.pedestrian_depth >= 0.f && std::isfinite(c.pedestrian_depth)))
    base::AddViolation(out, "pedestrian_depth", c.pedestrian_depth, "0 <= pedestrian_depth");
  if (!(c.car_length_ratio >= 1.f && std::isfinite(c.car_length_ratio)))
    base::AddViolation(out, "car_length_ratio", c.car_length_ratio, "1 <= car_length_ratio");
  if (!(c.cell > 0.f && std::isfinite(c.cell))) base::AddViolation(out, "cell", c.cell, "0 < cell");
  if (!(c.merge_distance >= 0.f))
    base::AddViolation(out, "merge_distance", c.merge_distance, "0 <= merge_distance");
  if (!(c.merge_heading >= 0.f))
    base::AddViolation(out, "merge_heading", c.merge_heading, "0 <= merge_heading");
  return out.str();
}

DynamicPointsResult FindDynamicPoints(std::span<const Eigen::Vector3f> points,
                                      std::span<const float> surface_distance,
                                      std::span<const ActorSample> actors,
                                      const DynamicPointsConfig& config) {
  if (const std::string e = Validate(config); !e.empty())
    throw std::invalid_argument("DynamicPointsConfig: " + e);
  if (surface_distance.size() != points.size())
    throw std::invalid_argument("FindDynamicPoints: " + std::to_string(surface_distance.size()) +
                                " surface distances for " + std::to_string(points.size()) +
                                " points");
  DynamicPointsResult r;
  r.points = points.size();

  // Boxes, merging an actor's samples that barely moved (a standing person is one box).
  std::map<std::pair<ActorType, uint32_t>, uint32_t> actor_index;  // -> dense index
  std::vector<std::pair<ActorType, uint32_t>> actor_of;
  std::map<uint32_t, const ActorSample*> last_kept;  // by dense index
  std::vector<Box> boxes;
  for (const ActorSample& a : actors) {
    if (a.type == ActorType::kCar && !config.include_cars) continue;
    const auto key = std::make_pair(a.type, a.id);
    auto [it, added] = actor_index.emplace(key, static_cast<uint32_t>(actor_of.size()));
    if (added) actor_of.push_back(key);
    const uint32_t idx = it->second;
    auto& last = last_kept[idx];
    if (last != nullptr && (last->position - a.position).norm() <= config.merge_distance &&
        std::abs(base::WrapAngle(last->heading - a.heading)) <= config.merge_heading &&
        last->height == a.height && last->width == a.width)
      continue;
    last = &a;
    Box b;
    b.center = a.position.head<2>().cast<float>();
    b.axis = Eigen::Vector2f(std::cos(static_cast<float>(a.heading)),
                             std::sin(static_cast<float>(a.heading)));
    const float w = static_cast<float>(a.width);
    const float along = a.type == ActorType::kPedestrian ? std::max(w, config.pedestrian_depth)
                                                         : w * config.car_length_ratio;
    b.half = Eigen::Vector2f(along / 2 + config.margin, w / 2 + config.margin);
    b.z_min = static_cast<float>(a.position.z()) - config.margin;
    b.z_max = static_cast<float>(a.position.z() + a.height) + config.margin;
    b.actor = idx;
    b.type = a.type;
    boxes.push_back(b);
  }
  for (const auto& [type, id] : actor_of)
    (type == ActorType::kPedestrian ? r.pedestrians_in_truth : r.cars_in_truth) += 1;
  r.boxes = boxes.size();

  // The grid: each box in every cell its footprint's bounding square touches.
  const float inv = 1.f / config.cell;
  std::unordered_map<int64_t, std::vector<uint32_t>> grid;
  for (uint32_t i = 0; i < boxes.size(); ++i) {
    const Box& b = boxes[i];
    const float reach = b.half.norm();
    const int64_t x0 = static_cast<int64_t>(std::floor((b.center.x() - reach) * inv));
    const int64_t x1 = static_cast<int64_t>(std::floor((b.center.x() + reach) * inv));
    const int64_t y0 = static_cast<int64_t>(std::floor((b.center.y() - reach) * inv));
    const int64_t y1 = static_cast<int64_t>(std::floor((b.center.y() + reach) * inv));
    for (int64_t x = x0; x <= x1; ++x)
      for (int64_t y = y0; y <= y1; ++y) {
        auto& cell = grid[Key(x, y)];
        if (cell.empty() || cell.back() != i) cell.push_back(i);
      }
  }

  std::vector<char> hit(actor_of.size(), 0);
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    if (!p.allFinite() || !(surface_distance[i] > config.min_surface_distance)) continue;
    ++r.candidates;
    const auto cell = grid.find(Key(static_cast<int64_t>(std::floor(p.x() * inv)),
                                    static_cast<int64_t>(std::floor(p.y() * inv))));
    if (cell == grid.end()) continue;
    bool pedestrian = false, car = false;
    for (uint32_t bi : cell->second) {
      const Box& b = boxes[bi];
      if (!Inside(b, p)) continue;
      hit[b.actor] = 1;
      (b.type == ActorType::kPedestrian ? pedestrian : car) = true;
    }
    // A point in a person's box and a car's (a person stepping out of one) is the person's.
    if (pedestrian) {
      r.pedestrian_indices.push_back(static_cast<uint32_t>(i));
    } else if (car) {
      r.car_indices.push_back(static_cast<uint32_t>(i));
    }
  }
  r.pedestrian_points = r.pedestrian_indices.size();
  r.car_points = r.car_indices.size();
  for (size_t k = 0; k < actor_of.size(); ++k)
    if (hit[k]) (actor_of[k].first == ActorType::kPedestrian ? r.pedestrians_hit : r.cars_hit) += 1;
  if (!points.empty()) {
    r.pedestrian_share =
        static_cast<double>(r.pedestrian_points) / static_cast<double>(points.size());
    r.car_share = static_cast<double>(r.car_points) / static_cast<double>(points.size());
  }
  return r;
}

}  // namespace navgraph::mapping
