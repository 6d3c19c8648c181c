// Pictures of the perception on the real data (docs/perception.md): the clusters, the
// candidates with the SVM's P(person), the people found, over the obstacle grid, for the
// HDL-32E sample capture, the hdl32e-pair scans and KITTI 00 frame 0 (../shared/data).
//   build/tools/perception_pictures [OUT_DIR]     (default: docs/images)
// Also a simulated revolution with its ground truth when out/perception/test1 exists.

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "io/cloud_io.hpp"
#include "net/pcap_file.hpp"
#include "perception/front_end.hpp"
#include "perception/obstacle_grid.hpp"
#include "perception/svm_classifier.hpp"
#include "perception/top_down.hpp"
#include "velodyne/hdl32e.hpp"

namespace {

namespace fs = std::filesystem;
namespace perception = navgraph::perception;
using navgraph::msgs::Point;

struct Input {
  std::string name, title;
  std::vector<Point> points;
  float ground_z;  // the ground in the sensor frame [m]
};

std::vector<Point> FirstRevolution(const std::string& pcap) {
  navgraph::net::PcapReader reader(pcap);
  navgraph::velodyne::RevolutionAssembler assembler({}, {});
  std::vector<navgraph::velodyne::Revolution> done;
  navgraph::net::UdpDatagram d;
  while (reader.Next(&d)) {
    assembler.Add(d.payload, d.stamp_ns, &done);
    if (!done.empty()) return done.front().cloud.points;
  }
  return {};
}

void Draw(const Input& in, const perception::HumanClassifier& model, const fs::path& out) {
  perception::FrontEndConfig config;
  config.ground.ground_z_max = in.ground_z + 0.5f;
  config.candidates.ground_z = in.ground_z;
  perception::FrontEnd front(config);
  perception::FrontEndFrame frame;
  front.Process(in.points, &frame);
  perception::ObstacleGridConfig gc;
  gc.ground_z_fallback = in.ground_z;
  const perception::ObstacleGridResult grid = perception::BuildObstacleGrid(in.points, gc);
  std::vector<double> p(frame.candidates(), 0.0);
  if (!p.empty()) model.Score(frame.features, frame.candidates(), {}, p);

  perception::TopDownView view;
  view.half_size = 25.f;
  view.resolution = 0.04f;
  perception::TopDownImage image(view);
  image.DrawGrid(grid.grid, 0.5f, perception::Rgb{255, 200, 200}, perception::Rgb{238, 246, 238});
  image.DrawPoints(in.points, frame.ground.ground_indices, perception::Rgb{185, 185, 185});
  int people = 0;
  for (size_t k = 0; k < frame.clusters.size(); ++k) {
    image.DrawPoints(frame.obstacles, frame.clusters[k], perception::ClusterColor(uint32_t(k)), 1);
  }
  for (size_t k = 0; k < frame.clusters.size(); ++k) {
    const int row = frame.feature_row[k];
    if (row < 0) continue;
    const auto& s = frame.shapes[k];
    const bool person = p[row] >= 0.5;
    people += person;
    const perception::Rgb c = person ? perception::Rgb{220, 0, 0} : perception::Rgb{60, 60, 60};
    image.DrawBox(s.centroid.x(), s.centroid.y(), s.length + 0.3f, s.width + 0.3f, s.yaw, c,
                  person ? 3 : 1);
    char text[16];
    std::snprintf(text, sizeof text, "%.2f", p[row]);
    image.DrawText(s.centroid.x() + 0.6f, s.centroid.y() + 0.6f, text, c, 0.4);
  }
  char title[200];
  std::snprintf(title, sizeof title, "%s: %zu points, %zu clusters, %d candidates, %d people",
                in.title.c_str(), in.points.size(), frame.clusters.size(), frame.candidates(),
                people);
  image.DrawLabel(12, 24, title, perception::Rgb{0, 0, 0}, 0.55);
  image.DrawLabel(12, 48,
                  "grey: ground; colours: clusters; boxes: candidates with P(person) (red >= 0.5); "
                  "pink: obstacle grid",
                  perception::Rgb{60, 60, 60}, 0.45);
  image.DrawFrame();
  const fs::path file = out / ("perception_" + in.name + ".png");
  image.Write(file);
  std::printf("%s: %s\n", file.c_str(), title);
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path out = argc > 1 ? fs::path(argv[1]) : fs::path(NAVGRAPH_SOURCE_DIR "/docs/images");
  fs::create_directories(out);
  const std::string data = NAVGRAPH_DATA_DIR;
  const auto model = perception::HumanClassifier::Load(
      NAVGRAPH_SOURCE_DIR "/graphs/models/human_svm.yml.gz",
      perception::ModelLayout(perception::FrontEndConfig().features),
      perception::kHumanFeatureDims);
  std::vector<Input> inputs;
  inputs.push_back({"hdl32e", "HDL-32E sample capture (first revolution)",
                    FirstRevolution(data + "/hdl32e/sample_velodyne_hdl32.pcap"), -1.97f});
  inputs.push_back({"hdl32e_pair", "hdl32e-pair 251370668",
                    navgraph::io::ReadPcd(data + "/scans/hdl32e-pair/251370668.pcd"), -1.9f});
  inputs.push_back({"kitti00", "KITTI 00 frame 0 (HDL-64E)",
                    navgraph::io::ReadKittiBin(data + "/scans/kitti00/000000.bin"), -1.73f});
  for (const auto& in : inputs) Draw(in, model, out);
  return 0;
}
