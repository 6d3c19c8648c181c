// io.cloud_source: point clouds from files, so that a graph can run on recorded scans
// (KITTI .bin, PCD). The readers are cloud_io.cpp.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "io/cloud_io.hpp"
#include "io/register.hpp"
#include "navgraph/engine/registry.hpp"

namespace navgraph::io {
namespace {

namespace fs = std::filesystem;
using engine::AtLeast;
using engine::Between;

enum class CloudFormat { kAuto, kKitti, kPcd };

struct CloudSourceConfig {
  std::string path;                         // directory of scans, or a text file listing them
  CloudFormat format = CloudFormat::kAuto;  // auto: by extension (.bin = KITTI, .pcd)
  double rate_hz = 10.0;                    // stamps i / rate_hz when no times file [Hz]
  std::string times;  // optional file of stamps [s], one per line (KITTI times.txt)
  std::string frame_id = "lidar";
  double pace = 0.0;  // 0: as fast as possible; k: k x the stamps' rate
  int first = 0;      // index of the first scan to read
  int count = -1;     // number of scans; -1 = all
};

const engine::ConfigBinder<CloudSourceConfig>& Binder() {
  static const engine::ConfigBinder<CloudSourceConfig> binder = [] {
    engine::ConfigBinder<CloudSourceConfig> b;
    b.Required("path", &CloudSourceConfig::path,
               "Directory of scans (sorted by name) or a text file listing one scan per line")
        .Choice("format", &CloudSourceConfig::format,
                {{"auto", CloudFormat::kAuto},
                 {"kitti", CloudFormat::kKitti},
                 {"pcd", CloudFormat::kPcd}},
                "File format: auto picks by extension (.bin = KITTI float32 x y z r, .pcd)")
        .Param("rate_hz", &CloudSourceConfig::rate_hz, "Hz",
               "Scan rate giving the stamps when no times file", Between(1e-3, 1e4))
        .Param("times", &CloudSourceConfig::times, "",
               "Optional file of stamps in seconds, one line per scan (KITTI times.txt)")
        .Param("frame_id", &CloudSourceConfig::frame_id, "", "Frame id of the clouds")
        .Param("pace", &CloudSourceConfig::pace, "x",
               "Playback speed relative to the stamps; 0 = as fast as possible",
               Between(0.0, 1000.0))
        .Param("first", &CloudSourceConfig::first, "", "Index of the first scan", AtLeast(0))
        .Param("count", &CloudSourceConfig::count, "", "Number of scans to read; -1 = all",
               AtLeast(-1));
    return b;
  }();
  return binder;
}

bool IsScan(const fs::path& p, CloudFormat f) {
  const std::string ext = p.extension().string();
  if (f == CloudFormat::kKitti) return ext == ".bin";
  if (f == CloudFormat::kPcd) return ext == ".pcd";
  return ext == ".bin" || ext == ".pcd";
}

// The scan files the config names, in order. Throws naming the path.
std::vector<fs::path> ListScans(const CloudSourceConfig& c) {
  std::vector<fs::path> files;
  const fs::path path = c.path;
  if (fs::is_directory(path)) {
    for (const auto& e : fs::directory_iterator(path)) {
      if (e.is_regular_file() && IsScan(e.path(), c.format)) files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
  } else if (fs::is_regular_file(path)) {
    std::ifstream in(path);
    std::string line;
    int lineno = 0;
    while (std::getline(in, line)) {
      ++lineno;
      line.erase(line.find_last_not_of(" \t\r") + 1);
      if (line.empty() || line[0] == '#') continue;
      fs::path f = line;
      if (f.is_relative()) f = path.parent_path() / f;
      if (!fs::is_regular_file(f)) {
        throw std::runtime_error(path.string() + ":" + std::to_string(lineno) +
                                 ": no such scan file " + f.string());
      }
      files.push_back(f);
    }
  } else {
    throw std::runtime_error("path '" + c.path + "' is neither a directory nor a list file");
  }
  const size_t first = std::min(files.size(), static_cast<size_t>(c.first));
  files.erase(files.begin(), files.begin() + first);
  if (c.count >= 0 && files.size() > static_cast<size_t>(c.count)) files.resize(c.count);
  if (files.empty()) throw std::runtime_error("path '" + c.path + "' holds no scan files");
  return files;
}

std::vector<double> ReadTimes(const std::string& file, size_t first, size_t needed) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open times file '" + file + "'");
  std::vector<double> times;
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    line.erase(line.find_last_not_of(" \t\r") + 1);
    line.erase(0, line.find_first_not_of(" \t"));
    if (line.empty()) continue;
    const std::string where = file + ":" + std::to_string(lineno) + ": ";
    double t = 0;
    size_t used = 0;
    try {
      t = std::stod(line, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    // Stamps are int64 nanoseconds: finite, within +-292 years, and never going back.
    if (used != line.size() || !std::isfinite(t) || std::abs(t) > 9.2e9) {
      throw std::runtime_error(where + "not a time in seconds: '" + line + "'");
    }
    if (!times.empty() && t < times.back()) {
      throw std::runtime_error(where + "time " + line + " goes back from the line before");
    }
    times.push_back(t);
  }
  if (times.size() < first + needed) {
    throw std::runtime_error(file + ": " + std::to_string(times.size()) + " stamps for " +
                             std::to_string(first + needed) + " scans");
  }
  return {times.begin() + first, times.begin() + first + needed};
}

// Port indices: the order of the outputs RegisterCloudSourceNode declares.
constexpr int kOutCloud = 0;

// A replayed source: it never drops; the engine holds it back while the graph is busy.
class CloudSource : public engine::SourceNode {
 public:
  explicit CloudSource(CloudSourceConfig c) : config_(std::move(c)) {}

  void Open() override {
    files_ = ListScans(config_);
    if (!config_.times.empty()) times_ = ReadTimes(config_.times, config_.first, files_.size());
  }

  engine::PollResult Poll(engine::Emitter& out, const std::stop_token& stop) override {
    if (next_ >= files_.size()) return engine::PollResult::kEnd;
    // Advance first: under on_error: skip a file that fails to read is skipped, not
    // retried.
    const size_t index = next_++;
    const fs::path& file = files_[index];
    auto cloud = std::make_shared<msgs::PointCloud>();
    cloud->points = file.extension() == ".bin" ? ReadKittiBin(file) : ReadPcd(file);
    const double t = times_.empty() ? index / config_.rate_hz : times_[index];
    cloud->header.stamp_ns = static_cast<int64_t>(std::llround(t * 1e9));
    cloud->header.frame_id = config_.frame_id;
    cloud->header.seq = index;
    if (config_.pace > 0) Pace(t, stop);
    out.Emit(kOutCloud, std::move(cloud));
    return next_ < files_.size() ? engine::PollResult::kMore : engine::PollResult::kEnd;
  }

 private:
  // Waits until the wall clock reaches the stamp (scaled by pace), polling stop.
  void Pace(double stamp_s, const std::stop_token& stop) {
    using Clock = std::chrono::steady_clock;
    if (!paced_) {
      paced_ = true;
      start_ = Clock::now();
      first_stamp_ = stamp_s;
    }
    const auto due =
        start_ + std::chrono::duration_cast<Clock::duration>(
                     std::chrono::duration<double>((stamp_s - first_stamp_) / config_.pace));
    while (!stop.stop_requested() && Clock::now() < due) {
      std::this_thread::sleep_for(
          std::min<Clock::duration>(due - Clock::now(), std::chrono::milliseconds(20)));
    }
  }

  CloudSourceConfig config_;
  std::vector<fs::path> files_;
  std::vector<double> times_;
  size_t next_ = 0;
  bool paced_ = false;
  std::chrono::steady_clock::time_point start_;
  double first_stamp_ = 0;
};

}  // namespace

void RegisterCloudSourceNode(engine::Registry& registry) {
  engine::NodeType t;
  t.kind = "io.cloud_source";
  t.summary = "Point clouds from files: a KITTI .bin or PCD directory, or a list file";
  t.description =
      "Replays recorded scans in name order, one message per file, stamped from a times "
      "file or a fixed rate. A replay source: it never drops, the graph holds it back.";
  t.outputs = {engine::Port<msgs::PointCloud>("cloud", "One scan per file")};
  t.params = Binder().specs();
  t.source_mode = engine::SourceMode::kReplay;
  t.check = [](const engine::ParamValues& v) -> std::string {
    const CloudSourceConfig c = Binder().Build(v);
    if (!fs::exists(c.path)) return "path '" + c.path + "' does not exist";
    if (!c.times.empty() && !fs::is_regular_file(c.times))
      return "times file '" + c.times + "' does not exist";
    return "";
  };
  t.make_source = [](const engine::ParamValues& v) {
    return std::make_unique<CloudSource>(Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace navgraph::io
