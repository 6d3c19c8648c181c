// perception.ground_removal: the node adapter of the min–max ground removal (paper Sec.
// 4.1); the algorithm is in ground_removal.cpp and knows nothing of the engine.

#include <memory>

#include "navgraph/base/object_pool.hpp"
#include "navgraph/engine/registry.hpp"
#include "perception/ground_removal.hpp"
#include "perception/perception_nodes.hpp"
#include "perception/register.hpp"

namespace navgraph::perception {
namespace {

using engine::Between;

const engine::ConfigBinder<GroundRemovalConfig>& Binder() {
  static const engine::ConfigBinder<GroundRemovalConfig> binder = [] {
    engine::ConfigBinder<GroundRemovalConfig> b;
    b.Param("cell_size", &GroundRemovalConfig::cell_size, "m", "Edge of a square grid cell",
            Between(0.01, 10.0))
        .Param("max_height_diff", &GroundRemovalConfig::max_height_diff, "m",
               "A cell is ground when its max z - min z is below this", Between(0.0, 5.0))
        .Param("max_range", &GroundRemovalConfig::max_range, "m",
               "Half-width of the grid around the sensor; points beyond it are obstacles",
               Between(1.0, 1000.0))
        .Param("ground_z_max", &GroundRemovalConfig::ground_z_max, "m",
               "A cell whose min z is above this is never ground (car roofs); 1e9 disables")
        .Param("min_points_per_cell", &GroundRemovalConfig::min_points_per_cell, "",
               "Cells with fewer points are obstacles", Between(1, 1000000))
        .Param("point_tolerance", &GroundRemovalConfig::point_tolerance, "m",
               "0 = per cell only; else points of an obstacle cell at most this above its "
               "ground neighbours are ground",
               Between(0.0, 1.0));
    return b;
  }();
  return binder;
}

// Port indices: the order of the inputs and outputs RegisterGroundRemovalNode declares.
constexpr int kInCloud = 0;
constexpr int kOutObstacles = 0, kOutGround = 1;

// Pure per message, so it may run in parallel. Each call borrows a GroundRemover (and
// its grid) from a small pool: concurrent calls never share one, and a stream of scans
// allocates a grid per worker once instead of per scan.
class GroundRemovalNode : public engine::Node {
 public:
  explicit GroundRemovalNode(const GroundRemovalConfig& config) : config_(config) {}

  void Process(engine::ProcessContext& ctx) override {
    const auto cloud = ctx.Input<msgs::PointCloud>(kInCloud);
    const GroundRemovalResult result =
        pool_.Borrow([&] { return std::make_unique<GroundRemover>(config_); })
            ->Remove(cloud->points);
    ctx.Emit(kOutObstacles, SelectPoints(*cloud, result.obstacle_indices));
    ctx.Emit(kOutGround, SelectPoints(*cloud, result.ground_indices));
  }

 private:
  GroundRemovalConfig config_;
  base::ObjectPool<GroundRemover> pool_;
};

}  // namespace

void RegisterGroundRemovalNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "perception.ground_removal";
  t.summary = "Min-max ground removal on a 2D grid (paper Sec. 4.1)";
  t.description =
      "Projects the points on an x-y grid; a cell whose height spread (max z - min z) is "
      "below max_height_diff is ground and all its points go to `ground`, the others to "
      "`obstacles`. Works in the cloud's frame: z must point up.";
  t.inputs = {engine::Port<msgs::PointCloud>("cloud", "Points to classify (z up)")};
  t.outputs = {engine::Port<msgs::PointCloud>("obstacles", "Points of non-ground cells"),
               engine::Port<msgs::PointCloud>("ground", "Points of ground cells")};
  t.params = Binder().specs();
  t.parallel_safe = true;
  t.check = [](const engine::ParamValues& v) { return Validate(Binder().Build(v)); };
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<GroundRemovalNode>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::perception
