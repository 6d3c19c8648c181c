// odometry.wheel_source and its replay twin odometry.wheel_file_source: wheel encoder
// odometry in the navgraph line protocol (protocol.hpp) from a socket or a log file,
// decoded by decoders.cpp's WheelDecoder. The engine's source mode is per node type, so
// the sensor has a live kind (drops the oldest sample when the graph is behind) and a
// replay kind (never drops); both are this adapter.

#include <memory>
#include <string>
#include <utility>

#include "navgraph/engine/registry.hpp"
#include "odometry/decoders.hpp"
#include "odometry/line_protocol_nodes.hpp"
#include "odometry/register.hpp"

namespace navgraph::odometry {
namespace {

using engine::AtLeast;
using engine::Between;

struct WheelSourceConfig {
  StreamParams stream;
  WheelConfig wheel;
};

// ConfigBinder binds direct members; this flat mirror keeps one struct for the node type.
struct WheelFlat {
  std::string url;
  double pace = StreamParams{}.pace;
  int max_line_bytes = StreamParams{}.max_line_bytes;
  double reconnect_max_s = StreamParams{}.reconnect_max_s;
  double ticks_per_revolution = WheelConfig{}.ticks_per_revolution;
  double wheel_radius_left = WheelConfig{}.wheel_radius_left;
  double wheel_radius_right = WheelConfig{}.wheel_radius_right;
  double track_width = WheelConfig{}.track_width;
  int counter_bits = WheelConfig{}.counter_bits;
  bool require_checksum = WheelConfig{}.require_checksum;
  StampSource stamp = WheelConfig{}.stamp;
  std::string frame_id = WheelConfig{}.frame_id;

  WheelSourceConfig Split() const {
    return {{url, pace, max_line_bytes, reconnect_max_s},
            {ticks_per_revolution, wheel_radius_left, wheel_radius_right, track_width, counter_bits,
             require_checksum, stamp, frame_id}};
  }
};

const engine::ConfigBinder<WheelFlat>& Binder() {
  static const engine::ConfigBinder<WheelFlat> binder = [] {
    engine::ConfigBinder<WheelFlat> b;
    StreamBindings(b);
    b.Param("ticks_per_revolution", &WheelFlat::ticks_per_revolution, "ticks",
            "Encoder ticks per wheel revolution (after quadrature decoding)", AtLeast(1))
        .Param("wheel_radius_left", &WheelFlat::wheel_radius_left, "m", "Left wheel radius",
               Between(1e-3, 10))
        .Param("wheel_radius_right", &WheelFlat::wheel_radius_right, "m", "Right wheel radius",
               Between(1e-3, 10))
        .Param("track_width", &WheelFlat::track_width, "m",
               "Distance between the wheel contact points (for dead reckoning downstream)",
               Between(1e-3, 100))
        .Param("counter_bits", &WheelFlat::counter_bits, "bits",
               "Width of the board's tick counters; steps wrap modulo 2^bits", Between(2, 64))
        .Param("frame_id", &WheelFlat::frame_id, "", "Frame id of the odometry");
    return b;
  }();
  return binder;
}

void Add(engine::Registry& registry, const std::string& kind, bool live) {
  engine::NodeType t;
  t.kind = kind;
  t.outputs = {engine::Port<msgs::WheelOdometry>(
      "odom", "Unwrapped tick counts and wheel speeds, one per $ODOM/$WSPD line")};
  t.params = Binder().specs();
  t.source_mode = live ? engine::SourceMode::kLive : engine::SourceMode::kReplay;
  t.summary = live ? "Wheel encoder odometry over TCP, UDP or from a file (live)"
                   : "Wheel encoder odometry from a log file (replay, never drops)";
  t.description =
      "Reads the navgraph wheel protocol ($ODOM raw counters, $WSPD speeds; docs/formats.md), "
      "unwraps counters of counter_bits bits and derives the wheel speeds from tick steps over "
      "stamp steps (paper Sec. 3, dead reckoning). Bad lines and stamps going backwards are "
      "counted and the first few named (file:line) on stderr at close; they never stop the "
      "graph.";
  t.description += live ? " A live source: when the graph falls behind the oldest sample is "
                          "dropped and counted."
                        : " A replay source: the graph holds it back, runs are deterministic.";
  t.check = [live](const engine::ParamValues& v) {
    const WheelSourceConfig c = Binder().Build(v).Split();
    if (std::string e = Validate(c.wheel); !e.empty()) return e;
    return CheckUrl(c.stream.url, !live, "odometry.wheel_source");
  };
  t.make_source = [kind](const engine::ParamValues& v) {
    WheelSourceConfig c = Binder().Build(v).Split();
    return std::make_unique<LineProtocolSource<WheelDecoder, msgs::WheelOdometry>>(
        kind, std::move(c.stream), std::move(c.wheel));
  };
  registry.Add(std::move(t));
}

}  // namespace

void RegisterWheelSourceNode(engine::Registry& registry) {
  Add(registry, "odometry.wheel_source", true);
  Add(registry, "odometry.wheel_file_source", false);
}

}  // namespace navgraph::odometry
