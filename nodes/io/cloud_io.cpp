#include "io/cloud_io.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/PCLPointField.h>
#include <pcl/exceptions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "navgraph/base/atomic_file.hpp"

namespace navgraph::io {
namespace {

constexpr std::size_t kKittiRecordBytes = 4 * sizeof(float);

[[noreturn]] void Fail(std::string_view function, const std::filesystem::path& path,
                       std::string_view what) {
  throw std::runtime_error(std::string(function) + ": " + path.string() + ": " + std::string(what));
}

// Where one scalar field sits in a point record, and how to read it as float.
struct FieldReader {
  uint32_t offset = 0;
  uint8_t datatype = 0;

  float Read(const uint8_t* point) const {
    const uint8_t* src = point + offset;
    switch (datatype) {
      case pcl::PCLPointField::INT8:
        return static_cast<float>(Load<int8_t>(src));
      case pcl::PCLPointField::UINT8:
        return static_cast<float>(Load<uint8_t>(src));
      case pcl::PCLPointField::INT16:
        return static_cast<float>(Load<int16_t>(src));
      case pcl::PCLPointField::UINT16:
        return static_cast<float>(Load<uint16_t>(src));
      case pcl::PCLPointField::INT32:
        return static_cast<float>(Load<int32_t>(src));
      case pcl::PCLPointField::UINT32:
        return static_cast<float>(Load<uint32_t>(src));
      case pcl::PCLPointField::FLOAT32:
        return Load<float>(src);
      case pcl::PCLPointField::FLOAT64:
        return static_cast<float>(Load<double>(src));
      default:
        return 0.f;  // rejected by FindField
    }
  }

  template <typename T>
  static T Load(const uint8_t* src) {
    T value;
    std::memcpy(&value, src, sizeof(T));  // fields need not be aligned
    return value;
  }
};

std::size_t DatatypeSize(uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8:
    case pcl::PCLPointField::UINT8:
      return 1;
    case pcl::PCLPointField::INT16:
    case pcl::PCLPointField::UINT16:
      return 2;
    case pcl::PCLPointField::INT32:
    case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32:
      return 4;
    case pcl::PCLPointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

// The reader of field `name`, or nullopt when the cloud has no such numeric field that fits
// inside point_step.
std::optional<FieldReader> FindField(const pcl::PCLPointCloud2& cloud, std::string_view name) {
  for (const pcl::PCLPointField& field : cloud.fields) {
    if (field.name != name) continue;
    const std::size_t size = DatatypeSize(field.datatype);
    if (size == 0 || field.count < 1 || field.offset + size > cloud.point_step) {
      return std::nullopt;
    }
    return FieldReader{field.offset, field.datatype};
  }
  return std::nullopt;
}

uint16_t ToUint16(float value) {
  if (!(value >= 0.f)) return 0;  // also NaN
  if (value >= 65535.f) return 65535;
  return static_cast<uint16_t>(value);
}

// A PCLPointCloud2 with the fields of msgs::Point laid out as in memory (time included), so
// the points are copied in one block.
pcl::PCLPointCloud2 ToPclCloud(std::string_view function, const std::filesystem::path& path,
                               std::span<const msgs::Point> points) {
  // PCLPointCloud2::row_step is 32 bits.
  if (points.size() > UINT32_MAX / sizeof(msgs::Point)) {
    Fail(function, path, "too many points for one PCL cloud: " + std::to_string(points.size()));
  }
  auto field = [](const char* name, uint32_t offset, uint8_t datatype) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = offset;
    f.datatype = datatype;
    f.count = 1;
    return f;
  };
  pcl::PCLPointCloud2 cloud;
  cloud.fields = {
      field("x", offsetof(msgs::Point, x), pcl::PCLPointField::FLOAT32),
      field("y", offsetof(msgs::Point, y), pcl::PCLPointField::FLOAT32),
      field("z", offsetof(msgs::Point, z), pcl::PCLPointField::FLOAT32),
      field("intensity", offsetof(msgs::Point, intensity), pcl::PCLPointField::FLOAT32),
      field("time", offsetof(msgs::Point, time), pcl::PCLPointField::FLOAT32),
      field("ring", offsetof(msgs::Point, ring), pcl::PCLPointField::UINT16),
      field("label", offsetof(msgs::Point, label), pcl::PCLPointField::UINT16),
  };
  cloud.height = 1;
  cloud.width = static_cast<uint32_t>(points.size());
  cloud.point_step = sizeof(msgs::Point);
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_bigendian = false;
  cloud.is_dense = true;
  for (const msgs::Point& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      cloud.is_dense = false;
      break;
    }
  }
  const auto* bytes = reinterpret_cast<const uint8_t*>(points.data());
  cloud.data.assign(bytes, bytes + points.size_bytes());
  return cloud;
}

// Runs write(tmp_path) and renames the result over path; on any failure removes the
// temporary file and throws, leaving path as it was.
void WriteAtomically(std::string_view function, const std::filesystem::path& path,
                     const std::function<int(const std::string&)>& write) {
  if (path.empty()) throw std::runtime_error(std::string(function) + ": empty path");
  // PCL's writers close without fsync, and a rename of unsynced data can still leave an
  // empty file after a power loss: sync.
  const auto failure = base::WriteFileAtomicallyByName(
      path,
      [&](const std::filesystem::path& tmp) -> std::string {
        const int status = write(tmp.string());
        return status < 0 ? "PCL status " + std::to_string(status) : "";
      },
      {.sync = true});
  if (failure) Fail(function, path, failure->message());
}

// The header PLYWriter would write for cloud's fields, with zero vertices.
int WriteEmptyPly(const std::string& file, const pcl::PCLPointCloud2& cloud, bool binary) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << "ply\nformat " << (binary ? "binary_little_endian" : "ascii")
      << " 1.0\ncomment navgraph\nelement vertex 0\n";
  for (const pcl::PCLPointField& field : cloud.fields) {
    out << "property " << (field.datatype == pcl::PCLPointField::UINT16 ? "ushort" : "float") << ' '
        << field.name << '\n';
  }
  out << "end_header\n";
  out.close();
  return out ? 0 : -1;
}

}  // namespace

