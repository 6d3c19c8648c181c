#pragma once

// The local 2D grid of non-traversable cells of "Integrated Autonomous Navigation System and
// Automatic Large Scale 3D Map Construction", Sec. 4.2. One LIDAR revolution, in the sensor
// frame (z up), gives per cell of a square grid around the sensor the probability that the
// cell cannot be traversed, from three cues:
//
//   1. large height change: the min–max height spread of the cell's points, as the ground
//      removal of Sec. 4.1 (walls, poles, people, cars);
//   2. small height change: a PCA of the points of the cell's neighbourhood, whose surface
//      variation λ0 / (λ0 + λ1 + λ2) (Pauly et al., "Efficient simplification of point-sampled
//      surfaces", 2002) and plane tilt find the 10–15 cm curbs that min–max misses;
//   3. a different road-surface material: the cell's intensity, corrected for the angle of
//      incidence, against the intensity distribution of the surface the robot drives on,
//      learned online from the cells of a corridor along the robot's path (grass or gravel
//      beside asphalt or paving).
//
// Each cue gives P(non-traversable | that cue alone); the cues are combined as independent
// evidence, a sum of log-odds (a naive Bayes product, optionally tempered by a weight per
// cue). The paper's own text of Sec. 4.2 could not be consulted for its exact combination;
// docs/perception-grid.md says why this one was chosen. Heights are measured from a ground
// plane fitted to the low points near the robot, so a pitched robot or a tilted mount is
// fine.
//
// The work is two passes over the points (the lowest point of the near cells, from a third
// of the points, for the ground plane; then per-cell moments: count, Σx … Σzz, min and max
// z, Σ intensity) and one pass over the occupied cells (a 3×3 eigenproblem on the summed
// moments of each neighbourhood): 1.5–2 ms for a 69k-point revolution on one core (see
// docs/perception-grid.md).

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "navgraph/msgs/messages.hpp"

