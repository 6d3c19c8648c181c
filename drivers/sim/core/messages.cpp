#include "sim/core/messages.hpp"

#include <cmath>
#include <cstdio>

#include "nmea/decoder.hpp"
#include "odometry/decoders.hpp"
#include "sim/core/ground_truth.hpp"

namespace navgraph::sim {
namespace {

std::string_view StripTerminator(std::string_view line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  return line;
}

odometry::WheelConfig WheelConfigOf(const WheelEncoderConfig& w) {
  odometry::WheelConfig c;
  c.ticks_per_revolution = w.ticks_per_revolution;
  c.wheel_radius_left = w.wheel_radius;
  c.wheel_radius_right = w.wheel_radius;
  c.track_width = w.track_width;
  c.counter_bits = w.counter_bits;
  c.stamp = odometry::StampSource::kSensor;
  return c;
}

}  // namespace

struct MessageSink::Impl {
  MessageOutputs out;
  LabeledRevolutions labels;
  odometry::WheelDecoder wheel_decoder;
  odometry::ImuDecoder imu_decoder{odometry::ImuConfig{}};
  nmea::Decoder nmea_decoder{nmea::DecoderConfig{}};
  uint64_t wheel_lines = 0, gyro_lines = 0, gnss_lines = 0;
  Counts counts;
  std::vector<msgs::PointLabels> done;

  std::vector<msgs::WheelOdometry> odom_out;
  std::vector<msgs::Imu> imu_out;
  std::vector<msgs::GnssFix> fix_out;

  Impl(const Simulator& s, MessageOutputs o)
      : out(std::move(o)),
        labels(s.scenario().truth_assembler, s.scenario().truth_decoder, s.lidar().calibration()),
        wheel_decoder(WheelConfigOf(s.scenario().wheels)) {}

  void Issue(const char* stream, const std::string& message) {
    ++counts.decode_issues;
    if (counts.decode_issues <= 10)
      std::fprintf(stderr, "sim: a %s line was rejected by its decoder: %s\n", stream,
                   message.c_str());
  }
  void SendFixes() {
    for (auto& f : fix_out) {
      ++counts.fixes;
      if (out.fix) out.fix(std::make_shared<msgs::GnssFix>(std::move(f)));
    }
    fix_out.clear();
  }
  void SendRevolution(msgs::PointLabels&& cloud) {
    counts.labelled_points += cloud.labels.size();
    cloud.header.seq = counts.revolutions++;
    if (out.labels) out.labels(std::make_shared<msgs::PointLabels>(std::move(cloud)));
  }
};

MessageSink::MessageSink(const Simulator& simulator, MessageOutputs outputs)
    : impl_(std::make_unique<Impl>(simulator, std::move(outputs))) {}
MessageSink::~MessageSink() = default;

const MessageSink::Counts& MessageSink::counts() const { return impl_->counts; }

void MessageSink::OnLidar(const LidarPacket& packet, int64_t stamp_ns) {
  Impl& m = *impl_;
  if (m.out.packet) {
    auto raw = std::make_shared<msgs::RawPacket>();
    raw->header.stamp_ns = stamp_ns;
    raw->header.seq = m.counts.packets;
    raw->data.assign(packet.data.begin(), packet.data.end());
    raw->source_address = kSimLidarAddress;
    raw->source_port = kSimLidarPort;
    raw->destination_port = kSimLidarPort;
    m.out.packet(std::move(raw));
  }
  ++m.counts.packets;
  if (!m.out.labels) return;
  m.done.clear();
  m.labels.Add(packet, stamp_ns, &m.done);
  for (auto& cloud : m.done) m.SendRevolution(std::move(cloud));
}

void MessageSink::OnWheel(std::string_view line, int64_t stamp_ns) {
  Impl& m = *impl_;
  m.odom_out.clear();
  if (auto issue =
          m.wheel_decoder.Feed(StripTerminator(line), ++m.wheel_lines, stamp_ns, m.odom_out))
    m.Issue("wheel", issue->message);
  for (auto& o : m.odom_out) {
    ++m.counts.odometry;
    if (m.out.odometry) m.out.odometry(std::make_shared<msgs::WheelOdometry>(std::move(o)));
  }
}

void MessageSink::OnGyro(std::string_view line, int64_t stamp_ns) {
  Impl& m = *impl_;
  m.imu_out.clear();
  if (auto issue = m.imu_decoder.Feed(StripTerminator(line), ++m.gyro_lines, stamp_ns, m.imu_out))
    m.Issue("gyro", issue->message);
  for (auto& o : m.imu_out) {
    ++m.counts.imu;
    if (m.out.imu) m.out.imu(std::make_shared<msgs::Imu>(std::move(o)));
  }
}

void MessageSink::OnGnss(std::span<const std::string> lines, int64_t stamp_ns) {
  Impl& m = *impl_;
  for (const std::string& line : lines)
    if (auto issue =
            m.nmea_decoder.Feed(StripTerminator(line), ++m.gnss_lines, stamp_ns, m.fix_out))
      m.Issue("gnss", issue->message);
  m.SendFixes();
}

void MessageSink::OnTruth(const RobotState& robot, const Eigen::Isometry3d&, int64_t stamp_ns) {
  Impl& m = *impl_;
  if (m.out.pose) {
    auto pose = std::make_shared<msgs::PoseStamped>();
    pose->header.stamp_ns = stamp_ns;
    pose->header.frame_id = "map";
    pose->header.seq = m.counts.poses;
    pose->pose.position = {robot.x, robot.y, 0.0};
    pose->pose.orientation = {std::cos(robot.theta / 2), 0.0, 0.0, std::sin(robot.theta / 2)};
    m.out.pose(std::move(pose));
  }
  ++m.counts.poses;
}

void MessageSink::OnActors(std::span<const ActorState> actors, int64_t stamp_ns) {
  Impl& m = *impl_;
  if (m.out.actors) {
    auto det = std::make_shared<msgs::Detections>();
    det->header.stamp_ns = stamp_ns;
    det->header.frame_id = "map";
    det->header.seq = m.counts.actor_frames;
    for (const ActorState& a : actors) {
      msgs::Detection d;
      d.id = a.instance;
      const bool person = a.kind == ActorKind::kPedestrian;
      d.centroid = {static_cast<float>(a.position.x()), static_cast<float>(a.position.y()),
                    static_cast<float>(a.base_z + a.height / 2)};
      // A person's box is its shoulder width square; a car's its length × width.
      const double length = person ? a.width : std::max(a.width * 2.4, 3.5);
      d.size = {static_cast<float>(length), static_cast<float>(a.width),
                static_cast<float>(a.height)};
      d.velocity = {static_cast<float>(a.velocity.x()), static_cast<float>(a.velocity.y()), 0.f};
      d.score = 1.f;
      d.label = static_cast<uint16_t>(person ? msgs::PointLabel::kPedestrian
                                             : msgs::PointLabel::kVehicle);
      det->detections.push_back(std::move(d));
    }
    m.out.actors(std::move(det));
  }
  ++m.counts.actor_frames;
}

void MessageSink::Flush() {
  Impl& m = *impl_;
  m.nmea_decoder.Flush(m.fix_out);
  m.SendFixes();
}

}  // namespace navgraph::sim
