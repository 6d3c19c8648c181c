// Scores the perception against the simulator's ground truth on held-out scenes
// (docs/perception.md, "How it is scored"):
//   build/tools/perception_score out/perception/test1/sensors.mcap ...
// Ground removal: per point, ground (IsGroundLabel) is the positive class.

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "perception/front_end.hpp"
#include "perception/ground_removal.hpp"
#include "perception/human_remover.hpp"
#include "perception/obstacle_grid.hpp"
#include "perception/people_tracker.hpp"
#include "perception/svm_classifier.hpp"
#include "perception/training/labelled_scans.hpp"

namespace {

using navgraph::msgs::IsGroundLabel;
namespace perception = navgraph::perception;

struct Confusion {
  uint64_t tp = 0, fp = 0, fn = 0, tn = 0;
  double precision() const { return tp + fp ? double(tp) / double(tp + fp) : 0.0; }
  double recall() const { return tp + fn ? double(tp) / double(tp + fn) : 0.0; }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
};

// The human removal and the tracked people against the truth, on every revolution of a
// log in order (the tracker needs them all). Sensor poses: the simulator's truth (the
// graph uses dead reckoning; over a 120 s scene the difference is centimetres).
double g_candidate_threshold = 2.0;  // > 1: off

struct RemovalScore {
  uint64_t pedestrian_points = 0, pedestrian_left = 0;            // all ranges
  uint64_t pedestrian_points_near = 0, pedestrian_left_near = 0;  // within near_range
  uint64_t static_points = 0, static_kept = 0;
  uint64_t person_frames = 0, person_frames_found = 0;  // visible people within near_range
  uint64_t track_frames = 0, track_frames_person = 0;   // is_person tracks' regions
  uint64_t revolutions = 0;
  double seconds = 0;
};

bool Inside(const perception::PersonRegion& r, const perception::HumanRemoverConfig& c,
            const navgraph::msgs::Point& p) {
  const float dx = p.x - r.center.x(), dy = p.y - r.center.y();
  const float cs = std::cos(r.yaw), sn = std::sin(r.yaw);
  const float a = cs * dx + sn * dy, b = -sn * dx + cs * dy;
  return std::abs(a) <= r.half_extent.x() + c.margin &&
         std::abs(b) <= r.half_extent.y() + c.margin && p.z >= r.z_min - c.margin_below &&
         p.z <= r.z_max + c.margin_above;
}

void ScoreRemoval(const std::string& log, const perception::HumanClassifier& model,
                  float near_range, int max_scans, RemovalScore* out) {
  using navgraph::msgs::PointLabel;
  perception::LabelledScanConfig config;
  config.max_scans = max_scans;
  perception::FrontEnd front;
  perception::FrontEndFrame frame;
  perception::PeopleTracker tracker;
  const perception::HumanRemoverConfig remover;
  perception::RemovalResult removal;
  std::vector<perception::Observation> observations;
  perception::Clusters candidates;
  std::vector<double> probabilities;
  const auto t0 = std::chrono::steady_clock::now();
  perception::ReadLabelledScans(log, config, [&](perception::LabelledScan& s) {
    ++out->revolutions;
    front.Process(s.cloud.points, &frame);
    const int n = frame.candidates();
    probabilities.assign(n, 0.0);
    if (n > 0) model.Score(frame.features, n, {}, probabilities);
    perception::CandidateObservations(frame, probabilities, &observations, &candidates);
    const auto tracks = tracker.Update(s.cloud.header.stamp_ns, s.sensor_to_world, observations);
    auto regions =
        perception::RegionsFromTracks(tracks, observations, frame.obstacles, candidates, remover);
    if (g_candidate_threshold <= 1.0) {
      for (const auto& o : observations) {
        if (o.probability < g_candidate_threshold) continue;
        perception::PersonRegion r;
        if (perception::FitRegion(frame.obstacles, candidates[o.cluster], &r)) regions.push_back(r);
      }
    }
    perception::RemoveHumans(s.cloud.points, regions, remover, &removal);
    std::vector<uint8_t> removed(s.cloud.points.size(), 0);
    for (uint32_t i : removal.removed) removed[i] = 1;
    // Per point.
    std::map<uint32_t, std::pair<uint32_t, uint32_t>> people;  // instance -> (points, removed)
    std::map<uint32_t, double> people_range;
    for (size_t i = 0; i < s.cloud.points.size(); ++i) {
      const auto& p = s.cloud.points[i];
      const bool ped = s.labels[i] == uint16_t(PointLabel::kPedestrian);
      const bool near = std::hypot(p.x, p.y) <= near_range;
      if (ped) {
        ++out->pedestrian_points;
        out->pedestrian_left += !removed[i];
        if (near) {
          ++out->pedestrian_points_near;
          out->pedestrian_left_near += !removed[i];
        }
        auto& e = people[s.instances[i]];
        ++e.first;
        e.second += removed[i];
        people_range[s.instances[i]] += std::hypot(p.x, p.y);
      } else {
        ++out->static_points;
        out->static_kept += !removed[i];
      }
    }
    // Per person: a visible person (>= 10 points within near_range) is found when most of
    // their points are inside the regions of confirmed people.
    std::vector<uint8_t> in_person(s.cloud.points.size(), 0);
    for (const auto& r : regions) {
      const perception::Track* t = nullptr;
      for (const auto& tr : tracks) {
        if (tr.id == r.track_id) t = &tr;
      }
      if (!t || !t->is_person) continue;
      uint32_t inside = 0, ped = 0;
      for (uint32_t i : removal.removed) {
        if (Inside(r, remover, s.cloud.points[i])) {
          ++inside;
          in_person[i] = 1;
          ped += s.labels[i] == uint16_t(PointLabel::kPedestrian);
        }
      }
      if (inside == 0) continue;
      ++out->track_frames;
      out->track_frames_person += 2 * ped >= inside;
    }
    std::map<uint32_t, uint32_t> found_points;
    for (size_t i = 0; i < s.cloud.points.size(); ++i) {
      if (in_person[i] && s.labels[i] == uint16_t(PointLabel::kPedestrian)) {
        ++found_points[s.instances[i]];
      }
    }
    for (const auto& [id, e] : people) {
      if (e.first < 10 || people_range[id] / e.first > near_range) continue;
      ++out->person_frames;
      out->person_frames_found += 2 * found_points[id] >= e.first;
    }
    return true;
  });
  out->seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The obstacle grid against the truth of the points in each cell (within `range`):
// a wall cell holds a building's points, a curb cell a kerb face's; a free road or
// sidewalk cell only road/crossing (sidewalk) points and no obstacle point within
// `clearance` cells (the 3x3 neighbourhood of the curvature cue marks a band along every
// obstacle: it is reported apart, as "next to obstacles").
struct GridScore {
  uint64_t wall = 0, wall_hit = 0, curb = 0, curb_hit = 0;
  uint64_t road = 0, road_hit = 0, sidewalk = 0, sidewalk_hit = 0;
  uint64_t road_near = 0, road_near_hit = 0;  // free road cells next to an obstacle cell
};

void ScoreGrid(const perception::LabelledScan& s, perception::ObstacleGridBuilder& builder,
               float range, GridScore* g) {
  using navgraph::msgs::PointLabel;
  perception::ObstacleGridResult r;
  builder.Build(s.cloud.points, &r);
  const auto& grid = r.grid;
  const uint32_t w = grid.width, h = grid.height;
  enum : uint8_t {
    kNone = 0,
    kFreeRoad = 1,
    kFreeSidewalk = 2,
    kObstacle = 4,
    kWall = 8,
    kCurb = 16
  };
  std::vector<uint8_t> truth(size_t(w) * h, 0);
  for (size_t i = 0; i < s.cloud.points.size(); ++i) {
    const auto& p = s.cloud.points[i];
    if (!(std::hypot(p.x, p.y) <= range)) continue;
    const int ix = int(std::floor((p.x - grid.origin[0]) / grid.resolution));
    const int iy = int(std::floor((p.y - grid.origin[1]) / grid.resolution));
    if (ix < 0 || iy < 0 || ix >= int(w) || iy >= int(h)) continue;
    uint8_t& t = truth[size_t(iy) * w + ix];
    const auto l = static_cast<PointLabel>(s.labels[i]);
    if (l == PointLabel::kRoad || l == PointLabel::kCrossing) {
      t |= kFreeRoad;
    } else if (l == PointLabel::kSidewalk) {
      t |= kFreeSidewalk;
    } else if (l == PointLabel::kBuilding) {
      t |= kWall | kObstacle;
    } else if (l == PointLabel::kCurb) {
      t |= kCurb | kObstacle;
    } else if (!navgraph::msgs::IsGroundLabel(s.labels[i]) && l != PointLabel::kPedestrian) {
      t |= kObstacle;
    } else if (l == PointLabel::kGrass || l == PointLabel::kGravel || l == PointLabel::kGround) {
      t |= kObstacle;  // not where the robot drives: neither free road nor a scored obstacle
    }
  }
  for (uint32_t iy = 0; iy < h; ++iy) {
    for (uint32_t ix = 0; ix < w; ++ix) {
      const uint8_t t = truth[size_t(iy) * w + ix];
      if (t == kNone) continue;
      const bool hit = grid.cells[size_t(iy) * w + ix] > 0.5f;
      if (t & kWall) {
        ++g->wall;
        g->wall_hit += hit;
      }
      if (t & kCurb) {
        ++g->curb;
        g->curb_hit += hit;
      }
      if (t & kObstacle) continue;
      bool near = false;
      for (int dy = -2; dy <= 2 && !near; ++dy) {
        for (int dx = -2; dx <= 2; ++dx) {
          const int x = int(ix) + dx, y = int(iy) + dy;
          if (x < 0 || y < 0 || x >= int(w) || y >= int(h)) continue;
          if (truth[size_t(y) * w + x] & kObstacle) near = true;
        }
      }
      if (t == kFreeRoad) {
        if (near) {
          ++g->road_near;
          g->road_near_hit += hit;
        } else {
          ++g->road;
          g->road_hit += hit;
        }
      } else if (t == kFreeSidewalk && !near) {
        ++g->sidewalk;
        g->sidewalk_hit += hit;
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Perception scores on simulated logs with ground truth"};
  std::vector<std::string> logs;
  app.add_option("logs", logs, "Simulated logs (navgraph sim) to score on")->required();
  int every = 5;
  app.add_option("--every", every, "Score every n-th revolution");
  int max_scans = -1;
  app.add_option("--max-scans", max_scans, "Revolutions per log (-1 = all)");
  perception::GroundRemovalConfig ground = perception::FrontEndConfig().ground;
  app.add_option("--ground-cell", ground.cell_size);
  app.add_option("--ground-diff", ground.max_height_diff);
  app.add_option("--ground-z-max", ground.ground_z_max);
  app.add_option("--ground-tol", ground.point_tolerance);
  app.add_option("--ground-min-points", ground.min_points_per_cell);
  bool curb_is_ground = false;
  app.add_flag("--curb-is-ground", curb_is_ground, "Count kerb faces as ground");
  bool breakdown = false;
  app.add_flag("--breakdown", breakdown, "Errors by true class and range");
  std::string model_path = "graphs/models/human_svm.yml.gz";
  app.add_option("--model", model_path, "Classifier for the removal scores (\"\" = skip them)");
  float near_range = 20.f;
  app.add_option("--near", near_range, "Range of the near figures [m]");
  int removal_scans = -1;
  app.add_option("--removal-scans", removal_scans,
                 "Revolutions per log for the removal (-1 = all)");
  app.add_option("--remove-candidates", g_candidate_threshold,
                 "Also remove every candidate cluster with P(person) at least this (> 1 = off)");
  float grid_range = 15.f;
  app.add_option("--grid-range", grid_range, "Score grid cells within this range [m]");
  CLI11_PARSE(app, argc, argv);
  std::map<int, uint64_t> fp_by_label, fn_by_label, fn_by_range, all_by_label;

  perception::GroundRemover remover(ground);
  perception::ObstacleGridConfig grid_config;
  grid_config.ground_z_fallback = -1.5f;
  GridScore grid_total;
  perception::GroundRemovalResult gr;
  Confusion total;
  for (const std::string& log : logs) {
    Confusion c;
    GridScore gs;
    perception::ObstacleGridBuilder grid_builder(grid_config);
    perception::LabelledScanConfig config;
    config.every = every;
    config.max_scans = max_scans;
    const auto stats = perception::ReadLabelledScans(log, config, [&](perception::LabelledScan& s) {
      remover.Remove(s.cloud.points, &gr);
      ScoreGrid(s, grid_builder, grid_range, &gs);
      std::vector<uint8_t> is_ground(s.cloud.points.size(), 0);
      for (uint32_t i : gr.ground_indices) is_ground[i] = 1;
      for (size_t i = 0; i < is_ground.size(); ++i) {
        const bool truth =
            IsGroundLabel(s.labels[i]) ||
            (curb_is_ground && s.labels[i] == uint16_t(navgraph::msgs::PointLabel::kCurb));
        ++all_by_label[s.labels[i]];
        if (is_ground[i] != truth) {
          if (truth) {
            ++fn_by_label[s.labels[i]];
            const auto& p = s.cloud.points[i];
            ++fn_by_range[int(std::hypot(p.x, p.y) / 5) * 5];
          } else {
            ++fp_by_label[s.labels[i]];
          }
        }
        if (is_ground[i]) {
          ++(truth ? c.tp : c.fp);
        } else {
          ++(truth ? c.fn : c.tn);
        }
      }
      return true;
    });
    std::printf("%s: %llu revolutions scored; ground P %.4f R %.4f F1 %.4f\n", log.c_str(),
                (unsigned long long)stats.delivered, c.precision(), c.recall(), c.f1());
    auto rate = [](uint64_t a, uint64_t b) { return b ? double(a) / double(b) : 0.0; };
    std::printf(
        "  grid (within %.0f m): walls %.4f of %llu cells, curbs %.4f of %llu; obstacles "
        "on free road %.4f of %llu, on free sidewalk %.4f of %llu, on road next to "
        "obstacles %.4f of %llu\n",
        grid_range, rate(gs.wall_hit, gs.wall), (unsigned long long)gs.wall,
        rate(gs.curb_hit, gs.curb), (unsigned long long)gs.curb, rate(gs.road_hit, gs.road),
        (unsigned long long)gs.road, rate(gs.sidewalk_hit, gs.sidewalk),
        (unsigned long long)gs.sidewalk, rate(gs.road_near_hit, gs.road_near),
        (unsigned long long)gs.road_near);
    grid_total.wall += gs.wall, grid_total.wall_hit += gs.wall_hit;
    grid_total.curb += gs.curb, grid_total.curb_hit += gs.curb_hit;
    grid_total.road += gs.road, grid_total.road_hit += gs.road_hit;
    grid_total.sidewalk += gs.sidewalk, grid_total.sidewalk_hit += gs.sidewalk_hit;
    grid_total.road_near += gs.road_near, grid_total.road_near_hit += gs.road_near_hit;
    total.tp += c.tp;
    total.fp += c.fp;
    total.fn += c.fn;
    total.tn += c.tn;
  }
  std::printf("all: ground P %.4f R %.4f F1 %.4f\n", total.precision(), total.recall(), total.f1());
  if (!model_path.empty()) {
    const auto model = perception::HumanClassifier::Load(
        model_path, perception::ModelLayout(perception::FrontEndConfig().features),
        perception::kHumanFeatureDims);
    RemovalScore all;
    for (const std::string& log : logs) {
      RemovalScore r;
      ScoreRemoval(log, model, near_range, removal_scans, &r);
      auto share = [](uint64_t a, uint64_t b) { return b ? double(a) / double(b) : 0.0; };
      std::printf(
          "%s: %llu revolutions; pedestrian points left %.4f (within %.0f m %.4f); static "
          "points kept %.4f; people found %.4f (%llu person-frames within %.0f m); confirmed "
          "tracks on people %.4f (%llu track-frames); %.1f ms per revolution\n",
          log.c_str(), (unsigned long long)r.revolutions,
          share(r.pedestrian_left, r.pedestrian_points), near_range,
          share(r.pedestrian_left_near, r.pedestrian_points_near),
          share(r.static_kept, r.static_points), share(r.person_frames_found, r.person_frames),
          (unsigned long long)r.person_frames, near_range,
          share(r.track_frames_person, r.track_frames), (unsigned long long)r.track_frames,
          1e3 * r.seconds / std::max<uint64_t>(1, r.revolutions));
      all.pedestrian_points += r.pedestrian_points;
      all.pedestrian_left += r.pedestrian_left;
      all.pedestrian_points_near += r.pedestrian_points_near;
      all.pedestrian_left_near += r.pedestrian_left_near;
      all.static_points += r.static_points;
      all.static_kept += r.static_kept;
      all.person_frames += r.person_frames;
      all.person_frames_found += r.person_frames_found;
      all.track_frames += r.track_frames;
      all.track_frames_person += r.track_frames_person;
    }
    auto share = [](uint64_t a, uint64_t b) { return b ? double(a) / double(b) : 0.0; };
    std::printf(
        "all: removal rejection %.4f (within %.0f m %.4f), preservation %.4f; people found "
        "%.4f, confirmed tracks on people %.4f\n",
        1 - share(all.pedestrian_left, all.pedestrian_points), near_range,
        1 - share(all.pedestrian_left_near, all.pedestrian_points_near),
        share(all.static_kept, all.static_points),
        share(all.person_frames_found, all.person_frames),
        share(all.track_frames_person, all.track_frames));
  }
  if (breakdown) {
    for (auto [l, n] : fp_by_label)
      std::printf("obstacle label %2d called ground: %10llu of %10llu\n", l, (unsigned long long)n,
                  (unsigned long long)all_by_label[l]);
    for (auto [l, n] : fn_by_label)
      std::printf("ground label %2d called obstacle: %10llu of %10llu\n", l, (unsigned long long)n,
                  (unsigned long long)all_by_label[l]);
    for (auto [r, n] : fn_by_range)
      std::printf("ground called obstacle at %3d-%3d m: %10llu\n", r, r + 5, (unsigned long long)n);
  }
  return 0;
}