std::vector<msgs::Point> ReadKittiBin(const std::filesystem::path& path) {
  constexpr std::string_view kFunction = "ReadKittiBin";
  std::error_code error;
  const std::uintmax_t size = std::filesystem::file_size(path, error);
  if (error) Fail(kFunction, path, "cannot read: " + error.message());
  if (size % kKittiRecordBytes != 0) {
    const std::uintmax_t offset = size - size % kKittiRecordBytes;
    Fail(kFunction, path,
         "truncated record at byte offset " + std::to_string(offset) + " (file size " +
             std::to_string(size) + " bytes is not a multiple of " +
             std::to_string(kKittiRecordBytes) + ")");
  }
  const std::size_t num_points = size / kKittiRecordBytes;

  std::vector<float> raw(num_points * 4);
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(kFunction, path, "cannot open");
  in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) {
    // The file shrank after file_size (or a read error): report where reading stopped.
    Fail(
        kFunction, path,
        "short read at byte offset " + std::to_string(in.gcount()) + " of " + std::to_string(size));
  }

  std::vector<msgs::Point> points(num_points);
  for (std::size_t i = 0; i < num_points; ++i) {
    msgs::Point& p = points[i];
    p.x = raw[4 * i];
    p.y = raw[4 * i + 1];
    p.z = raw[4 * i + 2];
    p.intensity = raw[4 * i + 3];
  }
  return points;
}

