// imu.source and its replay twin imu.file_source: gyro/IMU samples in the navgraph line
// protocol (protocol.hpp) from a socket or a log file, decoded by decoders.cpp's
// ImuDecoder. The engine's source mode is per node type, so the sensor has a live kind
// (drops the oldest sample when the graph is behind) and a replay kind (never drops);
// both are this adapter.

#include <memory>
#include <string>
#include <utility>

#include "navgraph/engine/registry.hpp"
#include "odometry/decoders.hpp"
#include "odometry/line_protocol_nodes.hpp"
#include "odometry/register.hpp"

namespace navgraph::odometry {
namespace {

struct ImuSourceConfig {
  StreamParams stream;
  ImuConfig imu;
};

// ConfigBinder binds direct members; this flat mirror keeps one struct for the node type.
struct ImuFlat {
  std::string url;
  double pace = StreamParams{}.pace;
  int max_line_bytes = StreamParams{}.max_line_bytes;
  double reconnect_max_s = StreamParams{}.reconnect_max_s;
  bool require_checksum = ImuConfig{}.require_checksum;
  StampSource stamp = ImuConfig{}.stamp;
  std::string frame_id = ImuConfig{}.frame_id;

  ImuSourceConfig Split() const {
    return {{url, pace, max_line_bytes, reconnect_max_s}, {require_checksum, stamp, frame_id}};
  }
};

const engine::ConfigBinder<ImuFlat>& Binder() {
  static const engine::ConfigBinder<ImuFlat> binder = [] {
    engine::ConfigBinder<ImuFlat> b;
    StreamBindings(b);
    b.Param("frame_id", &ImuFlat::frame_id, "", "Frame id of the IMU samples");
    return b;
  }();
  return binder;
}

void Add(engine::Registry& registry, const std::string& kind, bool live) {
  engine::NodeType t;
  t.kind = kind;
  t.outputs = {engine::Port<msgs::Imu>("imu", "One sample per $GYRO/$IMU line")};
  t.params = Binder().specs();
  t.source_mode = live ? engine::SourceMode::kLive : engine::SourceMode::kReplay;
  t.summary = live ? "Gyro/IMU samples over TCP, UDP or from a file (live)"
                   : "Gyro/IMU samples from a log file (replay, never drops)";
  t.description =
      "Reads the navgraph IMU protocol ($GYRO yaw rate, $IMU rates, specific force and an "
      "optional orientation; docs/formats.md). Bad lines and stamps going backwards are "
      "counted and the first few named (file:line) on stderr at close.";
  t.description += live ? " A live source: when the graph falls behind the oldest sample is "
                          "dropped and counted."
                        : " A replay source: the graph holds it back, runs are deterministic.";
  t.check = [live](const engine::ParamValues& v) {
    return CheckUrl(Binder().Build(v).url, !live, "imu.source");
  };
  t.make_source = [kind](const engine::ParamValues& v) {
    ImuSourceConfig c = Binder().Build(v).Split();
    return std::make_unique<LineProtocolSource<ImuDecoder, msgs::Imu>>(kind, std::move(c.stream),
                                                                       std::move(c.imu));
  };
  registry.Add(std::move(t));
}

}  // namespace

void RegisterImuSourceNode(engine::Registry& registry) {
  Add(registry, "imu.source", true);
  Add(registry, "imu.file_source", false);
}

}  // namespace navgraph::odometry