namespace navgraph::perception {

// Every cue turns its feature f into evidence with a threshold f0 and a softness s: it says
// the prior at f = f0 and moves towards ObstacleGridConfig::cue_obstacle_probability above
// it and cue_free_probability below it along tanh((f − f0) / s) in log-odds, 96% of the
// way at ±2 s. So f0 is the decision boundary of the cue alone.

// Cue 1, large height change: the cell's max z − min z.
struct HeightCueConfig {
  // f0 [m]. 0.15 m, as the ground removal's max_height_diff: above the 4–5 cm of spread that
  // 2 cm of range noise gives a cell of flat road and the 2.5 cm a 5° slope rises across a
  // 0.2 m cell. A 10 cm curb (14–15 cm with the noise) stays below it: curbs are left to the
  // curvature cue.
  float spread_threshold = 0.15f;
  // s [m].
  float spread_softness = 0.02f;
  // A cell with fewer points gives no height evidence [points]: one point has zero spread
  // whatever it hit.
  int min_points = 2;
};

// Cue 2, small height change: PCA of the points of the (2 radius_cells + 1)^2 cells around a
// cell. Its evidence is the larger of the two sub-cues below (curvature, tilt).
struct CurvatureCueConfig {
  // Half-width of the neighbourhood [cells]. 1 (0.6 m at 0.2 m cells) holds two or more
  // HDL-32E rings up to ≈6 m from a sensor 1.9 m up, and marks a band of about three cells
  // along a step.
  int radius_cells = 1;
  // A neighbourhood with fewer points gives no evidence [points].
  int min_points = 6;
  // f0 of the surface variation λ0 / (λ0 + λ1 + λ2). A flat 0.6 m patch with 1 cm of
  // vertical noise gives ≈0.002; a 10 cm step across its middle ≈0.01.
  float curvature_threshold = 0.005f;
  float curvature_softness = 0.001f;  // s
  // f0 of the tilt of the neighbourhood's plane from the ground plane [deg]. A plane fitted
  // across a step of height h over a patch of width w tilts by about atan(1.5 h / w) (14°
  // for 10 cm over 0.6 m); where the rings are sparse (two rings, one on each side of the
  // step) the points are coplanar and only the tilt shows the step. A drivable ramp stays
  // below it.
  float slope_threshold_deg = 11.f;
  float slope_softness_deg = 1.f;  // s [deg]
  // A cell whose own height spread is below this gets no curvature evidence [m]: the PCA
  // of a neighbourhood that only touches a step (or the foot of a wall) also marks the flat
  // cells beside it, a band about 2 radius_cells + 1 wide. 0 = off: at 0.05 the band halves
  // but curbs 4–8 m out are lost a third of the time (docs/perception-grid.md).
  float min_cell_spread = 0.f;
  // The neighbourhood is planar enough to have a normal when λ1 / λ2 is at least this. The
  // points of one ring lie on a line (λ1 ≈ λ0 ≈ 0) whose "normal" is any direction across
  // it; such neighbourhoods give no evidence instead of a random slope.
  float min_planarity = 0.05f;
};

// Cue 3, road-surface material: the cell's mean intensity against the surface the robot
// drives on. Intensities are first corrected for the angle of incidence on the ground plane:
// I' = I / (incidence_floor + (1 − incidence_floor) cos θ), cos θ = |n · p| / |p| at the
// cell's mean point p, which removes most of the fall of a surface's intensity with range. The
// reference is a histogram of ln I' of the flat cells in a corridor along the robot's path (ahead
// and behind it), kept across revolutions as an exponential moving average; a cell's distance from
// it is the z-score that a Gaussian with the same density ratio would give: d = sqrt(2 ln(peak /
// density(ln I'))), density smoothed by a Gaussian kernel (see kernel_sigma). A multi-modal
// reference (asphalt and the painted crossing the robot is driving over) is allowed.
struct MaterialCueConfig {
  // a in the incidence model above, in [0, 1]: 0 = Lambertian (I ∝ cos θ), 1 = no correction.
  // 0.3 matches the simulator (drivers/sim/core/lidar.cpp); fit it for a real sensor.
  float incidence_floor = 0.3f;
  // The cue reads the mean intensity of the points of the curvature cue's neighbourhood
  // (the same (2 radius_cells + 1)^2 cells): a cell crossed by the edge of one ring holds a
  // point or two, too few for a mean. A neighbourhood with fewer points gives no material
  // evidence [points].
  int min_points = 6;
  // Only cells with a height spread (of their own points) below this see the material cue
  // [m]: it is about the surface, not about what stands on it.
  float max_spread = 0.08f;
  // The reference: the cells of ObstacleGridConfig's corridor whose centre lies within
  // [reference_min_range, reference_max_range] of the sensor along it, ahead or behind [m].
  float reference_min_range = 3.f;
  float reference_max_range = 8.f;
  // Reference cells must lie within this of the ground height [m] (no car roofs).
  float ground_tolerance = 0.3f;
  // A revolution updates the reference only when at least this many corridor cells qualify;
  // until the first update the cue gives no evidence.
  int min_reference_cells = 20;
  // Weight of a revolution in the moving average, in (0, 1]; 1 forgets everything older. At
  // 10 Hz, 0.1 remembers about the last second of driving.
  float learning_rate = 0.1f;
  // Standard deviation of the smoothing kernel in ln-intensity [ln units] for a cell whose
  // mean is exact: what the reference's samples do not show (the incidence model's error
  // away from the corridor, its binning). A cell's own standard error (from the spread of
  // its neighbourhood's intensities) adds in quadrature, rounded up to one of six kernels
  // 1.5× apart, so a noisy far cell is held to a looser test than a dense near one.
  // 0.08 ≈ ±8%: paving (albedo 0.3) and grass (0.5) differ by ln 1.67 = 0.51.
  float kernel_sigma = 0.08f;
  // f0 and s of the distance d [σ].
  float distance_threshold = 3.f;
  float distance_softness = 0.5f;
};

struct ObstacleGridConfig {
  // Edge of a square cell [m].
  float resolution = 0.2f;
  // The grid covers [-half_size, half_size]^2 around the sensor [m] (its last row and
  // column reach past half_size when 2 half_size is not a multiple of resolution); points
  // outside are ignored. At 20 m the lowest ring of an HDL-32E 1.9 m up still puts several
  // points in a cell.
  float half_size = 20.f;
  // Points nearer than this to the sensor are ignored [m]: returns from the robot itself.
  float min_range = 1.f;

  // The ground plane, estimated per revolution from the lowest point of each cell whose
  // centre lies within [ground_min_radius, ground_max_radius] of the sensor [m] (the lowest
  // point of an obstacle's cell is usually the road at its foot): its tilt by least squares
  // through the cells near the median height, its height from the cells in the corridor
  // below. It absorbs the robot's pitch and roll and a tilted mount. A plane tilted more
  // than ground_max_tilt_deg [deg] is not believed (the level plane is kept); with fewer
  // than ground_min_cells cells the ground is level at ground_z_fallback [m, sensor frame].
  float ground_min_radius = 2.f;
  float ground_max_radius = 8.f;
  int ground_min_cells = 20;
  float ground_max_tilt_deg = 15.f;
  float ground_z_fallback = -1.9f;
  // Points higher than this above the ground plane are ignored [m]: what passes over the
  // robot (tree crowns, awnings) is not an obstacle to it.
  float max_obstacle_height = 2.f;
  // The corridor along the robot's path, ahead and behind it: the cells within
  // corridor_half_width [m] of the line through the sensor along corridor_heading (the
  // robot's forward axis in the sensor frame [rad], 0 = +x). It is the surface the robot
  // stands on: the ground's height is its level (a road between raised sidewalks has
  // other levels around it), and the material reference is learned from it.
  float corridor_heading = 0.f;
  float corridor_half_width = 1.2f;