std::vector<msgs::Point> ReadPcd(const std::filesystem::path& path) {
  constexpr std::string_view kFunction = "ReadPcd";
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) Fail(kFunction, path, "no such file");

  pcl::PCDReader reader;
  pcl::PCLPointCloud2 cloud;
  int status = -1;
  try {
    // PCL 1.13 dereferences fields[0] when reading a file whose header has no FIELDS (an
    // empty or non-PCD file; PCL issue #5854), so check the header first.
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0;
    int data_type = 0;
    unsigned int data_index = 0;
    if (reader.readHeader(path.string(), cloud, origin, orientation, version, data_type,
                          data_index) < 0) {
      Fail(kFunction, path, "cannot parse the PCD header");
    }
    if (cloud.fields.empty()) Fail(kFunction, path, "not a PCD file (no FIELDS in the header)");
    status = reader.read(path.string(), cloud);
  } catch (const pcl::PCLException& e) {
    Fail(kFunction, path, std::string("cannot parse: ") + e.what());
  }
  if (status < 0) {
    Fail(kFunction, path, "cannot parse as PCD (PCL status " + std::to_string(status) + ")");
  }
  if (cloud.is_bigendian) Fail(kFunction, path, "big-endian data is not supported");

  const std::optional<FieldReader> x = FindField(cloud, "x");
  const std::optional<FieldReader> y = FindField(cloud, "y");
  const std::optional<FieldReader> z = FindField(cloud, "z");
  if (!x || !y || !z) {
    std::string fields;
    for (const pcl::PCLPointField& f : cloud.fields) fields += (fields.empty() ? "" : " ") + f.name;
    Fail(kFunction, path, "needs numeric fields x y z, has: " + (fields.empty() ? "none" : fields));
  }
  const std::optional<FieldReader> intensity = FindField(cloud, "intensity");
  const std::optional<FieldReader> time = FindField(cloud, "time");
  const std::optional<FieldReader> ring = FindField(cloud, "ring");
  const std::optional<FieldReader> label = FindField(cloud, "label");

  const std::size_t width = cloud.width;
  const std::size_t height = cloud.height;
  if (cloud.row_step < width * cloud.point_step || cloud.data.size() < height * cloud.row_step) {
    Fail(kFunction, path, "inconsistent sizes (data shorter than height * row_step)");
  }
  std::vector<msgs::Point> points(width * height);
  for (std::size_t row = 0; row < height; ++row) {
    const uint8_t* record = cloud.data.data() + row * cloud.row_step;
    for (std::size_t col = 0; col < width; ++col, record += cloud.point_step) {
      msgs::Point& p = points[row * width + col];
      p.x = x->Read(record);
      p.y = y->Read(record);
      p.z = z->Read(record);
      if (intensity) p.intensity = intensity->Read(record);
      if (time) p.time = time->Read(record);
      if (ring) p.ring = ToUint16(ring->Read(record));
      if (label) p.label = ToUint16(label->Read(record));
    }
  }
  return points;
}

void WritePcd(const std::filesystem::path& path, std::span<const msgs::Point> points, bool binary) {
  const pcl::PCLPointCloud2 cloud = ToPclCloud("WritePcd", path, points);
  WriteAtomically("WritePcd", path, [&](const std::string& file) {
    pcl::PCDWriter writer;
    return binary ? writer.writeBinary(file, cloud)
                  : writer.writeASCII(file, cloud, Eigen::Vector4f::Zero(),
                                      Eigen::Quaternionf::Identity(), /*precision=*/9);
  });
}

void WritePly(const std::filesystem::path& path, std::span<const msgs::Point> points, bool binary) {
  const pcl::PCLPointCloud2 cloud = ToPclCloud("WritePly", path, points);
  WriteAtomically("WritePly", path, [&](const std::string& file) {
    if (points.empty()) return WriteEmptyPly(file, cloud, binary);  // PLYWriter refuses them
    // No camera element, so that other tools (CloudCompare, MeshLab, Open3D) see plain
    // vertices. The ascii precision argument is ignored by PCL 1.13 (6 digits).
    pcl::PLYWriter writer;
    return binary ? writer.writeBinary(file, cloud, Eigen::Vector4f::Zero(),
                                       Eigen::Quaternionf::Identity(), /*use_camera=*/false)
                  : writer.writeASCII(file, cloud, Eigen::Vector4f::Zero(),
                                      Eigen::Quaternionf::Identity(), /*precision=*/9,
                                      /*use_camera=*/false);
  });
}

}  // namespace navgraph::io
