// Node adapter of the obstacle grid (paper Sec. 4.2); the algorithm is obstacle_grid.cpp,
// the map_server files grid_io.cpp.

#include <cstdio>
#include <filesystem>
#include <memory>

#include "navgraph/engine/registry.hpp"
#include "perception/grid_io.hpp"
#include "perception/obstacle_grid.hpp"
#include "perception/register.hpp"

namespace navgraph::perception {
namespace {

using engine::AtLeast;
using engine::Between;

struct GridNodeConfig {
  ObstacleGridConfig grid;
  std::string map_path;  // "" = no map_server files
  int map_every = 10;
};

const engine::ConfigBinder<GridNodeConfig>& Binder() {
  static const engine::ConfigBinder<GridNodeConfig> binder = [] {
    engine::ConfigBinder<GridNodeConfig> b;
    using C = GridNodeConfig;
    using G = ObstacleGridConfig;
    b.Param("resolution", &C::grid, &G::resolution, "m", "Edge of a grid cell", Between(0.01, 10.0))
        .Param("half_size", &C::grid, &G::half_size, "m",
               "The grid covers [-half_size, half_size]^2 around the sensor", Between(1.0, 500.0))
        .Param("ground_z_fallback", &C::grid, &G::ground_z_fallback, "m",
               "Ground height in the sensor frame when too few ground cells are seen to fit it",
               Between(-100.0, 100.0))
        .Param("max_obstacle_height", &C::grid, &G::max_obstacle_height, "m",
               "Points higher above the ground plane are overhead (awnings, crowns): ignored",
               Between(0.1, 100.0))
        .Param("height_threshold", &C::grid, &ObstacleGridConfig::height,
               &HeightCueConfig::spread_threshold, "m",
               "Large height change: a cell's max z - min z at which the cue fires",
               Between(0.001, 10.0))
        .Param("curvature_threshold", &C::grid, &ObstacleGridConfig::curvature,
               &CurvatureCueConfig::curvature_threshold, "",
               "Small height change: surface variation of the 3x3 neighbourhood at which the "
               "curvature cue fires (curbs)",
               Between(0.0, 1.0))
        .Param("material_threshold", &C::grid, &ObstacleGridConfig::material,
               &MaterialCueConfig::distance_threshold, "sigma",
               "Other surface material: intensity distance from the learned road surface at "
               "which the cue fires",
               Between(0.0, 100.0))
        .Param("height_weight", &C::grid, &G::height_weight, "", "Weight of the height cue",
               Between(0.0, 10.0))
        .Param("curvature_weight", &C::grid, &G::curvature_weight, "",
               "Weight of the curvature cue", Between(0.0, 10.0))
        .Param("material_weight", &C::grid, &G::material_weight, "",
               "Weight of the material cue (0 turns it off)", Between(0.0, 10.0))
        .Param("obstacle_threshold", &C::grid, &G::obstacle_threshold, "",
               "P(non-traversable) above which a cell counts as an obstacle", Between(0.0, 1.0))
        .Param("map_path", &C::map_path, "",
               "Also write ROS map_server YAML + PGM files into this directory (\"\" = no)")
        .Param("map_every", &C::map_every, "", "Write every n-th grid as map_server files",
               Between(1, 1000000));
    return b;
  }();
  return binder;
}

// Port indices: the order of the inputs and outputs RegisterObstacleGridNode declares.
constexpr int kInCloud = 0;
constexpr int kOutGrid = 0;

// Serial: the material cue learns the robot's own surface over the revolutions.
class ObstacleGridNode : public engine::Node {
 public:
  explicit ObstacleGridNode(const GridNodeConfig& config)
      : config_(config), builder_(config.grid) {}

  void Open() override {
    if (!config_.map_path.empty()) std::filesystem::create_directories(config_.map_path);
  }

  void Process(engine::ProcessContext& ctx) override {
    const auto cloud = ctx.Input<msgs::PointCloud>(kInCloud);
    builder_.Build(cloud->points, &result_);
    auto grid = std::make_shared<msgs::Grid2D>(result_.grid);
    grid->header = cloud->header;
    if (!config_.map_path.empty() && count_++ % config_.map_every == 0) {
      char name[64];
      std::snprintf(name, sizeof name, "grid_%06llu.yaml",
                    static_cast<unsigned long long>(cloud->header.seq));
      WriteMapServer(*grid, (std::filesystem::path(config_.map_path) / name).string());
    }
    ctx.Emit(kOutGrid, std::move(grid));
  }

 private:
  GridNodeConfig config_;
  ObstacleGridBuilder builder_;
  ObstacleGridResult result_;
  uint64_t count_ = 0;
};

}  // namespace

void RegisterObstacleGridNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "perception.obstacle_grid";
  t.summary = "Local 2D grid of non-traversable cells from three cues (paper Sec. 4.2)";
  t.description =
      "Per cell of a grid around the sensor, three cues of non-traversability: a large height "
      "change (max z - min z), a small one (PCA curvature and tilt of the 3x3 neighbourhood: "
      "curbs), and a road-surface material unlike the one the robot drives on (incidence-"
      "corrected intensity against a reference learned from the robot's corridor). Their "
      "likelihoods are combined as independent evidence in log-odds (docs/perception-grid.md). "
      "Emits P(non-traversable) per cell (-1 = no points), origin = corner of cell (0,0) in the "
      "cloud's frame; optionally writes ROS map_server YAML + PGM files.";
  t.inputs = {engine::Port<msgs::PointCloud>("cloud", "A whole revolution (ground and obstacles)")};
  t.outputs = {engine::Port<msgs::Grid2D>("grid", "P(non-traversable) per cell")};
  t.params = Binder().specs();
  t.parallel_safe = false;
  t.check = [](const engine::ParamValues& v) { return Validate(Binder().Build(v).grid); };
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<ObstacleGridNode>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::perception
