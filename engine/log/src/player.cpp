#include "navgraph/log/player.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <set>
#include <thread>

#include "navgraph/log/codec.hpp"
#include "navgraph/log/mcap.hpp"

namespace navgraph::log {
namespace {

// Wall-clock pacing shared by every player of one replay, so that streams recorded
// together are replayed together: the first player to start fixes the origin.
class ReplayClock {
 public:
  ReplayClock(uint64_t log_origin, double rate) : log_origin_(log_origin), rate_(rate) {}

  // Sleeps until `log_time` is due; returns false if a stop was requested meanwhile.
  bool WaitFor(uint64_t log_time, const std::stop_token& stop) {
    if (rate_ <= 0.0) return !stop.stop_requested();
    std::call_once(started_, [&] { wall_origin_ = std::chrono::steady_clock::now(); });
    const double offset_s =
        log_time > log_origin_ ? static_cast<double>(log_time - log_origin_) * 1e-9 / rate_ : 0.0;
    const auto due = wall_origin_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>(offset_s));
    // Sleep in short slices so a stop is honoured promptly.
    while (!stop.stop_requested()) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= due) return true;
      std::this_thread::sleep_for(
          std::min<std::chrono::steady_clock::duration>(due - now, std::chrono::milliseconds(50)));
    }
    return false;
  }

 private:
  uint64_t log_origin_;
  double rate_;
  std::once_flag started_;
  std::chrono::steady_clock::time_point wall_origin_;
};

struct PortChannel {
  uint16_t channel_id = 0;
  std::string topic;
  int port = 0;
  const MessageCodec* codec = nullptr;
  uint64_t sequence_span = 1;  // sequences in the window: a loop pass numbers on from there
};

class Player final : public engine::SourceNode {
 public:
  Player(std::filesystem::path log, std::string node, std::vector<PortChannel> channels,
         ReplayOptions options, uint64_t window_start, uint64_t window_end, uint64_t loop_span,
         std::shared_ptr<ReplayClock> clock)
      : log_(std::move(log)),
        node_(std::move(node)),
        channels_(std::move(channels)),
        options_(options),
        window_start_(window_start),
        window_end_(window_end),
        loop_span_(loop_span),
        clock_(std::move(clock)) {}

  // PlanReplay's reader checked the data-section CRC already; chunk CRCs are still
  // checked as each chunk is read.
  void Open() override {
    OpenOptions options;
    options.verify_data_section_crc = false;
    reader_ = std::make_unique<McapReader>(log_, options);
  }

  engine::PollResult Poll(engine::Emitter& out, const std::stop_token& stop) override {
    ReadOptions read;
    for (const auto& c : channels_) read.topics.push_back(c.topic);
    read.start_time = window_start_;
    read.end_time = window_end_;
    const uint64_t shift = pass_ * loop_span_;
    bool stopped = false;
    uint64_t delivered = 0;
    reader_->ReadMessages(read, [&](const MessageView& view) {
      const PortChannel* pc = Find(view.channel->id);
      if (!pc) return true;
      if (!clock_->WaitFor(view.log_time + shift, stop)) {
        stopped = true;
        return false;
      }
      std::shared_ptr<msgs::Message> message;
      try {
        message = pc->codec->Decode(view.data);
      } catch (const DecodeError& e) {
        if (++decode_errors_ <= 5)
          std::fprintf(stderr, "replay %s: %s: message at log time %llu ns skipped: %s\n",
                       log_.c_str(), pc->topic.c_str(),
                       static_cast<unsigned long long>(view.log_time), e.what());
        return true;
      }
      message->header.seq = view.sequence + pass_ * pc->sequence_span;
      ++delivered;
      message->header.stamp_ns += static_cast<int64_t>(shift);
      out.EmitTyped(pc->port, engine::TypedMessage{std::move(message), &pc->codec->type()});
      return !stop.stop_requested();
    });
    if (pass_ == 0) {
      // Each issue names the file and the byte offset already.
      for (const auto& issue : reader_->issues())
        std::fprintf(stderr, "replay: %s\n", issue.what.c_str());
    }
    ++pass_;
    // A pass that delivered nothing would loop idle forever.
    if (stopped || stop.stop_requested() || !options_.loop || loop_span_ == 0 || delivered == 0)
      return engine::PollResult::kEnd;
    return engine::PollResult::kMore;
  }

