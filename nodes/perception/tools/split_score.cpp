// How well the cluster split (perception/cluster_split.hpp, paper Sec. 4.1) separates what
// Euclidean clustering merged, scored against the simulator's ground truth
// (docs/perception-clustering.md, "On simulated scenes"):
//   build/tools/perception_split_score out/perception/test1/sensors.mcap ... --every 10
//
// The clusters are the front end's (perception/front_end.hpp) just before its split: ground
// removal, Euclidean clustering at 0.5 m, the stacked merge. Each goes through the splitter
// alone and its parts are compared with the truth of its points. An instance is the
// simulator's object id; instances whose points are mostly ground or kerb are not objects
// (remnants of the ground removal) and are ignored throughout.
//
// Merged: a cluster holding >= 2 objects with >= --min-points points each, at least one a
// pedestrian. "person+person" when >= 2 of them are pedestrians, else "person+object". It is
// separated when every such pedestrian has >= --share of its points (in the cluster) in one
// part that is >= --share that pedestrian, ground remnants in the part not counted (unless
// --ground-in-parts). Range: of the pedestrians' points' centroid.
//
// False split: a cluster of one object (no other object with --min-points points, and the
// object holding >= --single-share of the points of all objects, small ones included: two
// people of 20 and 9 points are no one-object cluster) cut into >= 2 parts of >= --min-points
// points each. Range: of the cluster's centroid.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "perception/cluster_split.hpp"
#include "perception/clusters.hpp"
#include "perception/front_end.hpp"
#include "perception/training/labelled_scans.hpp"

namespace {

namespace perception = navgraph::perception;
using navgraph::msgs::PointLabel;

constexpr int kRangeBins = 4;  // 0–10, 10–20, 20–30, >= 30 m
const char* const kRangeNames[kRangeBins] = {"0-10 m", "10-20 m", "20-30 m", ">=30 m"};

int RangeBin(double range) { return std::min(static_cast<int>(range / 10.0), kRangeBins - 1); }

enum Kind { kPersonPerson, kPersonObject, kKinds };
const char* const kKindNames[kKinds] = {"person+person", "person+object"};

enum Single { kPedestrian, kCar, kWall, kTreePoleBench, kOther, kSingles };
const char* const kSingleNames[kSingles] = {"pedestrian", "car", "wall/building", "tree/pole/bench",
                                            "other"};

Single SingleOf(uint16_t label) {
  switch (static_cast<PointLabel>(label)) {
    case PointLabel::kPedestrian:
      return kPedestrian;
    case PointLabel::kVehicle:
      return kCar;
    case PointLabel::kBuilding:
      return kWall;
    case PointLabel::kTrunk:
    case PointLabel::kVegetation:
    case PointLabel::kPole:
    case PointLabel::kBench:
    case PointLabel::kBollard:
      return kTreePoleBench;
    default:
      return kOther;
  }
}

struct Tally {
  uint64_t clusters = 0, hits = 0;  // hits: separated (merged) or cut (single)
  uint64_t people = 0, people_hits = 0;
  uint64_t examined = 0;  // clusters the splitter examined
};

double Rate(uint64_t hits, uint64_t of) {
  return of > 0 ? 100.0 * static_cast<double>(hits) / static_cast<double>(of) : 0.0;
}

// One object of a cluster: its id, majority label and points.
struct Object {
  uint32_t instance = 0;
  uint16_t label = 0;
  uint32_t count = 0;
  double sx = 0.0, sy = 0.0;  // sums of x, y
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Cluster split against the simulator's ground truth"};
  std::vector<std::string> logs;
  app.add_option("logs", logs, "Simulated logs (navgraph sim) with ground truth")->required();
  int every = 10;
  app.add_option("--every", every, "Score every n-th revolution");
  int max_scans = -1;
  app.add_option("--max-scans", max_scans, "Revolutions per log (-1 = all)");
  uint32_t min_points = 10;
  app.add_option("--min-points", min_points, "Points an object needs in a cluster to count");
  double share = 0.8;
  app.add_option("--share", share, "Share of a pedestrian in its part, and of its part");
  double single_share = 0.95;
  app.add_option("--single-share", single_share,
                 "Share of a one-object cluster's object points that its object holds");
  perception::FrontEndConfig front;
  perception::ClusterSplitConfig& split = front.splitter;
  app.add_option("--max-length", split.person_max_length);
  app.add_option("--max-width", split.person_max_width);
  app.add_option("--min-gap", split.min_gap);
  app.add_option("--min-gap-angle", split.min_gap_angle);
  app.add_option("--bin-width", split.bin_width);
  app.add_option("--ring-step", split.ring_step);
  app.add_option("--floor-height", split.floor_height);
  app.add_option("--group-max-length", split.group_max_length);
  app.add_option("--min-rings", split.person_min_rings);
  app.add_option("--min-occlusion-angle", split.min_occlusion_angle);
  app.add_option("--occluded-max-length", split.occluded_max_length);
  app.add_option("--min-stature", split.person_min_stature);
  app.add_option("--group-min-length", split.group_min_length);
  bool ground_in_parts = false;
  app.add_flag("--ground-in-parts", ground_in_parts,
               "Count ground remnants in a part's size when scoring its purity");
  std::string dump;
  app.add_option("--dump-missed", dump,
                 "Write the points of missed person+person clusters here (x y z ring instance)");
  std::string dump_cut;
  app.add_option("--dump-cut", dump_cut,
                 "Write the points of falsely split one-object clusters here (same columns)");
  CLI11_PARSE(app, argc, argv);

