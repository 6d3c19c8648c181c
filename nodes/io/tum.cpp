#include "io/tum.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "navgraph/base/atomic_file.hpp"
#include "navgraph/base/read_file.hpp"
#include "navgraph/base/text_lines.hpp"

namespace navgraph::io {
namespace {

[[noreturn]] void Fail(const std::string& source, size_t line, const std::string& what) {
  throw std::runtime_error(source + ":" + std::to_string(line) + ": " + what);
}

// "1780304400.123456789" -> ns exactly (decimal digits past the ninth are rounded); a stamp
// in another notation (exponent) goes through a double. False if not a number or out of
// the int64 range of nanoseconds (±292 years).
bool ParseStamp(std::string_view token, int64_t* ns) {
  const bool exponent = token.find_first_of("eE") != std::string_view::npos;
  if (!exponent) {
    size_t i = 0;
    bool negative = false;
    if (i < token.size() && (token[i] == '-' || token[i] == '+')) negative = token[i++] == '-';
    const size_t int_begin = i;
    while (i < token.size() && token[i] >= '0' && token[i] <= '9') ++i;
    const size_t int_end = i;
    size_t frac_begin = i, frac_end = i;
    if (i < token.size() && token[i] == '.') {
      frac_begin = ++i;
      while (i < token.size() && token[i] >= '0' && token[i] <= '9') ++i;
      frac_end = i;
    }
    if (i != token.size() || (int_end == int_begin && frac_end == frac_begin)) return false;
    if (int_end - int_begin > 10) return false;  // > 9999999999 s does not fit
    int64_t seconds = 0;
    for (size_t k = int_begin; k < int_end; ++k) seconds = seconds * 10 + (token[k] - '0');
    int64_t frac = 0;
    int digits = 0;
    for (size_t k = frac_begin; k < frac_end && digits < 9; ++k, ++digits)
      frac = frac * 10 + (token[k] - '0');
    for (; digits < 9; ++digits) frac *= 10;
    if (frac_end - frac_begin > 9 && token[frac_begin + 9] >= '5') ++frac;
    constexpr int64_t kMaxSeconds = std::numeric_limits<int64_t>::max() / 1'000'000'000 - 1;
    if (seconds > kMaxSeconds) return false;
    const int64_t value = seconds * 1'000'000'000 + frac;
    *ns = negative ? -value : value;
    return true;
  }
  const std::string s(token);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v)) return false;
  if (std::abs(v) > 9.2e9) return false;
  *ns = std::llround(v * 1e9);
  return true;
}

bool ParseDouble(std::string_view token, double* v) {
  const std::string s(token);
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && !s.empty() && errno != ERANGE;
}

}  // namespace

Eigen::Isometry3d TrajectoryPoint::pose() const {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = orientation.normalized().toRotationMatrix();
  p.translation() = position;
  return p;
}

TrajectoryPoint TrajectoryPoint::FromPose(int64_t stamp_ns, const Eigen::Isometry3d& pose) {
  TrajectoryPoint t;
  t.stamp_ns = stamp_ns;
  t.position = pose.translation();
  t.orientation = Eigen::Quaterniond(pose.linear()).normalized();
  return t;
}

std::string FormatTumLine(int64_t stamp_ns, const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  // Sign and magnitude apart, so that -0.5 s prints "-0.500000000", not "0.-500000000".
  const bool negative = stamp_ns < 0;
  const uint64_t magnitude =
      negative ? static_cast<uint64_t>(-(stamp_ns + 1)) + 1 : static_cast<uint64_t>(stamp_ns);
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s%llu.%09llu %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n",
                negative ? "-" : "", static_cast<unsigned long long>(magnitude / 1'000'000'000),
                static_cast<unsigned long long>(magnitude % 1'000'000'000), t.x(), t.y(), t.z(),
                q.x(), q.y(), q.z(), q.w());
  return buf;
}

std::vector<TrajectoryPoint> ParseTum(std::string_view text, const std::string& source) {
  std::vector<TrajectoryPoint> out;
  for (base::TextLines lines(text); lines.Next();) {
    const std::string_view line = lines.line();
    const size_t line_no = lines.number();
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos || line[first] == '#') continue;
    // Fields separated by blanks or commas (evo accepts both).
    std::vector<std::string_view> tokens;
    size_t i = first;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == ',')) ++i;
      if (i >= line.size()) break;
      size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != ',') ++j;
      tokens.push_back(line.substr(i, j - i));
      i = j;
    }
    if (tokens.size() != 8)
      Fail(source, line_no,
           "expected 8 fields 'timestamp tx ty tz qx qy qz qw', found " +
               std::to_string(tokens.size()));
    TrajectoryPoint p;
    if (!ParseStamp(tokens[0], &p.stamp_ns))
      Fail(source, line_no,
           "timestamp '" + std::string(tokens[0]) + "' is not a number of seconds");
    double v[7];
    static constexpr const char* kNames[7] = {"tx", "ty", "tz", "qx", "qy", "qz", "qw"};
    for (int k = 0; k < 7; ++k) {
      if (!ParseDouble(tokens[k + 1], &v[k]))
        Fail(source, line_no,
             std::string(kNames[k]) + " '" + std::string(tokens[k + 1]) + "' is not a number");
      if (!std::isfinite(v[k]))
        Fail(source, line_no,
             std::string(kNames[k]) + " = " + std::string(tokens[k + 1]) + " is not finite");
    }
    p.position = Eigen::Vector3d(v[0], v[1], v[2]);
    Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (!(q.norm() >= 1e-6))
      Fail(source, line_no, "quaternion (qx qy qz qw) has norm " + std::to_string(q.norm()));
    p.orientation = q.normalized();
    if (!out.empty() && p.stamp_ns <= out.back().stamp_ns)
      Fail(source, line_no,
           "timestamp " + std::string(tokens[0]) +
               " is not after the previous pose's; a trajectory must be sorted by time without "
               "duplicates");
    out.push_back(p);
  }
  return out;
}

std::vector<TrajectoryPoint> ReadTum(const std::filesystem::path& path) {
  const auto text = base::ReadFile(path);
  if (!text) throw std::runtime_error(path.string() + ": cannot read");
  return ParseTum(*text, path.string());
}

void WriteTum(const std::filesystem::path& path, std::span<const TrajectoryPoint> poses,
              const std::string& comment) {
  const auto failure = base::WriteFileAtomically(path, [&](std::ostream& out) {
    if (!comment.empty()) {
      std::istringstream lines(comment);
      for (std::string l; std::getline(lines, l);) out << "# " << l << "\n";
    }
    for (const TrajectoryPoint& p : poses)
      out << FormatTumLine(p.stamp_ns, p.position, p.orientation);
  });
  if (failure) throw std::runtime_error(path.string() + ": " + failure->message());
}

}  // namespace navgraph::io
