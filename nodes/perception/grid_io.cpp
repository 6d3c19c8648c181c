#include "perception/grid_io.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "navgraph/base/atomic_file.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::perception {
namespace {

namespace fs = std::filesystem;

// A PGM larger than this is refused before allocating (16384^2 pixels).
constexpr uint64_t kMaxPixels = uint64_t{1} << 28;

uint8_t UnknownValue(bool negate) { return negate ? 50 : 205; }

// The shortest text that reads back as the same value.
template <typename T>
std::string Shortest(T value) {
  char buffer[64];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  if (error != std::errc()) return std::to_string(value);
  return std::string(buffer, end);
}

// A file name as a YAML scalar: plain when it is safe, else double-quoted and escaped.
std::string YamlScalar(const std::string& text) {
  const bool plain = !text.empty() && text.front() != ' ' && text.back() != ' ' &&
                     text.find_first_of(":#'\"{}[],&*!|>%@`\\\t\n") == std::string::npos;
  if (plain) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') quoted += '\\';
    if (c == '\n') {
      quoted += "\\n";
      continue;
    }
    quoted += c;
  }
  return quoted + '"';
}

// Writes bytes to "<path>.tmp" and renames it over path; on failure removes the temporary
// file and throws, leaving path as it was.
void WriteAtomically(const fs::path& path, std::string_view bytes) {
  if (const auto failure = base::WriteFileAtomically(path, bytes, {.sync = true}))
    throw std::runtime_error("WriteMapServer: " + path.string() + ": " + failure->message());
}

void CheckWritable(const msgs::Grid2D& grid, const MapServerWriteOptions& options) {
  auto fail = [](const std::string& what) {
    throw std::invalid_argument("WriteMapServer: " + what);
  };
  if (grid.width == 0 || grid.height == 0) {
    fail(base::Violation(
        "grid.width", std::to_string(grid.width) + ", grid.height = " + std::to_string(grid.height),
        "width > 0 and height > 0"));
  }
  const uint64_t n = uint64_t{grid.width} * grid.height;
  if (n > kMaxPixels) fail("grid has " + std::to_string(n) + " cells, more than 2^28");
  if (grid.cells.size() != n) {
    fail(base::Violation("grid.cells.size()", grid.cells.size(),
                         "cells.size() == width * height = " + std::to_string(n)));
  }
  if (!(grid.resolution > 0.f && std::isfinite(grid.resolution))) {
    fail(base::Violation("grid.resolution", Shortest(grid.resolution), "0 < resolution < inf"));
  }
  if (!std::isfinite(grid.origin[0]) || !std::isfinite(grid.origin[1])) {
    fail(base::Violation("grid.origin",
                         "[" + Shortest(grid.origin[0]) + ", " + Shortest(grid.origin[1]) + "]",
                         "origin is finite"));
  }
  for (std::size_t i = 0; i < n; ++i) {
    const float p = grid.cells[i];
    if (!(p == -1.f || (p >= 0.f && p <= 1.f))) {
      fail(base::Violation("grid.cells[" + std::to_string(i) + "]", Shortest(p),
                           "cell in [0, 1] or -1 (unknown)"));
    }
  }
  if (!(options.free_thresh >= 0.0 && options.free_thresh <= options.occupied_thresh &&
        options.occupied_thresh <= 1.0)) {
    fail(base::Violation(
        "free_thresh",
        Shortest(options.free_thresh) + ", occupied_thresh = " + Shortest(options.occupied_thresh),
        "0 <= free_thresh <= occupied_thresh <= 1"));
  }
}

uint8_t EncodeCell(float p, const MapServerWriteOptions& options) {
  const uint8_t unknown = UnknownValue(options.negate);
  if (p < 0.f) return unknown;
  if (options.encoding == PgmEncoding::kTrinary) {
    if (p > options.occupied_thresh) return options.negate ? 255 : 0;
    if (p < options.free_thresh) return options.negate ? 1 : 254;
    return unknown;
  }
  const auto occupancy = static_cast<int>(std::lround(255.f * p));
  int value = options.negate ? occupancy : 255 - occupancy;
  if (value == unknown) ++value;  // 206 (negate: 51): a shade 1/255 lower (higher)
  return static_cast<uint8_t>(value);
}