  HeightCueConfig height;
  CurvatureCueConfig curvature;
  MaterialCueConfig material;

  // What a cue says far below its threshold (a clearly flat, same-material cell) and far
  // above it (a clear obstacle); free < prior < obstacle. With the defaults one firing cue
  // outweighs two calm ones (logit 0.97 − 2 · 0.41 = 2.7, P = 0.94) and three calm ones give
  // P = 0.23.
  float cue_free_probability = 0.4f;
  float cue_obstacle_probability = 0.97f;
  // Weights of the cues' log-odds (1 = naive Bayes; lower values for correlated cues; 0
  // switches a cue off).
  float height_weight = 1.f;
  float curvature_weight = 1.f;
  float material_weight = 1.f;
  // Prior P(non-traversable) of a cell with points; also what a cue without evidence says.
  float prior = 0.5f;
  // A cell counts as an obstacle in the result's counts when its P is above this.
  float obstacle_threshold = 0.5f;
  // Fill ObstacleGridResult::layers: eight full-grid float layers (1.3 MB at the defaults,
  // about 0.1 ms to write). false leaves them empty (a node that publishes the grid only).
  bool inspection_layers = true;
};

// Cells per side above which Validate rejects a config (4096^2 cells of moments are 1 GiB).
inline constexpr int kMaxObstacleGridCellsPerSide = 4096;

// Returns an empty string when config is usable, else one message per violated constraint
// (separated by "\n"), each naming the field, its value and the constraint, e.g.
// "resolution = -1. Violated constraint: 0 < resolution < inf".
std::string Validate(const ObstacleGridConfig& config);

// Per-cell layers for inspection (ObstacleGridConfig::inspection_layers), row-major like the
// grid; -1 where a value was not computed (no points, too few points, no reference yet, ...).
struct ObstacleGridLayers {
  std::vector<float> spread;             // max z − min z [m]
  std::vector<float> surface_variation;  // λ0 / (λ0 + λ1 + λ2) of the neighbourhood
  std::vector<float> slope_deg;          // tilt of the neighbourhood's plane [deg]
  std::vector<float> intensity;          // mean corrected intensity of the neighbourhood
  std::vector<float> material_distance;  // d against the reference [σ]
  // P(non-traversable | one cue); -1 where that cue gave no evidence.
  std::vector<float> height;
  std::vector<float> curvature;
  std::vector<float> material;
};

struct ObstacleGridResult {
  // P(non-traversable) per cell in [0, 1], -1 for a cell without points. width = height =
  // cells per side, cell (ix, iy) at cells[iy * width + ix], origin = the corner of cell
  // (0, 0) in the sensor frame, (-half_size, -half_size). The header is left for the caller.
  msgs::Grid2D grid;
  ObstacleGridLayers layers;

  // The ground plane used: its height under the sensor [m, sensor frame], unit normal and
  // tilt from the sensor's x–y plane [deg]. ground_estimated false: the level fallback.
  float ground_z = 0.f;
  std::array<float, 3> ground_normal{0.f, 0.f, 1.f};
  float ground_tilt_deg = 0.f;
  bool ground_estimated = false;
  bool material_reference_ready = false;
  std::size_t material_reference_cells = 0;  // corridor cells this revolution learned from
  float material_reference_mode = 0.f;       // corrected intensity at the reference's peak

  std::size_t points_used = 0;      // accumulated into a cell
  std::size_t points_invalid = 0;   // non-finite coordinate or intensity
  std::size_t points_outside = 0;   // outside the grid or nearer than min_range
  std::size_t points_overhead = 0;  // more than max_obstacle_height above the ground plane
  std::size_t known_cells = 0;      // cells with points
  std::size_t obstacle_cells = 0;   // known cells with P > obstacle_threshold
  // Known cells where that cue alone says P > obstacle_threshold.
  std::size_t height_cells = 0;
  std::size_t curvature_cells = 0;
  std::size_t material_cells = 0;
};

// Builds the grid of one revolution, keeping its buffers and the material reference between
// calls. Thread-compatible: Build mutates both, so use one instance per thread (or guard it);
// the result of a call depends on the revolutions before it through the reference only.
class ObstacleGridBuilder {
 public:
  // Throws std::invalid_argument with Validate's message when config is invalid.
  explicit ObstacleGridBuilder(const ObstacleGridConfig& config = {});

