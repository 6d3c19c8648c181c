#include "sim/robot/command.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "stream/checked_line.hpp"

namespace navgraph::sim {
namespace {

std::string FieldError(size_t i, std::string_view name, std::string_view value,
                       std::string_view why) {
  return "CMD field " + std::to_string(i) + " (" + std::string(name) + ") '" + std::string(value) +
         "': " + std::string(why);
}

}  // namespace

std::string FormatCommand(const StampedCommand& c) {
  if (c.stamp_us < 0 || !std::isfinite(c.command.speed) || !std::isfinite(c.command.curvature)) {
    throw std::invalid_argument("FormatCommand: the stamp must be >= 0 and the values finite");
  }
  char body[128];
  std::snprintf(body, sizeof body, "CMD,%lld,%.17g,%.17g", static_cast<long long>(c.stamp_us),
                c.command.speed, c.command.curvature);
  char sum[4];
  std::snprintf(sum, sizeof sum, "%02X", stream::XorChecksum(body));
  return std::string("$") + body + "*" + sum + "\r\n";
}

std::optional<StampedCommand> ParseCommand(std::string_view line, std::string* error,
                                           bool require_checksum) {
  const auto fail = [error](std::string message) -> std::optional<StampedCommand> {
    if (error) *error = std::move(message);
    return std::nullopt;
  };
  if (line.ends_with('\n')) line.remove_suffix(1);
  if (line.ends_with('\r')) line.remove_suffix(1);
  const stream::Unwrapped framed =
      stream::UnwrapChecked(line, require_checksum, "a command", "line");
  if (!framed.ok()) return fail(framed.error);
  const std::vector<std::string_view> f = stream::SplitFields(framed.body);
  if (f[0] != "CMD") return fail("unknown record type '" + std::string(f[0]) + "' (expected CMD)");
  if (f.size() != 4) {
    return fail("CMD has " + std::to_string(f.size() - 1) + " fields, expected 3");
  }
  StampedCommand out;
  {
    const std::string_view s = f[1];
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out.stamp_us);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size()) {
      return fail(FieldError(1, "stamp_us", s, s.empty() ? "empty" : "not an integer"));
    }
    if (out.stamp_us < 0) return fail(FieldError(1, "stamp_us", s, "negative"));
  }
  double* values[2] = {&out.command.speed, &out.command.curvature};
  const char* names[2] = {"speed", "curvature"};
  for (size_t k = 0; k < 2; ++k) {
    const std::string_view s = f[2 + k];
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *values[k]);
    if (s.empty() || ec != std::errc() || end != s.data() + s.size() ||
        !std::isfinite(*values[k])) {
      return fail(FieldError(2 + k, names[k], s, s.empty() ? "empty" : "not a finite number"));
    }
  }
  return out;
}

}  // namespace navgraph::sim