// ---- reading ---------------------------------------------------------------------------

class PgmReader {
 public:
  PgmReader(std::string path, std::string bytes)
      : path_(std::move(path)), bytes_(std::move(bytes)) {}

  [[noreturn]] void Fail(std::size_t at, const std::string& what) const {
    throw std::runtime_error(path_ + ": byte " + std::to_string(at) + ": " + what);
  }

  // Skips whitespace and '#' comments (to the end of their line).
  void SkipSpace() {
    while (pos_ < bytes_.size()) {
      const char c = bytes_[pos_];
      if (c == '#') {
        while (pos_ < bytes_.size() && bytes_[pos_] != '\n' && bytes_[pos_] != '\r') ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f') {
        ++pos_;
      } else {
        break;
      }
    }
  }

  // A number: decimal digits after optional whitespace and comments. *start is the offset
  // of its first digit.
  uint64_t Number(const char* what, std::size_t* start_out = nullptr) {
    SkipSpace();
    const std::size_t start = pos_;
    if (start_out != nullptr) *start_out = start;
    uint64_t value = 0;
    while (pos_ < bytes_.size() && bytes_[pos_] >= '0' && bytes_[pos_] <= '9') {
      value = value * 10 + static_cast<uint64_t>(bytes_[pos_] - '0');
      if (value > (uint64_t{1} << 32)) Fail(start, std::string(what) + " is too large");
      ++pos_;
    }
    if (pos_ == start) {
      Fail(start, std::string("expected ") + what +
                      (pos_ < bytes_.size() ? ", found '" + std::string(1, bytes_[pos_]) + "'"
                                            : ", found the end of the file"));
    }
    return value;
  }

  std::vector<uint8_t> Read(uint32_t* width, uint32_t* height) {
    if (bytes_.size() < 2 || bytes_[0] != 'P' || (bytes_[1] != '5' && bytes_[1] != '2')) {
      Fail(0, "not a PGM: expected 'P5' (binary) or 'P2' (ASCII)");
    }
    const bool binary = bytes_[1] == '5';
    pos_ = 2;
    std::size_t width_at = 0;
    const uint64_t w = Number("the width", &width_at);
    const uint64_t h = Number("the height");
    if (w == 0 || h == 0 || w * h > kMaxPixels) {
      Fail(width_at, "image of " + std::to_string(w) + " x " + std::to_string(h) +
                         " pixels: expected 1 to 2^28 pixels");
    }
    std::size_t maxval_at = 0;
    const uint64_t maxval = Number("maxval", &maxval_at);
    if (maxval == 0 || maxval > 255) {
      Fail(maxval_at, "maxval " + std::to_string(maxval) + ": only 8-bit PGM (1..255) is read");
    }
    const std::size_t n = static_cast<std::size_t>(w * h);
    std::vector<uint8_t> pixels(n);
    if (binary) {
      // Exactly one whitespace byte separates maxval from the pixels.
      if (pos_ >= bytes_.size()) Fail(pos_, "expected whitespace after maxval");
      ++pos_;
      if (bytes_.size() - pos_ < n) {
        Fail(pos_, "expected " + std::to_string(n) + " bytes of pixels, the file ends after " +
                       std::to_string(bytes_.size() - pos_));
      }
      std::copy_n(bytes_.data() + pos_, n, pixels.data());
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        std::size_t at = 0;
        const uint64_t v = Number("a pixel value", &at);
        if (v > maxval) {
          Fail(at, "pixel value " + std::to_string(v) + " above maxval " + std::to_string(maxval));
        }
        pixels[i] = static_cast<uint8_t>(v);
      }
    }
    if (maxval != 255) {
      for (uint8_t& v : pixels) {
        v = static_cast<uint8_t>(std::min<uint64_t>(255, (v * 255 + maxval / 2) / maxval));
      }
    }
    *width = static_cast<uint32_t>(w);
    *height = static_cast<uint32_t>(h);
    return pixels;
  }

 private:
  std::string path_;
  std::string bytes_;
  std::size_t pos_ = 0;
};

