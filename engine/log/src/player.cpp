#include "navgraph/log/player.hpp"

#include <algorithm>
#include <chrono>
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
      message->header.seq = view.sequence + pass_ * (uint64_t{1} << 32);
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
    if (stopped || stop.stop_requested() || !options_.loop || loop_span_ == 0)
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

ReplayPlan PlanReplay(const std::filesystem::path& log, const engine::GraphSpec& graph,
                      const ReplayOptions& options) {
  ReplayPlan plan;
  McapReader reader(log);
  const Statistics& stats = reader.statistics();
  const uint64_t first = stats.message_start_time;
  const uint64_t last = stats.message_end_time;
  const uint64_t start = first + static_cast<uint64_t>(std::max(0.0, options.start_s) * 1e9);
  const uint64_t end = options.duration_s > 0
                           ? start + static_cast<uint64_t>(options.duration_s * 1e9)
                           : std::numeric_limits<uint64_t>::max();
  // A loop lasts the replayed span plus one mean message interval, so that the first
  // message of the next pass follows the last one as the next message would have.
  const uint64_t window_last = std::min(end - 1, last);
  uint64_t span = window_last > start ? window_last - start : 0;
  if (stats.message_count > 1 && last > first) span += (last - first) / (stats.message_count - 1);
  auto clock = std::make_shared<ReplayClock>(start, options.rate);

  std::map<std::string, std::vector<const Channel*>> by_node;
  for (const auto& [id, channel] : reader.channels()) {
    std::string node = MetadataOr(channel, "navgraph.node");
    if (node.empty()) {
      plan.unused.push_back(channel.topic + " (no navgraph.node metadata)");
      continue;
    }
    by_node[node].push_back(&channel);
  }
  std::set<std::string> used_nodes;
  for (const auto& node : graph.nodes) {
    if (!node.type->is_source()) continue;
    auto it = by_node.find(node.name);
    if (it == by_node.end()) {
      plan.kept.push_back(node.name);
      continue;
    }
    used_nodes.insert(node.name);
    std::vector<PortChannel> ports;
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
      ports.push_back(PortChannel{c->id, c->topic, index, codec});
    }
    plan.sources[node.name] = [log, name = node.name, ports, options, start, end, span, clock] {
      return std::make_unique<Player>(log, name, ports, options, start, end, span, clock);
    };
  }
  for (const auto& [node, channels] : by_node) {
    if (used_nodes.count(node)) continue;
    for (const Channel* c : channels) plan.unused.push_back(c->topic);
  }
  return plan;
}

}  // namespace navgraph::log
