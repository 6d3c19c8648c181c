// gnss.nmea_source and its replay twin gnss.nmea_file_source: NMEA 0183 GGA/RMC lines
// from a socket or a log file, decoded into msgs::GnssFix by decoder.cpp. The source mode
// is per node type in the engine, so a live kind (drops the oldest fix when the graph is
// behind) and a replay kind (never drops, deterministic) share this adapter.

#include <iostream>
#include <memory>

#include "navgraph/engine/registry.hpp"
#include "nmea/decoder.hpp"
#include "nmea/register.hpp"
#include "stream/line_source.hpp"
#include "stream/replay.hpp"

namespace navgraph::nmea {
namespace {

using engine::AtLeast;
using engine::Between;

struct NmeaSourceConfig {
  std::string url;    // tcp://HOST:PORT, tcp-listen://ADDR:PORT, udp://ADDR:PORT, file path
  double pace = 0.0;  // files: 0 = as fast as possible, k = k x the stamps' rate
  StampSource stamp = StampSource::kSensor;
  bool require_checksum = true;
  std::string frame_id = "gnss";
  int max_line_bytes = 4096;     // [bytes]
  double reconnect_max_s = 5.0;  // tcp client: backoff cap [s]
};

const engine::ConfigBinder<NmeaSourceConfig>& Binder() {
  static const engine::ConfigBinder<NmeaSourceConfig> binder = [] {
    engine::ConfigBinder<NmeaSourceConfig> b;
    b.Required("url", &NmeaSourceConfig::url,
               "tcp://HOST:PORT (client, reconnects), tcp-listen://ADDR:PORT (one client at a "
               "time), udp://ADDR:PORT (datagrams of one or more lines), or a log file path "
               "(file:PATH)")
        .Param("pace", &NmeaSourceConfig::pace, "x",
               "Log files: replay speed relative to the fix stamps; 0 = as fast as possible. "
               "Ignored for sockets",
               Between(0.0, 1000.0))
        .Choice("stamp", &NmeaSourceConfig::stamp,
                {{"sensor", StampSource::kSensor}, {"receive", StampSource::kReceive}},
                "sensor: UTC from the sentence time and the RMC date (receive time until a "
                "date is known); receive: host clock when the line arrived")
        .Param("require_checksum", &NmeaSourceConfig::require_checksum, "",
               "Reject sentences without '*hh' (a wrong checksum is always rejected)")
        .Param("frame_id", &NmeaSourceConfig::frame_id, "", "Frame id of the fixes (the antenna)")
        .Param("max_line_bytes", &NmeaSourceConfig::max_line_bytes, "bytes",
               "Longer lines are dropped and counted (NMEA allows 82)", Between(16, 1 << 20))
        .Param("reconnect_max_s", &NmeaSourceConfig::reconnect_max_s, "s",
               "tcp client: reconnect backoff doubles from 0.1 s up to this", Between(0.1, 3600));
    return b;
  }();
  return binder;
}

// Port indices: the order of the outputs Add declares.
constexpr int kOutFix = 0;

class NmeaSource : public engine::SourceNode {
 public:
  NmeaSource(std::string kind, NmeaSourceConfig c)
      : kind_(std::move(kind)),
        config_(std::move(c)),
        endpoint_(stream::ParseUrl(config_.url)),
        decoder_(DecoderConfig{config_.require_checksum, config_.stamp, config_.frame_id}),
        issues_(endpoint_.scheme == stream::Scheme::kFile ? endpoint_.path : config_.url),
        pacer_(config_.pace) {}

  void Open() override {
    stream::LineSourceConfig lc;
    lc.max_line_bytes = static_cast<size_t>(config_.max_line_bytes);
    lc.reconnect_max_s = config_.reconnect_max_s;
    lc.on_event = [this](const std::string& what) { std::cerr << kind_ << ": " << what << "\n"; };
    source_ = stream::OpenLineSource(endpoint_, lc);
  }

  engine::PollResult Poll(engine::Emitter& out, const std::stop_token& stop) override {
    // 100 ms: well under the engine's "return promptly once stop is requested".
    std::optional<stream::Line> line = source_->ReadLine(std::chrono::milliseconds(100));
    fixes_.clear();
    if (!line) {
      if (!source_->AtEnd()) return engine::PollResult::kMore;
      decoder_.Flush(fixes_);
      EmitAll(out, stop);
      return engine::PollResult::kEnd;
    }
    if (auto issue = decoder_.Feed(line->text, line->line_number, line->receive_ns, fixes_)) {
      issues_.Add(issue->line, issue->message);
    }
    EmitAll(out, stop);
    return engine::PollResult::kMore;
  }

