#include "digital_map/local_frame.hpp"

#include <proj.h>

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <system_error>

namespace navgraph::digital_map {
namespace {

// The shortest decimal text that reads back as the same double, so the PROJ string
// names the frame exactly.
std::string ShortestText(double value) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), value);
  if (ec != std::errc{}) throw std::runtime_error("LocalFrame: cannot format a coordinate");
  return std::string(buf, end);
}

std::string ProjError(PJ_CONTEXT* context, int error) {
  if (error == 0) return "the result is not finite";
  const char* message = proj_context_errno_string(context, error);
  return message != nullptr ? message : "unknown PROJ error";
}

}  // namespace

struct LocalFrame::Impl {
  PJ_CONTEXT* context = nullptr;
  PJ* transform = nullptr;  // EPSG:4326 (lon, lat order) -> the tmerc frame
  std::string projection;
  double latitude = 0.0;
  double longitude = 0.0;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    if (transform != nullptr) proj_destroy(transform);
    if (context != nullptr) proj_context_destroy(context);
  }
};

LocalFrame::LocalFrame(double latitude, double longitude) : impl_(std::make_unique<Impl>()) {
  if (!std::isfinite(latitude) || !std::isfinite(longitude) || std::abs(latitude) > 90.0 ||
      std::abs(longitude) > 180.0) {
    throw std::runtime_error("LocalFrame: origin (" + ShortestText(latitude) + ", " +
                             ShortestText(longitude) +
                             ") is not a WGS84 latitude/longitude in degrees");
  }
  impl_->latitude = latitude;
  impl_->longitude = longitude;
  impl_->projection = "+proj=tmerc +lat_0=" + ShortestText(latitude) +
                      " +lon_0=" + ShortestText(longitude) + " +k=1 +x_0=0 +y_0=0 +ellps=WGS84";
  impl_->context = proj_context_create();
  if (impl_->context == nullptr) throw std::runtime_error("LocalFrame: proj_context_create failed");
  // Our own context keeps PROJ's messages off stderr; errors come back as exceptions.
  proj_log_level(impl_->context, PJ_LOG_NONE);
  PJ* raw = proj_create_crs_to_crs(impl_->context, "EPSG:4326", impl_->projection.c_str(), nullptr);
  if (raw == nullptr) {
    throw std::runtime_error("LocalFrame: PROJ cannot build '" + impl_->projection +
                             "': " + ProjError(impl_->context, proj_context_errno(impl_->context)));
  }
  // EPSG:4326 is latitude-first; normalised, the transform takes (longitude, latitude).
  impl_->transform = proj_normalize_for_visualization(impl_->context, raw);
  proj_destroy(raw);
  if (impl_->transform == nullptr) {
    throw std::runtime_error("LocalFrame: PROJ cannot normalise '" + impl_->projection +
                             "': " + ProjError(impl_->context, proj_context_errno(impl_->context)));
  }
}

LocalFrame::~LocalFrame() = default;
LocalFrame::LocalFrame(LocalFrame&&) noexcept = default;
LocalFrame& LocalFrame::operator=(LocalFrame&&) noexcept = default;

const std::string& LocalFrame::projection() const { return impl_->projection; }
double LocalFrame::latitude() const { return impl_->latitude; }
double LocalFrame::longitude() const { return impl_->longitude; }

Eigen::Vector2d LocalFrame::Forward(double latitude, double longitude) const {
  proj_errno_reset(impl_->transform);
  const PJ_COORD out =
      proj_trans(impl_->transform, PJ_FWD, proj_coord(longitude, latitude, 0.0, 0.0));
  if (const int e = proj_errno(impl_->transform); e != 0 || !std::isfinite(out.xy.x)) {
    throw std::runtime_error("LocalFrame::Forward(" + ShortestText(latitude) + ", " +
                             ShortestText(longitude) + "): " + ProjError(impl_->context, e));
  }
  return {out.xy.x, out.xy.y};
}

Eigen::Vector2d LocalFrame::Inverse(const Eigen::Vector2d& xy) const {
  proj_errno_reset(impl_->transform);
  const PJ_COORD out = proj_trans(impl_->transform, PJ_INV, proj_coord(xy.x(), xy.y(), 0.0, 0.0));
  if (const int e = proj_errno(impl_->transform); e != 0 || !std::isfinite(out.lp.lam)) {
    throw std::runtime_error("LocalFrame::Inverse(" + ShortestText(xy.x()) + ", " +
                             ShortestText(xy.y()) + "): " + ProjError(impl_->context, e));
  }
  return {out.lp.phi, out.lp.lam};  // normalised: lam = longitude, phi = latitude
}

}  // namespace navgraph::digital_map
