// odometry.wheel_source / imu.source and their *_file_source replay twins: the
// navgraph odometry and IMU line protocol (protocol.hpp) from a socket or a log file.
// The engine's source mode is per node type, so each sensor has a live kind (drops the
// oldest sample when the graph is behind) and a replay kind (never drops).

#include <iostream>
#include <memory>

#include "navgraph/engine/registry.hpp"
#include "odometry/decoders.hpp"
#include "odometry/register.hpp"
#include "stream/line_source.hpp"
#include "stream/replay.hpp"

namespace navgraph::odometry {
namespace {

using engine::AtLeast;
using engine::Between;

// The stream part of both sources' parameters.
struct StreamParams {
  std::string url;
  double pace = 0.0;  // files: 0 = as fast as possible, k = k x the stamps' rate
  int max_line_bytes = 4096;
  double reconnect_max_s = 5.0;
};

struct WheelSourceConfig {
  StreamParams stream;
  WheelConfig wheel;
};
struct ImuSourceConfig {
  StreamParams stream;
  ImuConfig imu;
};

// ConfigBinder binds direct members; these flat mirrors keep one struct per node type.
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

template <class Flat>
void StreamBindings(engine::ConfigBinder<Flat>& b) {
  b.Required("url", &Flat::url,
             "tcp://HOST:PORT (client, reconnects), tcp-listen://ADDR:PORT (one client at a "
             "time), udp://ADDR:PORT (datagrams of one or more lines), or a log file path "
             "(file:PATH)")
      .Param("pace", &Flat::pace, "x",
             "Log files: replay speed relative to the sample stamps; 0 = as fast as possible. "
             "Ignored for sockets",
             Between(0.0, 1000.0))
      .Param("max_line_bytes", &Flat::max_line_bytes, "bytes",
             "Longer lines are dropped and counted", Between(16, 1 << 20))
      .Param("reconnect_max_s", &Flat::reconnect_max_s, "s",
             "tcp client: reconnect backoff doubles from 0.1 s up to this", Between(0.1, 3600))
      .Param("require_checksum", &Flat::require_checksum, "",
             "Reject lines without '*hh' (a wrong checksum is always rejected)")
      .Choice("stamp", &Flat::stamp,
              {{"sensor", StampSource::kSensor}, {"receive", StampSource::kReceive}},
              "sensor: the board's stamp_us; receive: host clock when the line arrived");
}

const engine::ConfigBinder<WheelFlat>& WheelBinder() {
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

const engine::ConfigBinder<ImuFlat>& ImuBinder() {
  static const engine::ConfigBinder<ImuFlat> binder = [] {
    engine::ConfigBinder<ImuFlat> b;
    StreamBindings(b);
    b.Param("frame_id", &ImuFlat::frame_id, "", "Frame id of the IMU samples");
    return b;
  }();
  return binder;
}

// One source for both sensors: Decoder turns lines into Msg.
template <class Decoder, class Msg>
class LineProtocolSource : public engine::SourceNode {
 public:
  template <class DecoderConfig>
  LineProtocolSource(std::string kind, StreamParams params, DecoderConfig decoder)
      : kind_(std::move(kind)),
        params_(std::move(params)),
        endpoint_(stream::ParseUrl(params_.url)),
        decoder_(std::move(decoder)),
        issues_(endpoint_.scheme == stream::Scheme::kFile ? endpoint_.path : params_.url),
        pacer_(params_.pace) {}

  void Open() override {
    stream::LineSourceConfig lc;
    lc.max_line_bytes = static_cast<size_t>(params_.max_line_bytes);
    lc.reconnect_max_s = params_.reconnect_max_s;
    lc.on_event = [this](const std::string& what) { std::cerr << kind_ << ": " << what << "\n"; };
    source_ = stream::OpenLineSource(endpoint_, lc);
  }

  engine::PollResult Poll(engine::Emitter& out, const std::stop_token& stop) override {
    // 100 ms: well under the engine's "return promptly once stop is requested".
    std::optional<stream::Line> line = source_->ReadLine(std::chrono::milliseconds(100));
    if (!line) return source_->AtEnd() ? engine::PollResult::kEnd : engine::PollResult::kMore;
    batch_.clear();
    if (auto issue = decoder_.Feed(line->text, line->line_number, line->receive_ns, batch_)) {
      issues_.Add(issue->line, issue->message);
    }
    for (Msg& m : batch_) {
      if (params_.pace > 0 && endpoint_.scheme == stream::Scheme::kFile) {
        pacer_.Wait(m.header.stamp_ns, stop);
      }
      out.Emit(0, std::make_shared<Msg>(std::move(m)));
    }
    return engine::PollResult::kMore;
  }

  void Close() override {
    if (!source_) return;
    const DecoderStats& d = decoder_.stats();
    const stream::LineSourceStats& s = source_->stats();
    std::cerr << kind_ << " " << source_->name() << ": " << s.lines << " lines, " << d.samples
              << " samples, " << d.rejected << " rejected (" << d.time_backwards
              << " with time going backwards), " << d.skipped << " of other sensors skipped, "
              << s.overlong << " overlong";
    if (!s.first_overlong.empty()) std::cerr << " (first at line " << s.first_overlong[0] << ")";
    std::cerr << "\n";
    if (issues_.count() > 0) std::cerr << "  " << issues_.Summary() << "\n";
  }

 private:
  std::string kind_;
  StreamParams params_;
  stream::Endpoint endpoint_;
  Decoder decoder_;
  stream::IssueLog issues_;
  stream::Pacer pacer_;
  std::unique_ptr<stream::LineSource> source_;
  std::vector<Msg> batch_;
};

std::string CheckUrl(const std::string& url, bool file_only, const std::string& live_kind) {
  try {
    const stream::Endpoint e = stream::ParseUrl(url);
    if (file_only && stream::IsNetwork(e)) {
      return "url '" + url + "' is a socket; this kind reads files only (use " + live_kind +
             " for live input)";
    }
  } catch (const std::invalid_argument& err) {
    return err.what();
  }
  return "";
}

void AddWheel(engine::Registry& registry, const std::string& kind, bool live) {
  engine::NodeType t;
  t.kind = kind;
  t.outputs = {engine::Port<msgs::WheelOdometry>(
      "odom", "Unwrapped tick counts and wheel speeds, one per $ODOM/$WSPD line")};
  t.params = WheelBinder().specs();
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
    const WheelSourceConfig c = WheelBinder().Build(v).Split();
    if (std::string e = Validate(c.wheel); !e.empty()) return e;
    return CheckUrl(c.stream.url, !live, "odometry.wheel_source");
  };
  t.make_source = [kind](const engine::ParamValues& v) {
    WheelSourceConfig c = WheelBinder().Build(v).Split();
    return std::make_unique<LineProtocolSource<WheelDecoder, msgs::WheelOdometry>>(
        kind, std::move(c.stream), std::move(c.wheel));
  };
  registry.Add(std::move(t));
}

void AddImu(engine::Registry& registry, const std::string& kind, bool live) {
  engine::NodeType t;
  t.kind = kind;
  t.outputs = {engine::Port<msgs::Imu>("imu", "One sample per $GYRO/$IMU line")};
  t.params = ImuBinder().specs();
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
    return CheckUrl(ImuBinder().Build(v).url, !live, "imu.source");
  };
  t.make_source = [kind](const engine::ParamValues& v) {
    ImuSourceConfig c = ImuBinder().Build(v).Split();
    return std::make_unique<LineProtocolSource<ImuDecoder, msgs::Imu>>(kind, std::move(c.stream),
                                                                       std::move(c.imu));
  };
  registry.Add(std::move(t));
}

}  // namespace

void RegisterOdometryNodes(engine::Registry& registry) {
  AddWheel(registry, "odometry.wheel_source", true);
  AddWheel(registry, "odometry.wheel_file_source", false);
  AddImu(registry, "imu.source", true);
  AddImu(registry, "imu.file_source", false);
}

}  // namespace navgraph::odometry