  void Close() override {
    if (decode_errors_ > 5)
      std::fprintf(stderr, "replay %s: node %s: %llu messages could not be decoded\n", log_.c_str(),
                   node_.c_str(), static_cast<unsigned long long>(decode_errors_));
  }

 private:
  const PortChannel* Find(uint16_t id) const {
    for (const auto& c : channels_) {
      if (c.channel_id == id) return &c;
    }
    return nullptr;
  }

  std::filesystem::path log_;
  std::string node_;
  std::vector<PortChannel> channels_;
  ReplayOptions options_;
  uint64_t window_start_, window_end_, loop_span_;
  std::shared_ptr<ReplayClock> clock_;
  std::unique_ptr<McapReader> reader_;
  uint64_t pass_ = 0;
  uint64_t decode_errors_ = 0;
};

std::string MetadataOr(const Channel& c, const std::string& key) {
  auto it = c.metadata.find(key);
  return it == c.metadata.end() ? std::string() : it->second;
}

}  // namespace

namespace {

// Seconds to nanoseconds for an offset from the command line, saturating (no UB for
// absurd values) and rounded (2.01 s is 2'010'000'000 ns, not one less).
uint64_t OffsetNs(double seconds) {
  if (!(seconds > 0)) return 0;
  const double ns = std::round(seconds * 1e9);
  return ns >= 1.8e19 ? std::numeric_limits<uint64_t>::max() : static_cast<uint64_t>(ns);
}

uint64_t SaturatingAdd(uint64_t a, uint64_t b) {
  return a > std::numeric_limits<uint64_t>::max() - b ? std::numeric_limits<uint64_t>::max()
                                                      : a + b;
}

}  // namespace

