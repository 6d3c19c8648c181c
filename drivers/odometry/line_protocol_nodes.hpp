#pragma once

// Adapter support: what the wheel and IMU sources share (wheel_source_node.cpp,
// imu_source_node.cpp; not API, and no driver includes it). Both read the navgraph line
// protocol (protocol.hpp) from a socket or a log file through one source class, and take
// the same stream parameters.

#include <chrono>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "navgraph/engine/registry.hpp"
#include "odometry/decoders.hpp"
#include "stream/line_source.hpp"
#include "stream/replay.hpp"
#include "stream/url.hpp"

namespace navgraph::odometry {

// The stream part of both sources' parameters.
struct StreamParams {
  std::string url;
  double pace = 0.0;  // files: 0 = as fast as possible, k = k x the stamps' rate
  int max_line_bytes = 4096;
  double reconnect_max_s = 5.0;
};

// The stream parameters of a node config `Flat` that has StreamParams' fields and
// require_checksum and stamp: the first of its parameters, in this order.
template <class Flat>
void StreamBindings(engine::ConfigBinder<Flat>& b) {
  using engine::Between;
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

// "" when url is one the kind reads, else why not: a malformed url, or a socket for a
// replay kind (file_only), whose message names the live kind to use instead.
inline std::string CheckUrl(const std::string& url, bool file_only, const std::string& live_kind) {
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

// Port indices: the order of the outputs the wheel and IMU kinds declare (their one
// output, "odom" or "imu").
inline constexpr int kOutSample = 0;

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
      out.Emit(kOutSample, std::make_shared<Msg>(std::move(m)));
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

}  // namespace navgraph::odometry
