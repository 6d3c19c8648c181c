#include "mapping/keyframe_io.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_set>

#include "io/cloud_io.hpp"
#include "navgraph/base/atomic_file.hpp"

namespace navgraph::mapping {
namespace {

namespace fs = std::filesystem;

constexpr const char* kMagic = "navgraph_keyframes";
constexpr int kVersion = 1;

void PutPose(std::ostream& out, const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.rotation());
  out << t.translation().x() << ' ' << t.translation().y() << ' ' << t.translation().z() << ' '
      << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w();
}

struct Line {
  std::string where;  // "<index>:<line>"
  std::vector<std::string> fields;
  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error(where + ": " + what);
  }
  template <typename T>
  T Number(size_t i, const char* name) const {
    const std::string& s = fields[i];
    T v{};
    if constexpr (std::is_floating_point_v<T>) {
      // from_chars for doubles is in GCC 12's libstdc++.
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec != std::errc() || end != s.data() + s.size())
        Fail(std::string(name) + " '" + s + "' is not a number");
      if (!std::isfinite(v)) Fail(std::string(name) + " '" + s + "' is not finite");
    } else {
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec != std::errc() || end != s.data() + s.size())
        Fail(std::string(name) + " '" + s + "' is not an integer");
    }
    return v;
  }
  Eigen::Isometry3d Pose(size_t first) const {
    const Eigen::Vector3d t(Number<double>(first, "tx"), Number<double>(first + 1, "ty"),
                            Number<double>(first + 2, "tz"));
    Eigen::Quaterniond q(Number<double>(first + 6, "qw"), Number<double>(first + 3, "qx"),
                         Number<double>(first + 4, "qy"), Number<double>(first + 5, "qz"));
    const double n = q.norm();
    if (!(n > 0.5 && n < 1.5)) Fail("the quaternion's norm " + std::to_string(n) + " is not ≈ 1");
    Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
    out.linear() = q.normalized().toRotationMatrix();
    out.translation() = t;
    return out;
  }
};

}  // namespace

namespace {

// write_cloud(i, path): writes keyframe i's cloud at path, or leaves the file that is
// there already.
void Write(const fs::path& dir, const Eigen::Isometry3d& mount,
           std::span<const MapBuilder::Keyframe> keyframes,
           const std::function<void(size_t, const fs::path&)>& write_cloud) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create the directory: " + ec.message());
  std::unordered_set<std::string> written;
  std::ostringstream index;
  index.precision(17);
  index << "# navgraph mapping keyframes: the sensor's pose in the run's map frame and its\n"
           "# static cloud in the sensor frame (docs/mapping-merge.md)\n"
        << kMagic << ' ' << kVersion << "\nMOUNT ";
  PutPose(index, mount);
  index << '\n';
  for (size_t i = 0; i < keyframes.size(); ++i) {
    const auto& k = keyframes[i];
    const std::string name = KeyframeFileName(k.id);
    write_cloud(i, dir / name);
    written.insert(name);
    index << "KEYFRAME " << k.id << ' ' << k.stamp_ns << ' ';
    PutPose(index, k.pose);
    index << ' ' << name << '\n';
  }
  // Keyframe clouds of an earlier write that this one does not list must not stay behind.
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with("kf_") && entry.path().extension() == ".pcd" && !written.count(name))
      fs::remove(entry.path(), ec);
  }
  const fs::path path = dir / "index.txt";
  if (const auto failure = base::WriteFileAtomically(path, index.str()))
    throw std::runtime_error(path.string() + ": " + failure->message());
}

}  // namespace

void WriteKeyframes(const fs::path& dir, const Eigen::Isometry3d& mount,
                    std::span<const MapBuilder::Keyframe> keyframes) {
  Write(dir, mount, keyframes, [&](size_t i, const fs::path& file) {
    if (keyframes[i].spilled)
      throw std::invalid_argument("WriteKeyframes: keyframe " + std::to_string(keyframes[i].id) +
                                  " is spilled; pass its MapBuilder");
    io::WritePcd(file, keyframes[i].cloud, /*binary=*/true);
  });
}

void WriteKeyframes(const fs::path& dir, const Eigen::Isometry3d& mount, MapBuilder& builder) {
  std::error_code ec;
  const bool in_place =
      !builder.config().spill_dir.empty() && fs::equivalent(builder.config().spill_dir, dir, ec);
  Write(dir, mount, builder.keyframes(), [&](size_t i, const fs::path& file) {
    if (in_place && fs::exists(file)) return;  // the builder wrote it when it was added
    io::WritePcd(file, builder.Cloud(i), /*binary=*/true);
  });
}

KeyframeSet ReadKeyframes(const fs::path& dir) {
  const fs::path path = dir / "index.txt";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot read (not a keyframes directory?)");
  KeyframeSet set;
  bool header = false, mount = false;
  std::string text;
  for (int number = 1; std::getline(in, text); ++number) {
    if (const auto hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    Line line{path.string() + ":" + std::to_string(number), {}};
    std::istringstream fields(text);
    for (std::string f; fields >> f;) line.fields.push_back(f);
    if (line.fields.empty()) continue;
    const std::string& tag = line.fields[0];
    if (!header) {
      if (tag != kMagic || line.fields.size() != 2)
        line.Fail("expected '" + std::string(kMagic) + " " + std::to_string(kVersion) +
                  "' first, found '" + tag + "'");
      if (line.Number<int>(1, "version") != kVersion)
        line.Fail("version " + line.fields[1] + " (this build reads " + std::to_string(kVersion) +
                  ")");
      header = true;
    } else if (tag == "MOUNT") {
      if (line.fields.size() != 8) line.Fail("MOUNT: expected 7 numbers, tx ty tz qx qy qz qw");
      set.mount = line.Pose(1);
      mount = true;
    } else if (tag == "KEYFRAME") {
      if (line.fields.size() != 11)
        line.Fail("KEYFRAME: expected id stamp_ns tx ty tz qx qy qz qw file");
      MapBuilder::Keyframe k;
      k.id = line.Number<uint64_t>(1, "id");
      k.stamp_ns = line.Number<int64_t>(2, "stamp_ns");
      if (!set.keyframes.empty() && k.id <= set.keyframes.back().id)
        line.Fail("KEYFRAME " + line.fields[1] + ": ids must increase (the one before is " +
                  std::to_string(set.keyframes.back().id) + ")");
      k.pose = line.Pose(3);
      const std::string& file = line.fields[10];
      if (file.find('/') != std::string::npos || file == "..")
        line.Fail("KEYFRAME " + line.fields[1] + ": file '" + file +
                  "' must be a name in the directory");
      if (!fs::exists(dir / file))
        line.Fail("KEYFRAME " + line.fields[1] + ": " + (dir / file).string() + " does not exist");
      k.cloud = io::ReadPcd(dir / file);
      set.keyframes.push_back(std::move(k));
    } else {
      line.Fail("unknown record '" + tag + "' (expected MOUNT or KEYFRAME)");
    }
  }
  if (!header) throw std::runtime_error(path.string() + ": empty (no '" + kMagic + "' line)");
  if (!mount) throw std::runtime_error(path.string() + ": no MOUNT line");
  return set;
}

}  // namespace navgraph::mapping