std::string ReadFile(const fs::path& path, const std::string& context) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(context + path.string() + ": cannot open");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error(context + path.string() + ": read error");
  return bytes;
}

}  // namespace

void WriteMapServer(const msgs::Grid2D& grid, const std::string& yaml_path,
                    const MapServerWriteOptions& options) {
  if (yaml_path.empty()) throw std::invalid_argument("WriteMapServer: empty yaml_path");
  CheckWritable(grid, options);
  const fs::path yaml(yaml_path);
  const std::string image = options.image.empty() ? yaml.stem().string() + ".pgm" : options.image;
  const fs::path pgm = yaml.parent_path() / image;

  // Image row 0 is the top of the map: grid row height − 1.
  std::string bytes = "P5\n# navgraph obstacle grid\n" + std::to_string(grid.width) + " " +
                      std::to_string(grid.height) + "\n255\n";
  const std::size_t header = bytes.size();
  bytes.resize(header + std::size_t{grid.width} * grid.height);
  for (uint32_t row = 0; row < grid.height; ++row) {
    const uint32_t iy = grid.height - 1 - row;
    const float* cells = grid.cells.data() + std::size_t{iy} * grid.width;
    char* out = bytes.data() + header + std::size_t{row} * grid.width;
    for (uint32_t ix = 0; ix < grid.width; ++ix) {
      out[ix] = static_cast<char>(EncodeCell(cells[ix], options));
    }
  }
  WriteAtomically(pgm, bytes);

  std::ostringstream text;
  text << "image: " << YamlScalar(image) << "\n"
       << "mode: trinary\n"
       << "resolution: " << Shortest(grid.resolution) << "\n"
       << "origin: [" << Shortest(grid.origin[0]) << ", " << Shortest(grid.origin[1]) << ", 0]\n"
       << "negate: " << (options.negate ? 1 : 0) << "\n"
       << "occupied_thresh: " << Shortest(options.occupied_thresh) << "\n"
       << "free_thresh: " << Shortest(options.free_thresh) << "\n";
  WriteAtomically(yaml, text.str());
}

