#pragma once

// Merging the partial maps of several runs into one (paper Sec. 2.3, 6.2; `navgraph
// merge`, docs/mapping-merge.md). Each run is what mapping.mapper wrote: its optimised
// pose graph (vertex k = keyframe k) and its keyframes' static clouds. The first run's
// frame is the merged frame. Every later run is, in order:
//   1. aligned coarsely to the runs before it by their common territory — FPFH + 4-DOF
//      RANSAC on the maps (global_registration.hpp) — or, when the runs are already in one
//      frame (GNSS, the digital map), taken as it is;
//   2. refined by ICP of its map against theirs, coarse then fine, and rejected when too
//      little of it overlaps;
//   3. linked to them: every few keyframes, an ICP edge to the nearest earlier-run
//      keyframe's submap, verified like a loop closure and given a Cauchy kernel;
//   4. optimised with them as one pose graph (the runs' own edges kept; their loop edges
//      get the Cauchy kernel back, g2o files do not carry kernels).
// The map is then rebuilt from every keyframe at its optimised pose, run after run, so a
// later run's revisit update replaces what has changed since the earlier ones.
//
// Thread-compatible.

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "mapping/global_registration.hpp"
#include "mapping/icp.hpp"
#include "mapping/keyframe_io.hpp"
#include "mapping/map_builder.hpp"
#include "mapping/pose_graph.hpp"

namespace navgraph::mapping {

// One run's mapping output.
struct MapRun {
  std::string name;   // for messages and reports (the directory's name)
  PoseGraph3D graph;  // vertex ids = keyframe ids, in the run's map frame
  KeyframeSet keyframes;
};

// Reads <dir>/pose_graph.g2o and <dir>/keyframes/ (what mapping.mapper writes). Throws
// std::runtime_error naming the file for a missing or malformed file, and for keyframes
// without a vertex (or vertices without a keyframe). The keyframes' poses are the graph's.
MapRun ReadMapRun(const std::filesystem::path& dir);

struct MergeConfig {
  // Step 1. false: the runs are in one frame already; step 2 starts from identity.
  bool global_alignment = true;
  GlobalRegistrationConfig global;
  // The runs' maps for steps 1–2: keyframe clouds at their poses, downsampled [m].
  double map_voxel = 0.25;
  // Step 2: coarse then fine ICP of the run's map against the earlier runs' maps.
  CloudConfig coarse_cloud;  // 0.6 m voxels
  IcpConfig coarse_icp;      // correspondences within 3 m
  CloudConfig fine_cloud;    // 0.25 m voxels
  IcpConfig fine_icp;        // 0.5 m
  // The share of the run's map (fine ICP fitness) that must lie within the fine
  // correspondence distance of the earlier maps; below it the run shares no territory.
  double min_overlap = 0.1;
  // Step 3: every link_every-th keyframe of the run is linked to the nearest earlier-run
  // keyframe within link_radius [m], against its submap (submap_neighbours on each side).
  int link_every = 2;
  double link_radius = 8.0;
  int submap_neighbours = 2;
  CloudConfig link_cloud;  // 0.25 m
  IcpConfig link_icp;      // 1 m
  double link_min_fitness = 0.4;
  double link_max_rmse = 0.12;
  double link_max_correction = 1.5;          // [m] from the aligned estimate
  double effective_correspondences = 100.0;  // as IcpEdgeConfig (mapper.hpp)
  double kernel_delta = 1.0;                 // Cauchy δ of inter-run and loop edges
  // Step 4.
  OptimizerOptions optimizer;
  MergeConfig();  // sets the ICP sub-configs to the values above
};

std::string Validate(const MergeConfig& config);

struct MergeRunReport {
  std::string name;
  int keyframes = 0;
  int first_id = 0;                 // its keyframes' ids in the merged graph start here
  GlobalRegistrationResult global;  // step 1 (not run for the first run or without it)
  IcpResult coarse, fine;           // step 2
  Eigen::Isometry3d t_merged_run = Eigen::Isometry3d::Identity();  // after step 2
  int links_tried = 0, links_added = 0;
};

struct MergeResult {
  PoseGraph3D graph;                 // the joined graph, optimised; vertex id = merged keyframe id
  KeyframeSet keyframes;             // merged ids, optimised poses, run after run
  std::vector<int> run_of_keyframe;  // per keyframe: index into runs
  std::vector<MergeRunReport> runs;
  Summary summary;  // of the last optimisation
  double seconds = 0.0;
};

// Merges runs[0..n) (n >= 1) into runs[0]'s frame. Throws std::invalid_argument for an
// invalid config and std::runtime_error naming the run that cannot be aligned (no common
// territory with the runs before it) or whose optimisation fails. The mount of the merged
// keyframe set is the first run's.
// The runs are taken by value: their clouds move into the result (pass std::move(runs) to
// hold each cloud once).
MergeResult MergeRuns(std::vector<MapRun> runs, const MergeConfig& config = {});

// The map of a merge: every keyframe at its pose, in id order (later runs update earlier
// ones where they see through what was there).
MapBuilder BuildMergedMap(const MergeResult& result, const MapBuilderConfig& config);

}  // namespace navgraph::mapping
