// perception.snapshot: top-down PNG pictures of what the perception sees, every n-th
// revolution — the static cloud, the removed people's points, the tracked people's boxes
// with id and velocity, and the obstacle grid beneath.

#include <cstdio>
#include <filesystem>
#include <memory>

#include "navgraph/base/atomic_file.hpp"
#include "navgraph/engine/registry.hpp"
#include "perception/perception_nodes.hpp"
#include "perception/register.hpp"
#include "perception/top_down.hpp"

namespace navgraph::perception {
namespace {

using engine::Between;

struct SnapshotConfig {
  std::string path;
  int every = 10;
  double half_size = 25.0;
  double resolution = 0.05;
  std::string prefix = "snapshot_";
};

const engine::ConfigBinder<SnapshotConfig>& Binder() {
  static const engine::ConfigBinder<SnapshotConfig> binder = [] {
    engine::ConfigBinder<SnapshotConfig> b;
    b.Required("path", &SnapshotConfig::path, "Output directory (created)")
        .Param("every", &SnapshotConfig::every, "",
               "Draw every n-th revolution, the first included", Between(1, 1000000))
        .Param("half_size", &SnapshotConfig::half_size, "m",
               "The picture covers this far around the sensor", Between(1.0, 200.0))
        .Param("resolution", &SnapshotConfig::resolution, "m", "Size of a pixel",
               Between(0.005, 1.0))
        .Param("prefix", &SnapshotConfig::prefix, "", "File name prefix");
    return b;
  }();
  return binder;
}

// Port indices: the order of the inputs RegisterSnapshotNode declares.
constexpr int kInCloud = 0, kInRemoved = 1, kInPeople = 2, kInGrid = 3;

// Serial (counts revolutions). Files are written to a temporary name and renamed.
class SnapshotNode : public engine::Node {
 public:
  explicit SnapshotNode(const SnapshotConfig& config) : config_(config) {}

  void Open() override { std::filesystem::create_directories(config_.path); }

  void Process(engine::ProcessContext& ctx) override {
    if (count_++ % config_.every != 0) return;
    const auto cloud = ctx.Input<msgs::PointCloud>(kInCloud);
    const auto removed = ctx.Input<msgs::PointCloud>(kInRemoved);
    const auto people = ctx.Input<msgs::Detections>(kInPeople);
    const auto grid = ctx.Input<msgs::Grid2D>(kInGrid);
    TopDownView view;
    view.half_size = static_cast<float>(config_.half_size);
    view.resolution = static_cast<float>(config_.resolution);
    TopDownImage image(view);
    if (grid) image.DrawGrid(*grid, 0.5f, Rgb{255, 190, 190}, Rgb{235, 245, 235});
    image.DrawPoints(cloud->points, Rgb{90, 90, 90});
    if (removed) image.DrawPoints(removed->points, Rgb{230, 20, 20}, 1);
    int shown = 0;
    if (people) {
      for (const msgs::Detection& d : people->detections) {
        const bool person = d.label == kPedestrianLabel;
        const Rgb c = person ? Rgb{200, 0, 0} : Rgb{230, 140, 0};
        image.DrawBox(d.centroid[0], d.centroid[1], d.size[0], d.size[1], d.yaw, c, 2);
        image.DrawArrow(d.centroid[0], d.centroid[1], d.centroid[0] + d.velocity[0],
                        d.centroid[1] + d.velocity[1], c, 2);
        char text[32];
        std::snprintf(text, sizeof text, "%u", d.id);
        image.DrawText(d.centroid[0] + 0.5f, d.centroid[1] + 0.5f, text, c);
        shown += person;
      }
    }
    char title[160];
    std::snprintf(title, sizeof title, "%s  revolution %llu  %d people tracked, %zu points removed",
                  ctx.node_name().c_str(), static_cast<unsigned long long>(cloud->header.seq),
                  shown, removed ? removed->points.size() : size_t{0});
    image.DrawLabel(12, 24, title, Rgb{0, 0, 0});
    image.DrawFrame();
    char name[64];
    std::snprintf(name, sizeof name, "%s%06llu.png", config_.prefix.c_str(),
                  static_cast<unsigned long long>(cloud->header.seq));
    const std::filesystem::path final_path = std::filesystem::path(config_.path) / name;
    const auto failure = base::WriteFileAtomicallyByName(
        final_path,
        [&](const std::filesystem::path& tmp) {
          image.Write(tmp);  // throws when it cannot
          return std::string();
        },
        {}, ".tmp.png");  // OpenCV picks the encoder by the extension
    if (failure) throw std::runtime_error(final_path.string() + ": " + failure->message());
  }

 private:
  SnapshotConfig config_;
  uint64_t count_ = 0;
};

}  // namespace

void RegisterSnapshotNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "perception.snapshot";
  t.summary = "Top-down PNG of the static cloud, removed people, tracks and obstacle grid";
  t.description =
      "Every n-th revolution, draws the cloud (grey; x up the picture) with the points a "
      "human remover took out (red), the tracked people's boxes with their id and a 1 s "
      "velocity arrow (red once confirmed, orange before), over the obstacle grid (pink = "
      "not traversable), and writes <path>/<prefix><seq>.png.";
  t.inputs = {engine::Port<msgs::PointCloud>("cloud", "Points to draw (e.g. the static cloud)"),
              engine::Port<msgs::PointCloud>("removed", "Removed people's points",
                                             /*required=*/false),
              engine::Port<msgs::Detections>("people", "Tracked people", /*required=*/false),
              engine::Port<msgs::Grid2D>("grid", "Obstacle grid", /*required=*/false)};
  t.params = Binder().specs();
  t.parallel_safe = false;
  t.join = engine::JoinPolicy::kNearestStamp;
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<SnapshotNode>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::perception