  // A live stream stopped with Ctrl-C still holds its last epoch: emit it.
  void Flush(engine::Emitter& out) override {
    fixes_.clear();
    decoder_.Flush(fixes_);
    for (msgs::GnssFix& fix : fixes_)
      out.Emit(kOutFix, std::make_shared<msgs::GnssFix>(std::move(fix)));
  }

  void Close() override {
    if (!source_) return;
    const DecoderStats& d = decoder_.stats();
    const stream::LineSourceStats& s = source_->stats();
    std::string skipped;
    for (const auto& [type, n] : d.skipped) skipped += " " + type + "=" + std::to_string(n);
    std::cerr << kind_ << " " << source_->name() << ": " << s.lines << " lines, " << d.gga
              << " GGA, " << d.rmc << " RMC, " << d.fixes << " fixes (" << d.no_fix
              << " without a fix, " << d.receive_stamps << " stamped on receipt), "
              << issues_.count() << " rejected, " << s.overlong << " overlong";
    if (!s.first_overlong.empty()) std::cerr << " (first at line " << s.first_overlong[0] << ")";
    if (!skipped.empty()) std::cerr << "; skipped" << skipped;
    std::cerr << "\n";
    if (issues_.count() > 0) std::cerr << "  " << issues_.Summary() << "\n";
  }

 private:
  void EmitAll(engine::Emitter& out, const std::stop_token& stop) {
    for (msgs::GnssFix& fix : fixes_) {
      if (config_.pace > 0 && endpoint_.scheme == stream::Scheme::kFile) {
        pacer_.Wait(fix.header.stamp_ns, stop);
      }
      out.Emit(kOutFix, std::make_shared<msgs::GnssFix>(std::move(fix)));
    }
  }

  std::string kind_;
  NmeaSourceConfig config_;
  stream::Endpoint endpoint_;
  Decoder decoder_;
  stream::IssueLog issues_;
  stream::Pacer pacer_;
  std::unique_ptr<stream::LineSource> source_;
  std::vector<msgs::GnssFix> fixes_;
};

std::string Check(const engine::ParamValues& v, bool file_only) {
  const NmeaSourceConfig c = Binder().Build(v);
  try {
    const stream::Endpoint e = stream::ParseUrl(c.url);
    if (file_only && stream::IsNetwork(e)) {
      return "url '" + c.url +
             "' is a socket; gnss.nmea_file_source reads files only (use "
             "gnss.nmea_source for live input)";
    }
  } catch (const std::invalid_argument& err) {
    return err.what();
  }
  return "";
}

void Add(engine::Registry& registry, const std::string& kind, bool live) {
  engine::NodeType t;
  t.kind = kind;
  t.outputs = {engine::Port<msgs::GnssFix>("fix", "One fix per epoch (GGA and RMC merged)")};
  t.params = Binder().specs();
  t.source_mode = live ? engine::SourceMode::kLive : engine::SourceMode::kReplay;
  if (live) {
    t.summary = "GNSS fixes from NMEA 0183 over TCP, UDP or from a file (live)";
    t.description =
        "Reads GGA and RMC sentences of any talker, verifies their checksums, merges the "
        "two of one epoch into one GnssFix (docs/formats.md, line protocols). A live source: "
        "when the graph falls behind the oldest fix is dropped and counted. Bad lines are "
        "counted and the first few named (file:line) on stderr at close; they never stop "
        "the graph.";
  } else {
    t.summary = "GNSS fixes from an NMEA 0183 log file (replay, never drops)";
    t.description =
        "gnss.nmea_source for recorded logs: the same decoding, but a replay source that "
        "the graph holds back instead of dropping, so runs are deterministic.";
  }
  t.check = [live](const engine::ParamValues& v) { return Check(v, !live); };
  t.make_source = [kind](const engine::ParamValues& v) {
    return std::make_unique<NmeaSource>(kind, Binder().Build(v));
  };
  registry.Add(std::move(t));
}

}  // namespace

void RegisterNmeaSourceNode(engine::Registry& registry) {
  Add(registry, "gnss.nmea_source", true);
  Add(registry, "gnss.nmea_file_source", false);
}

}  // namespace navgraph::nmea