MapServerMap ReadMapServer(const std::string& yaml_path, MapServerInterpretation interpretation) {
  const std::string text = ReadFile(yaml_path, "ReadMapServer: ");
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(yaml_path + ":" + std::to_string(e.mark.line + 1) +
                             ": YAML error: " + e.msg);
  }
  auto where = [&](const YAML::Node& n) {
    return yaml_path + ":" + std::to_string(n.Mark().line + 1) + ": ";
  };
  if (!root.IsMap()) {
    throw std::runtime_error(yaml_path + ":1: not a map_server YAML (expected a map of keys)");
  }
  auto required = [&](const char* key) {
    const YAML::Node n = root[key];
    if (!n) throw std::runtime_error(yaml_path + ": missing key '" + key + "'");
    return n;
  };
  auto number = [&](const YAML::Node& n, const char* key) {
    double v = NAN;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      v = NAN;
    }
    if (!std::isfinite(v)) throw std::runtime_error(where(n) + key + ": expected a finite number");
    return v;
  };

  MapServerMap map;
  const YAML::Node image = required("image");
  if (!image.IsScalar() || image.Scalar().empty()) {
    throw std::runtime_error(where(image) + "image: expected a file name");
  }
  const fs::path image_path = fs::path(image.Scalar()).is_absolute()
                                  ? fs::path(image.Scalar())
                                  : fs::path(yaml_path).parent_path() / image.Scalar();
  map.image_path = image_path.string();

  const YAML::Node resolution = required("resolution");
  const double res = number(resolution, "resolution");
  if (!(res > 0.0)) throw std::runtime_error(where(resolution) + "resolution: expected > 0");

  const YAML::Node origin = required("origin");
  if (!origin.IsSequence() || origin.size() != 3) {
    throw std::runtime_error(where(origin) + "origin: expected [x, y, yaw]");
  }
  const double ox = number(origin[0], "origin[0]");
  const double oy = number(origin[1], "origin[1]");
  const double yaw = number(origin[2], "origin[2]");
  if (yaw != 0.0) {
    throw std::runtime_error(where(origin) + "origin: yaw = " + Shortest(yaw) +
                             ", but a Grid2D is axis-aligned (yaw 0 only)");
  }

  map.mode = "trinary";
  if (const YAML::Node mode = root["mode"]) {
    map.mode = mode.IsScalar() ? mode.Scalar() : "";
    if (map.mode != "trinary" && map.mode != "scale" && map.mode != "raw") {
      throw std::runtime_error(where(mode) + "mode: expected trinary, scale or raw");
    }
  }
  if (const YAML::Node negate = root["negate"]) {
    const std::string v = negate.IsScalar() ? negate.Scalar() : "";
    if (v == "0" || v == "false") {
      map.negate = false;
    } else if (v == "1" || v == "true") {
      map.negate = true;
    } else {
      throw std::runtime_error(where(negate) + "negate: expected 0 or 1");
    }
  }
  if (const YAML::Node n = root["occupied_thresh"]) {
    map.occupied_thresh = number(n, "occupied_thresh");
  }
  if (const YAML::Node n = root["free_thresh"]) map.free_thresh = number(n, "free_thresh");
  if (!(map.free_thresh >= 0.0 && map.free_thresh <= map.occupied_thresh &&
        map.occupied_thresh <= 1.0)) {
    throw std::runtime_error(where(root) + "free_thresh = " + Shortest(map.free_thresh) +
                             ", occupied_thresh = " + Shortest(map.occupied_thresh) +
                             ": expected 0 <= free_thresh <= occupied_thresh <= 1");
  }

  PgmReader reader(map.image_path, ReadFile(image_path, "ReadMapServer: " + yaml_path + ": "));
  uint32_t width = 0;
  uint32_t height = 0;
  const std::vector<uint8_t> pixels = reader.Read(&width, &height);

  msgs::Grid2D& grid = map.grid;
  grid.width = width;
  grid.height = height;
  grid.resolution = static_cast<float>(res);
  grid.origin = {ox, oy};
  grid.cells.resize(std::size_t{width} * height);
  const uint8_t unknown = UnknownValue(map.negate);
  const bool as_map_server = interpretation == MapServerInterpretation::kMapServer;
  for (uint32_t row = 0; row < height; ++row) {
    const uint32_t iy = height - 1 - row;
    const uint8_t* in = pixels.data() + std::size_t{row} * width;
    float* out = grid.cells.data() + std::size_t{iy} * width;
    for (uint32_t ix = 0; ix < width; ++ix) {
      const uint8_t v = in[ix];
      const double shade = map.negate ? v / 255.0 : (255 - v) / 255.0;
      float p;
      if (!as_map_server) {
        p = v == unknown ? -1.f : static_cast<float>(shade);
      } else if (map.mode == "raw") {
        p = v <= 100 ? static_cast<float>(v) / 100.f : -1.f;
      } else if (shade > map.occupied_thresh) {
        p = 1.f;
      } else if (shade < map.free_thresh) {
        p = 0.f;
      } else if (map.mode == "scale" && map.occupied_thresh > map.free_thresh) {
        p = static_cast<float>((shade - map.free_thresh) / (map.occupied_thresh - map.free_thresh));
      } else {
        p = -1.f;
      }
      out[ix] = p;
    }
  }
  return map;
}

}  // namespace navgraph::perception
