// perception.human_remover: the node adapter of the human remover (paper Sec. 2.3,
// human_remover.cpp): the cloud without the points inside perception.tracker's people.

#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <vector>

#include "navgraph/engine/registry.hpp"
#include "perception/human_remover.hpp"
#include "perception/perception_nodes.hpp"
#include "perception/register.hpp"

namespace navgraph::perception {
namespace {

using engine::Between;

const engine::ConfigBinder<HumanRemoverConfig>& Binder() {
  static const engine::ConfigBinder<HumanRemoverConfig> binder = [] {
    engine::ConfigBinder<HumanRemoverConfig> b;
    using R = HumanRemoverConfig;
    b.Param("margin", &R::margin, "m", "Grown around each person's box in x-y", Between(0.0, 5.0))
        .Param("margin_below", &R::margin_below, "m",
               "Removed down to this far below the box (feet in ground cells)", Between(0.0, 5.0))
        .Param("margin_above", &R::margin_above, "m", "Removed up to this far above the box",
               Between(0.0, 5.0));
    return b;
  }();
  return binder;
}

// Port indices: the order of the inputs and outputs RegisterHumanRemoverNode declares.
constexpr int kInCloud = 0, kInPeople = 1;
constexpr int kOutStatic = 0, kOutPeople = 1;

// Pure per message: the people's boxes come with each cloud.
class HumanRemoverNode : public engine::Node {
 public:
  explicit HumanRemoverNode(const HumanRemoverConfig& config) : config_(config) {}

  void Process(engine::ProcessContext& ctx) override {
    const auto cloud = ctx.Input<msgs::PointCloud>(kInCloud);
    const auto people = ctx.Input<msgs::Detections>(kInPeople);
    std::vector<PersonRegion> regions;
    if (people) {
      for (const msgs::Detection& d : people->detections) {
        PersonRegion r;
        r.center = Eigen::Vector2f(d.centroid[0], d.centroid[1]);
        r.half_extent = Eigen::Vector2f(std::max(0.f, d.size[0] / 2), std::max(0.f, d.size[1] / 2));
        r.yaw = d.yaw;
        r.z_min = d.centroid[2] - std::max(0.f, d.size[2] / 2);
        r.z_max = d.centroid[2] + std::max(0.f, d.size[2] / 2);
        r.track_id = d.id;
        regions.push_back(r);
      }
    }
    RemovalResult result;
    RemoveHumans(cloud->points, regions, config_, &result);
    ctx.Emit(kOutStatic, SelectPoints(*cloud, result.kept));
    ctx.Emit(kOutPeople, SelectPoints(*cloud, result.removed));
  }

 private:
  HumanRemoverConfig config_;
};

}  // namespace

void RegisterHumanRemoverNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "perception.human_remover";
  t.summary = "The static cloud: the points of tracked people removed (paper Sec. 2.3)";
  t.description =
      "Removes from the cloud every point inside a person's box (perception.tracker's people, "
      "grown by the margins), so that maps are built without people in them. Emits the rest "
      "(static) and the removed points (people). Points with a non-finite coordinate are kept.";
  t.inputs = {engine::Port<msgs::PointCloud>("cloud", "A revolution (ground and obstacles)"),
              engine::Port<msgs::Detections>("people", "perception.tracker's people",
                                             /*required=*/false)};
  t.outputs = {engine::Port<msgs::PointCloud>("static", "The cloud without people"),
               engine::Port<msgs::PointCloud>("people", "The removed points")};
  t.params = Binder().specs();
  t.parallel_safe = true;
  t.join = engine::JoinPolicy::kNearestStamp;
  t.check = [](const engine::ParamValues& v) { return Validate(Binder().Build(v)); };
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<HumanRemoverNode>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::perception
