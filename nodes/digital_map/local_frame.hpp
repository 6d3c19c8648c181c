#pragma once

// WGS84 positions and the local metric frame of a map (x east, y north, metres), with PROJ:
// the frame of the digital map, the simulator's worlds and every map-frame pose.

#include <Eigen/Core>
#include <memory>
#include <string>

namespace navgraph::digital_map {

struct LatLon {
  double lat = 0.0;  // [deg]
  double lon = 0.0;  // [deg]
};

// A WGS84 box [deg].
struct LatLonBox {
  double min_lat = 0.0;
  double min_lon = 0.0;
  double max_lat = 0.0;
  double max_lon = 0.0;
};

// Thread-compatible: each frame owns its PROJ context and transform, so frames on
// different threads are independent, but one frame must not be used from two threads at
// once (PROJ's PJ objects keep per-call state, even in Forward/Inverse).
class LocalFrame {
 public:
  // A transverse Mercator frame centred on (latitude, longitude) [deg], scale 1: its
  // PROJ string is "+proj=tmerc +lat_0=.. +lon_0=.. +k=1 +x_0=0 +y_0=0 +ellps=WGS84".
  // Throws std::runtime_error with PROJ's message if PROJ cannot build it.
  LocalFrame(double latitude, double longitude);
  ~LocalFrame();
  LocalFrame(LocalFrame&&) noexcept;
  LocalFrame& operator=(LocalFrame&&) noexcept;

  const std::string& projection() const;
  double latitude() const;
  double longitude() const;
  // WGS84 (latitude, longitude) [deg] -> local (x east, y north) [m].
  Eigen::Vector2d Forward(double latitude, double longitude) const;
  // Local (x, y) [m] -> WGS84 (latitude, longitude) [deg].
  Eigen::Vector2d Inverse(const Eigen::Vector2d& xy) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navgraph::digital_map