ReplayPlan PlanReplay(const std::filesystem::path& log, const engine::GraphSpec& graph,
                      const ReplayOptions& options) {
  ReplayPlan plan;
  McapReader reader(log);

  // Which node each channel belongs to, and which of the graph's sources it feeds.
  std::map<std::string, std::vector<const Channel*>> by_node;
  for (const auto& [id, channel] : reader.channels()) {
    std::string node = MetadataOr(channel, "navgraph.node");
    if (node.empty()) {
      plan.unused.push_back(channel.topic + " (no navgraph.node metadata)");
      continue;
    }
    by_node[node].push_back(&channel);
  }
  std::map<std::string, std::vector<PortChannel>> players;
  for (const auto& node : graph.nodes) {
    if (!node.type->is_source()) continue;
    auto it = by_node.find(node.name);
    if (it == by_node.end()) {
      plan.kept.push_back(node.name);
      continue;
    }
    std::vector<PortChannel>& ports = players[node.name];
    for (const Channel* c : it->second) {
      const std::string port = MetadataOr(*c, "navgraph.port");
      const int index = node.type->OutputIndex(port);
      const auto schema = reader.schemas().find(c->schema_id);
      const MessageCodec* codec = schema == reader.schemas().end()
                                      ? nullptr
                                      : FindCodec(schema->second.name, c->message_encoding);
      if (index < 0) {
        plan.errors.push_back("log channel " + c->topic + ": node '" + node.name + "' (" +
                              node.kind + ") has no output port '" + port + "'");
        continue;
      }
      if (!codec) {
        plan.errors.push_back("log channel " + c->topic + ": no decoder for schema '" +
                              (schema == reader.schemas().end() ? "" : schema->second.name) +
                              "' in encoding '" + c->message_encoding + "'");
        continue;
      }
      if (&codec->type() != node.type->outputs[index].type) {
        plan.errors.push_back("log channel " + c->topic + " holds " +
                              std::string(codec->type().name) + " but " + node.name + "." + port +
                              " sends " + std::string(node.type->outputs[index].type->name));
        continue;
      }
      ports.push_back(PortChannel{c->id, c->topic, index, codec, 0});
    }
    for (const auto& out : node.type->outputs) {
      const bool logged = std::any_of(ports.begin(), ports.end(), [&](const PortChannel& pc) {
        return node.type->outputs[pc.port].name == out.name;
      });
      if (!logged)
        plan.notes.push_back("node '" + node.name + "' is replayed but its port '" + out.name +
                             "' is not in the log: it sends nothing");
    }
  }
  for (const auto& [node, channels] : by_node) {
    if (players.count(node)) continue;
    for (const Channel* c : channels) plan.unused.push_back(c->topic);
  }
  if (players.empty() || !plan.errors.empty()) return plan;

  // The time range of what is replayed, from the messages themselves: channels of
  // other clocks, a missing Statistics record or a cut-off file must not move it.
  ReadOptions all;
  std::map<uint16_t, std::pair<uint32_t, uint32_t>> sequences;  // per channel: min, max
  for (const auto& [node, ports] : players) {
    for (const auto& pc : ports) all.topics.push_back(pc.topic);
  }
  // Messages come in log-time order: the first one delivered is the earliest.
  uint64_t first = 0;
  bool any = false;
  reader.ReadMessages(all, [&](const MessageView& m) {
    first = m.log_time;
    any = true;
    return false;
  });
  if (!any) {
    plan.errors.push_back("the log holds no message of the replayed channels");
    return plan;
  }
  const uint64_t start = SaturatingAdd(first, OffsetNs(options.start_s));
  const uint64_t end = options.duration_s > 0 ? SaturatingAdd(start, OffsetNs(options.duration_s))
                                              : std::numeric_limits<uint64_t>::max();
  uint64_t in_window = 0, window_first = 0, window_last = 0;
  ReadOptions window = all;
  window.start_time = start;
  window.end_time = end;
  reader.ReadMessages(window, [&](const MessageView& m) {
    if (in_window++ == 0) window_first = m.log_time;
    window_last = std::max(window_last, m.log_time);
    auto [it, fresh] = sequences.try_emplace(m.channel->id, m.sequence, m.sequence);
    if (!fresh) {
      it->second.first = std::min(it->second.first, m.sequence);
      it->second.second = std::max(it->second.second, m.sequence);
    }
    return true;
  });
  if (in_window == 0) {
    uint64_t last = first;  // only for the message: one more pass, on the error path
    reader.ReadMessages(all, [&](const MessageView& m) {
      last = std::max(last, m.log_time);
      return true;
    });
    char text[200];
    std::snprintf(text, sizeof text,
                  "the replay window holds no message: the replayed channels span %.3f s "
                  "(log time %.3f to %.3f)",
                  static_cast<double>(last - first) * 1e-9, static_cast<double>(first) * 1e-9,
                  static_cast<double>(last) * 1e-9);
    plan.errors.push_back(text);
    return plan;
  }
  // A loop pass lasts the window: its duration if given, else from its start to its
  // last message plus one mean interval (so the next pass follows as the next message
  // would have).
  uint64_t span = 0;
  if (options.duration_s > 0 && end != std::numeric_limits<uint64_t>::max()) {
    span = end - start;
  } else {
    span = window_last - start;
    if (in_window > 1) span += (window_last - window_first) / (in_window - 1);
  }
  if (options.loop && span == 0)
    plan.notes.push_back("the window holds a single instant: --loop plays it once");
  auto clock = std::make_shared<ReplayClock>(start, options.rate);
  for (auto& [node, ports] : players) {
    for (auto& pc : ports) {
      const auto it = sequences.find(pc.channel_id);
      pc.sequence_span =
          it == sequences.end() ? 1 : uint64_t{it->second.second} - it->second.first + 1;
      if (options.loop && &pc.codec->type() == &engine::TypeOf<msgs::RawPacket>())
        plan.notes.push_back("--loop replays " + pc.topic +
                             " as recorded: the sensor's own clock in the packets repeats each "
                             "pass (a decoder sees time go back)");
    }
    plan.sources[node] = [log, name = node, ports, options, start, end, span, clock] {
      return std::make_unique<Player>(log, name, ports, options, start, end, span, clock);
    };
  }
  return plan;
}

}  // namespace navgraph::log