  front.split = false;  // the front end stops before the split; the score runs it
  perception::FrontEnd front_end(front);
  perception::ClusterSplitter splitter(front.splitter);
  perception::FrontEndFrame frame;
  perception::Clusters one, parts;
  std::vector<Object> objects;
  std::vector<uint32_t> object_of;  // per cluster point: its entry in objects
  std::vector<uint32_t> part_of;    // per cluster point: its part
  std::vector<uint32_t> part_hits;  // per part: points of one pedestrian
  std::vector<uint32_t> part_size;  // per part: points that are not ground remnants
  std::ofstream missed;
  if (!dump.empty()) missed.open(dump);
  std::ofstream cut;
  if (!dump_cut.empty()) cut.open(dump_cut);
  uint64_t dumped = 0, dumped_cut = 0;

  Tally merged[kKinds][kRangeBins] = {};
  Tally single[kSingles][kRangeBins] = {};
  uint64_t scans = 0, clusters_seen = 0, examined = 0;
  double split_seconds = 0.0;

  for (const std::string& log : logs) {
    perception::LabelledScanConfig config;
    config.every = every;
    config.max_scans = max_scans;
    perception::ReadLabelledScans(log, config, [&](perception::LabelledScan& scan) {
      ++scans;
      front_end.Process(scan.cloud.points, &frame);
      const std::vector<uint32_t>& to_scan = frame.ground.obstacle_indices;
      for (std::size_t k = 0; k < frame.clusters.size(); ++k) {
        const std::span<const uint32_t> cluster = frame.clusters[k];
        if (cluster.size() < 2 * static_cast<std::size_t>(min_points)) continue;
        ++clusters_seen;
        // The cluster's objects.
        objects.clear();
        object_of.assign(cluster.size(), 0);
        double cx = 0.0, cy = 0.0;
        for (std::size_t j = 0; j < cluster.size(); ++j) {
          const uint32_t i = to_scan[cluster[j]];
          const uint32_t instance = scan.instances[i];
          std::size_t o = 0;
          while (o < objects.size() && objects[o].instance != instance) ++o;
          if (o == objects.size()) objects.push_back({instance, 0, 0, 0.0, 0.0});
          Object& object = objects[o];
          ++object.count;
          const auto& p = frame.obstacles[cluster[j]];
          object.sx += p.x;
          object.sy += p.y;
          cx += p.x;
          cy += p.y;
          object_of[j] = static_cast<uint32_t>(o);
        }
        // Majority labels: a second pass per object (clusters hold few objects).
        for (std::size_t o = 0; o < objects.size(); ++o) {
          std::vector<std::pair<uint16_t, uint32_t>> votes;
          for (std::size_t j = 0; j < cluster.size(); ++j) {
            if (object_of[j] != o) continue;
            const uint16_t label = scan.labels[to_scan[cluster[j]]];
            auto it = std::find_if(votes.begin(), votes.end(),
                                   [&](const auto& v) { return v.first == label; });
            if (it == votes.end()) {
              votes.push_back({label, 1});
            } else {
              ++it->second;
            }
          }
          objects[o].label =
              std::max_element(votes.begin(), votes.end(), [](const auto& a, const auto& b) {
                return a.second < b.second;
              })->first;
        }
        auto is_remnant = [&](const Object& o) {
          return navgraph::msgs::IsGroundLabel(o.label) ||
                 o.label == static_cast<uint16_t>(PointLabel::kCurb);
        };
        auto is_object = [&](const Object& o) { return o.count >= min_points && !is_remnant(o); };
        int significant = 0, pedestrians = 0;
        double px = 0.0, py = 0.0, pn = 0.0;
        const Object* only = nullptr;
        uint32_t object_points = 0;  // of all objects, small ones included
        for (const Object& o : objects) {
          if (!is_remnant(o)) object_points += o.count;
          if (!is_object(o)) continue;
          ++significant;
          only = &o;
          if (o.label == static_cast<uint16_t>(PointLabel::kPedestrian)) {
            ++pedestrians;
            px += o.sx;
            py += o.sy;
            pn += o.count;
          }
        }
        const bool is_merged = significant >= 2 && pedestrians >= 1;
        const bool is_single =
            significant == 1 && only->count >= single_share * static_cast<double>(object_points);
        if (!is_merged && !is_single) continue;

        // The split of this cluster alone.
        one.clear();
        one.Add(cluster);
        const auto start = std::chrono::steady_clock::now();
        const perception::SplitStats stats = splitter.Split(frame.obstacles, one, &parts);
        split_seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        examined += stats.examined;
        // Part of each cluster point.
        part_of.assign(cluster.size(), 0);
        for (std::size_t r = 0; r < parts.size(); ++r) {
          for (const uint32_t i : parts[r]) {
            const auto j = static_cast<std::size_t>(
                std::lower_bound(cluster.begin(), cluster.end(), i) - cluster.begin());
            part_of[j] = static_cast<uint32_t>(r);
          }
        }

        if (is_merged) {
          const Kind kind = pedestrians >= 2 ? kPersonPerson : kPersonObject;
          Tally& tally = merged[kind][RangeBin(std::hypot(px / pn, py / pn))];
          ++tally.clusters;
          tally.examined += stats.examined;
          bool all = true;
          part_size.assign(parts.size(), 0);
          for (std::size_t j = 0; j < cluster.size(); ++j) {
            if (ground_in_parts || !is_remnant(objects[object_of[j]])) ++part_size[part_of[j]];
          }
          for (std::size_t o = 0; o < objects.size(); ++o) {
            const Object& object = objects[o];
            if (!is_object(object) ||
                object.label != static_cast<uint16_t>(PointLabel::kPedestrian)) {
              continue;
            }
            part_hits.assign(parts.size(), 0);
            for (std::size_t j = 0; j < cluster.size(); ++j) {
              if (object_of[j] == o) ++part_hits[part_of[j]];
            }
            bool separated = false;
            for (std::size_t r = 0; r < parts.size(); ++r) {
              separated = separated || (part_hits[r] >= share * object.count &&
                                        part_hits[r] >= share * part_size[r]);
            }
            ++tally.people;
            tally.people_hits += separated ? 1 : 0;
            all = all && separated;
          }
          tally.hits += all ? 1 : 0;
          if (!all && kind == kPersonPerson && missed.is_open()) {
            for (std::size_t j = 0; j < cluster.size(); ++j) {
              const auto& p = frame.obstacles[cluster[j]];
              missed << dumped << ' ' << p.x << ' ' << p.y << ' ' << p.z << ' ' << p.ring << ' '
                     << objects[object_of[j]].instance << ' ' << objects[object_of[j]].label << ' '
                     << part_of[j] << '\n';
            }
            ++dumped;
          }
        } else {
          const double n = static_cast<double>(cluster.size());
          Tally& tally = single[SingleOf(only->label)][RangeBin(std::hypot(cx / n, cy / n))];
          ++tally.clusters;
          tally.examined += stats.examined;
          uint32_t large = 0;
          for (std::size_t r = 0; r < parts.size(); ++r) {
            large += parts[r].size() >= min_points ? 1 : 0;
          }
          tally.hits += large >= 2 ? 1 : 0;
          if (large >= 2 && cut.is_open()) {
            for (std::size_t j = 0; j < cluster.size(); ++j) {
              const auto& p = frame.obstacles[cluster[j]];
              cut << dumped_cut << ' ' << p.x << ' ' << p.y << ' ' << p.z << ' ' << p.ring << ' '
                  << objects[object_of[j]].instance << ' ' << objects[object_of[j]].label << ' '
                  << part_of[j] << '\n';
            }
            ++dumped_cut;
          }
        }
      }
      return true;
    });
  }