  // Fills *out, reusing its capacity. Points with a non-finite coordinate or intensity are
  // counted and ignored. cloud.size() must be below 2^32 (std::length_error otherwise).
  void Build(std::span<const msgs::Point> cloud, ObstacleGridResult* out);
  ObstacleGridResult Build(std::span<const msgs::Point> cloud);

  // Forgets the learned material reference (a new place, a new run).
  void ResetMaterialReference();

  const ObstacleGridConfig& config() const { return config_; }
  int cells_per_side() const { return static_cast<int>(side_); }

 private:
  // Moments of a cell's points below the overhead cut, x and y from the cell's centre, z
  // from the ground height under the sensor; one cache line, as pass 2 touches one per point.
  struct alignas(64) Cell {
    float n = 0.f;
    float sx = 0.f, sy = 0.f, sz = 0.f;
    float sxx = 0.f, sxy = 0.f, sxz = 0.f, syy = 0.f, syz = 0.f, szz = 0.f;
    float si = 0.f, sii = 0.f;       // Σ intensity, Σ intensity²; corrected after pass 2
    float min_z = 0.f, max_z = 0.f;  // sensor frame; valid when n > 0
  };
  // What the cues found in an occupied cell; evidence is NaN where a cue has none.
  struct CellCues {
    float spread = -1.f;
    float intensity = -1.f;       // of the neighbourhood; -1 with too few points
    float intensity_error = 0.f;  // standard error of its ln
    float variation = -1.f;
    float slope_deg = -1.f;
    float distance = -1.f;
    float evidence[3] = {kNoEvidence, kNoEvidence, kNoEvidence};  // log-odds − prior's
  };
  static constexpr float kNoEvidence = std::numeric_limits<float>::quiet_NaN();
  // Defined in obstacle_grid.cpp: what the stages of one Build call share (the grid's
  // geometry, the cues' shape, the ground plane), and the summed moments of a neighbourhood.
  struct Revolution;
  struct NeighbourhoodMoments;

  // The stages of Build, in the order it calls them.
  void CollectGroundVotes(std::span<const msgs::Point> cloud, const Revolution& rev);
  void FitGround(Revolution* rev, ObstacleGridResult* r);
  void AccumulateMoments(std::span<const msgs::Point> cloud, const Revolution& rev,
                         ObstacleGridResult* r);
  void ListOccupiedCells(ObstacleGridResult* r);
  void CorrectIncidence(const Revolution& rev);
  void ComputeHeightAndCurvatureCues(const Revolution& rev);
  void UpdateMaterialReference(const Revolution& rev, ObstacleGridResult* r);
  void PrepareOutputs(ObstacleGridResult* r) const;
  void FuseCues(const Revolution& rev, ObstacleGridResult* r);
  // Their helpers.
  NeighbourhoodMoments SumNeighbourhood(uint32_t c) const;
  void CurvatureCue(const NeighbourhoodMoments& s, const Revolution& rev, CellCues* cue) const;
  bool SeesMaterial(const CellCues& cue) const;
  void LearnReference(std::size_t samples);
  float MaterialDistance(float intensity, float error) const;

  ObstacleGridConfig config_;
  uint32_t side_ = 0;
  std::vector<Cell> cells_;              // side_^2; zero outside occupied_
  std::vector<float> raw_min_z_;         // side_^2; lowest point of any height, inf outside
                                         // touched_ (pass 1)
  std::vector<uint32_t> touched_;        // cells with a ground vote in the last revolution
  std::vector<uint32_t> occupied_;       // cells with points below the overhead cut, sorted
  std::vector<uint64_t> occupied_bits_;  // side_^2 bits; only set during pass 2
  std::vector<CellCues> cues_;           // per occupied_ entry
  std::vector<Eigen::Vector3f> votes_;   // ground votes: cell centre x, y, lowest z (scratch)
  std::vector<float> heights_;           // the ground fit's working space
  std::vector<float> kernel_;            // the material kernel's weights (scratch)
  std::vector<float> reference_;         // the material reference histogram (sums to 1)
  std::vector<float> revolution_;        // this revolution's corridor histogram (scratch)
  // d per kernel level and bin of the smoothed reference; empty: none yet.
  std::vector<float> distance_lut_;
  float reference_mode_ = 0.f;
};

// One-shot form of ObstacleGridBuilder::Build (no material reference from earlier
// revolutions). Throws std::invalid_argument when config is invalid.
ObstacleGridResult BuildObstacleGrid(std::span<const msgs::Point> cloud,
                                     const ObstacleGridConfig& config = {});

}  // namespace navgraph::perception
