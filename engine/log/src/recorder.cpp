#include "navgraph/log/recorder.hpp"

#include <deque>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "navgraph/log/codec.hpp"

namespace navgraph::log {

std::string TopicOf(const std::string& node, const std::string& port) {
  return "/" + node + "/" + port;
}

class Recorder::Impl {
 public:
  Impl(const std::filesystem::path& file, std::vector<RecordedPort> ports, RecorderOptions options)
      : options_(std::move(options)) {
    for (auto& p : ports) {
      const MessageCodec* codec = p.type ? FindCodec(*p.type) : nullptr;
      if (!codec)
        throw std::invalid_argument(
            "cannot record " + p.node + "." + p.port + ": messages of type " +
            std::string(p.type ? p.type->name : "?") + " have no log encoding");
      ChannelState c;
      c.port = std::move(p);
      c.codec = codec;
      channels_.push_back(std::move(c));
    }
    writer_ = std::make_unique<McapWriter>(file, options_.writer);
    // Schemas and channels in port order: the same ids every run.
    for (auto& c : channels_) {
      const uint16_t schema =
          writer_->AddSchema(std::string(c.codec->schema_name()),
                             std::string(c.codec->schema_encoding()), c.codec->schema_data());
      c.id = writer_->AddChannel(TopicOf(c.port.node, c.port.port),
                                 std::string(c.codec->message_encoding()), schema,
                                 {{"navgraph.node", c.port.node},
                                  {"navgraph.port", c.port.port},
                                  {"navgraph.type", std::string(c.port.type->name)}});
    }
    if (!options_.metadata.empty()) writer_->WriteMetadata("navgraph", options_.metadata);
  }

  std::vector<engine::PortTap> Taps() {
    std::vector<engine::PortTap> taps;
    for (size_t i = 0; i < channels_.size(); ++i) {
      taps.push_back({channels_[i].port.node, channels_[i].port.port,
                      [this, i](const engine::TypedMessage& m) { OnMessage(i, m); },
                      [this, i] { OnEnd(i); }});
    }
    return taps;
  }

  void Close() {
    std::lock_guard lock(mu_);
    if (closed_) return;
    for (auto& c : channels_) c.ended = true;
    WriteReady(/*force=*/false);
    closed_ = true;
    writer_->Close();
  }

  Stats stats() const {
    std::lock_guard lock(mu_);
    return stats_;
  }
  const std::filesystem::path& path() const { return writer_->path(); }

 private:
  struct Pending {
    uint64_t log_time;
    uint32_t sequence;
    std::vector<uint8_t> data;
  };
  struct ChannelState {
    RecordedPort port;
    const MessageCodec* codec = nullptr;
    uint16_t id = 0;
    bool ended = false;
    std::deque<Pending> queue;
  };

  void OnMessage(size_t channel, const engine::TypedMessage& m) {
    ChannelState& c = channels_[channel];
    if (m.type != c.port.type) return;  // the runtime checks port types: cannot happen
    Pending p;
    const int64_t stamp = m.message->header.stamp_ns;
    p.log_time = stamp < 0 ? 0 : static_cast<uint64_t>(stamp);
    p.sequence = static_cast<uint32_t>(m.message->header.seq);
    c.codec->Encode(*m.message, p.data);  // on the sender's thread, outside the lock
    std::lock_guard lock(mu_);
    if (closed_) return;
    buffered_ += p.data.size();
    c.queue.push_back(std::move(p));
    WriteReady(buffered_ > options_.max_buffered_bytes);
  }

  void OnEnd(size_t channel) {
    std::lock_guard lock(mu_);
    if (closed_) return;
    channels_[channel].ended = true;
    WriteReady(false);
  }

  // Writes the earliest queued message while the order is decided: every open channel
  // has a message queued (it cannot send an earlier one... unless its stamps go back,
  // which keeps the order deterministic all the same). With `force`, writes until the
  // buffer is back under its bound.
  void WriteReady(bool force) {
    for (;;) {
      ChannelState* best = nullptr;
      bool blocked = false;
      for (auto& c : channels_) {
        if (c.queue.empty()) {
          if (!c.ended) blocked = true;
          continue;
        }
        if (!best || c.queue.front().log_time < best->queue.front().log_time) best = &c;
      }
      if (!best) return;
      if (blocked) {
        if (!force || buffered_ <= options_.max_buffered_bytes) return;
        ++stats_.forced;
      }
      Pending& p = best->queue.front();
      writer_->Write(best->id, p.sequence, p.log_time, p.log_time, p.data);
      ++stats_.messages;
      stats_.payload_bytes += p.data.size();
      buffered_ -= p.data.size();
      best->queue.pop_front();
    }
  }

  RecorderOptions options_;
  std::vector<ChannelState> channels_;
  std::unique_ptr<McapWriter> writer_;
  mutable std::mutex mu_;
  size_t buffered_ = 0;
  bool closed_ = false;
  Stats stats_;
};

Recorder::Recorder(const std::filesystem::path& file, std::vector<RecordedPort> ports,
                   RecorderOptions options)
    : impl_(std::make_unique<Impl>(file, std::move(ports), std::move(options))) {}
Recorder::~Recorder() {
  try {
    impl_->Close();
  } catch (...) {  // a destructor must not throw; Close() reports to callers who ask
  }
}
std::vector<engine::PortTap> Recorder::Taps() { return impl_->Taps(); }
void Recorder::Close() { impl_->Close(); }
Recorder::Stats Recorder::stats() const { return impl_->stats(); }
const std::filesystem::path& Recorder::path() const { return impl_->path(); }

}  // namespace navgraph::log