  std::printf(
      "%llu revolutions (every %d), %llu clusters of >= %u points, %llu examined, "
      "split %.2f us per examined cluster\n",
      static_cast<unsigned long long>(scans), every, static_cast<unsigned long long>(clusters_seen),
      2 * min_points, static_cast<unsigned long long>(examined),
      examined > 0 ? 1e6 * split_seconds / static_cast<double>(examined) : 0.0);
  std::printf(
      "\nSplit rate of merged clusters (each pedestrian >= %.0f%% in one part >= %.0f%% "
      "its own)\n",
      100 * share, 100 * share);
  std::printf(
      "| kind | range | clusters | examined | separated | split rate | pedestrians | "
      "separated |\n|---|---|---|---|---|---|---|---|\n");
  for (int kind = 0; kind < kKinds; ++kind) {
    Tally all;
    for (int b = 0; b <= kRangeBins; ++b) {
      const Tally& t = b < kRangeBins ? merged[kind][b] : all;
      if (b < kRangeBins) {
        all.clusters += t.clusters;
        all.hits += t.hits;
        all.people += t.people;
        all.people_hits += t.people_hits;
        all.examined += t.examined;
      }
      std::printf("| %s | %s | %llu | %llu | %llu | %.1f %% | %llu | %.1f %% |\n", kKindNames[kind],
                  b < kRangeBins ? kRangeNames[b] : "all",
                  static_cast<unsigned long long>(t.clusters),
                  static_cast<unsigned long long>(t.examined),
                  static_cast<unsigned long long>(t.hits), Rate(t.hits, t.clusters),
                  static_cast<unsigned long long>(t.people), Rate(t.people_hits, t.people));
    }
  }
  std::printf("\nFalse split rate of one-object clusters (>= 2 parts of >= %u points)\n",
              min_points);
  std::printf(
      "| object | 0-10 m | 10-20 m | 20-30 m | >=30 m | all | examined |\n"
      "|---|---|---|---|---|---|---|\n");
  for (int s = 0; s < kSingles; ++s) {
    Tally all;
    std::printf("| %s |", kSingleNames[s]);
    for (int b = 0; b < kRangeBins; ++b) {
      const Tally& t = single[s][b];
      all.clusters += t.clusters;
      all.hits += t.hits;
      all.examined += t.examined;
      std::printf(" %llu / %llu |", static_cast<unsigned long long>(t.hits),
                  static_cast<unsigned long long>(t.clusters));
    }
    std::printf(" %llu / %llu (%.2f %%) | %llu |\n", static_cast<unsigned long long>(all.hits),
                static_cast<unsigned long long>(all.clusters), Rate(all.hits, all.clusters),
                static_cast<unsigned long long>(all.examined));
  }
  return 0;
}
