// io.cloud_sink: point clouds to PCD or PLY files, which PCL, Open3D and CloudCompare
// open. The writers are cloud_io.cpp.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "io/cloud_io.hpp"
#include "io/register.hpp"
#include "navgraph/engine/registry.hpp"

namespace navgraph::io {
namespace {

namespace fs = std::filesystem;

enum class FileFormat { kPcd, kPly };
enum class SinkMode { kPerFrame, kAccumulate };

struct CloudSinkConfig {
  std::string path;  // per_frame: a directory; accumulate: the file
  FileFormat format = FileFormat::kPcd;
  SinkMode mode = SinkMode::kPerFrame;
  bool binary = true;
  std::string prefix;  // per_frame: file name prefix before the zero-padded seq
  int every = 1;       // write every n-th cloud received (1 = all)
};

const engine::ConfigBinder<CloudSinkConfig>& Binder() {
  static const engine::ConfigBinder<CloudSinkConfig> binder = [] {
    engine::ConfigBinder<CloudSinkConfig> b;
    b.Required("path", &CloudSinkConfig::path,
               "per_frame: output directory (created); accumulate: output file")
        .Choice("format", &CloudSinkConfig::format,
                {{"pcd", FileFormat::kPcd}, {"ply", FileFormat::kPly}}, "File format")
        .Choice("mode", &CloudSinkConfig::mode,
                {{"per_frame", SinkMode::kPerFrame}, {"accumulate", SinkMode::kAccumulate}},
                "One file per message (named by header.seq), or all points in one file written at "
                "close")
        .Param("binary", &CloudSinkConfig::binary, "", "Binary (true) or ASCII (false) encoding")
        .Param("prefix", &CloudSinkConfig::prefix, "", "per_frame: file name prefix")
        .Param("every", &CloudSinkConfig::every, "",
               "Keep every n-th cloud received, the first included (long logs: a sample)",
               engine::Between(1, 1000000));
    return b;
  }();
  return binder;
}

// Port indices: the order of the inputs RegisterCloudSinkNode declares.
constexpr int kInCloud = 0;

// Serial: it owns files. Every file is written whole and renamed into place, so what
// is on disk is always complete; accumulate mode writes at Close, which the engine
// also calls on Ctrl-C.
class CloudSink : public engine::Node {
 public:
  explicit CloudSink(CloudSinkConfig c) : config_(std::move(c)) {}

  void Open() override {
    const fs::path dir = config_.mode == SinkMode::kPerFrame ? fs::path(config_.path)
                                                             : fs::path(config_.path).parent_path();
    if (!dir.empty()) fs::create_directories(dir);
  }

  void Process(engine::ProcessContext& ctx) override {
    const auto cloud = ctx.Input<msgs::PointCloud>(kInCloud);
    if (received_++ % static_cast<uint64_t>(config_.every) != 0) return;
    if (config_.mode == SinkMode::kAccumulate) {
      points_.insert(points_.end(), cloud->points.begin(), cloud->points.end());
      return;
    }
    char name[32];
    std::snprintf(name, sizeof name, "%06llu", static_cast<unsigned long long>(cloud->header.seq));
    Write(fs::path(config_.path) / (config_.prefix + name + Extension()), cloud->points);
  }

  void Close(engine::Emitter&) override {
    if (config_.mode == SinkMode::kAccumulate) Write(config_.path, points_);
  }

 private:
  std::string Extension() const { return config_.format == FileFormat::kPcd ? ".pcd" : ".ply"; }
  void Write(const fs::path& file, const std::vector<msgs::Point>& points) const {
    if (config_.format == FileFormat::kPcd) {
      WritePcd(file, points, config_.binary);
    } else {
      WritePly(file, points, config_.binary);
    }
  }

  CloudSinkConfig config_;
  std::vector<msgs::Point> points_;
  uint64_t received_ = 0;
};

}  // namespace

void RegisterCloudSinkNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "io.cloud_sink";
  t.summary = "Writes point clouds as PCD or PLY, per frame or accumulated";
  t.description =
      "Each file is written to a temporary name and renamed, so a file on disk is always "
      "complete. In accumulate mode all points go to one file at close (also on Ctrl-C).";
  t.inputs = {engine::Port<msgs::PointCloud>("cloud", "Clouds to write")};
  t.params = Binder().specs();
  t.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<CloudSink>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::io
