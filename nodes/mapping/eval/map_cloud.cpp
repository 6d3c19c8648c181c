#include "mapping/eval/map_cloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/exceptions.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "io/cloud_io.hpp"

namespace navgraph::mapping {
namespace {

namespace fs = std::filesystem;

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

void Add(MapCloud& out, float x, float y, float z, float intensity) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
    ++out.non_finite;
    return;
  }
  out.points.emplace_back(x, y, z);
  out.intensity.push_back(intensity);
}

void ReadPly(const fs::path& path, MapCloud& out) {
  pcl::PCLPointCloud2 cloud;
  int status = -1;
  try {
    pcl::PLYReader reader;
    status = reader.read(path.string(), cloud);
  } catch (const pcl::PCLException& e) {
    throw std::runtime_error(path.string() + ": cannot parse as PLY: " + e.what());
  }
  if (status < 0)
    throw std::runtime_error(path.string() + ": cannot parse as PLY (PCL status " +
                             std::to_string(status) + ")");
  bool has_x = false, has_y = false, has_z = false, has_i = false;
  for (const auto& f : cloud.fields) {
    has_x |= f.name == "x";
    has_y |= f.name == "y";
    has_z |= f.name == "z";
    has_i |= f.name == "intensity";
  }
  if (!has_x || !has_y || !has_z)
    throw std::runtime_error(path.string() + ": PLY vertices need properties x y z");
  if (has_i) {
    pcl::PointCloud<pcl::PointXYZI> c;
    pcl::fromPCLPointCloud2(cloud, c);
    for (const auto& p : c.points) Add(out, p.x, p.y, p.z, p.intensity);
  } else {
    pcl::PointCloud<pcl::PointXYZ> c;
    pcl::fromPCLPointCloud2(cloud, c);
    for (const auto& p : c.points) Add(out, p.x, p.y, p.z, 0.f);
  }
}

void ReadFile(const fs::path& path, MapCloud& out) {
  const std::string ext = Lower(path.extension().string());
  if (ext == ".pcd") {
    for (const auto& p : io::ReadPcd(path)) Add(out, p.x, p.y, p.z, p.intensity);
  } else if (ext == ".ply") {
    ReadPly(path, out);
  } else {
    throw std::runtime_error(path.string() + ": not a map cloud (expected .pcd or .ply)");
  }
  out.files.push_back(path);
}

}  // namespace

MapCloud ReadMapCloud(const fs::path& path) {
  MapCloud out;
  std::error_code error;
  if (fs::is_directory(path, error)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(path, error)) {
      const std::string ext = Lower(e.path().extension().string());
      if (e.is_regular_file() && (ext == ".pcd" || ext == ".ply")) files.push_back(e.path());
    }
    if (error) throw std::runtime_error(path.string() + ": cannot list: " + error.message());
    if (files.empty()) throw std::runtime_error(path.string() + ": no .pcd or .ply files in it");
    std::sort(files.begin(), files.end());
    for (const auto& f : files) ReadFile(f, out);
    return out;
  }
  if (!fs::is_regular_file(path, error)) throw std::runtime_error(path.string() + ": no such file");
  ReadFile(path, out);
  return out;
}

}  // namespace navgraph::mapping
