#include "navgraph/log/recorder.hpp"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "navgraph/log/codec.hpp"

namespace navgraph::log {

std::string TopicOf(const std::string& node, const std::string& port) {
  return "/" + node + "/" + port;
}

// Taps encode on the sending thread and queue; one writer thread merges the queues and
// writes (compression included), so that a sensor's thread never waits for a chunk to
// be compressed. Senders wait only when max_buffered_bytes are queued and the writer
// has not caught up.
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
    thread_ = std::thread([this] { WriterLoop(); });
  }

  ~Impl() {
    try {
      Close();
    } catch (...) {  // reported to callers of Close(); a destructor must not throw
    }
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
    {
      std::lock_guard lock(mu_);
      if (closed_) {
        if (error_) std::rethrow_exception(error_);
        return;
      }
      closed_ = true;
      for (auto& c : channels_) c.ended = true;
    }
    wake_writer_.notify_all();
    if (thread_.joinable()) thread_.join();
    std::lock_guard lock(mu_);
    if (!error_) {
      try {
        writer_->Close();
      } catch (...) {
        error_ = std::current_exception();
      }
    }
    if (error_) std::rethrow_exception(error_);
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
    std::unique_lock lock(mu_);
    if (error_) std::rethrow_exception(error_);
    if (closed_) return;
    // Back-pressure on a writer that cannot keep up (the writer forces the order when
    // the merge is what holds the bytes, so this wait ends).
    room_.wait(lock, [&] { return buffered_ <= options_.max_buffered_bytes || error_ || closed_; });
    if (error_) std::rethrow_exception(error_);
    if (closed_) return;
    buffered_ += p.data.size();
    c.queue.push_back(std::move(p));
    lock.unlock();
    wake_writer_.notify_one();
  }

  void OnEnd(size_t channel) {
    {
      std::lock_guard lock(mu_);
      channels_[channel].ended = true;
    }
    wake_writer_.notify_one();
  }

  // The earliest queued message, if the order is decided: every open channel has a
  // message queued (a channel's stamps that go back keep the order deterministic all
  // the same). Past max_buffered_bytes the earliest is taken anyway (counted).
  ChannelState* Next() {
    ChannelState* best = nullptr;
    bool blocked = false;
    for (auto& c : channels_) {
      if (c.queue.empty()) {
        if (!c.ended) blocked = true;
        continue;
      }
      if (!best || c.queue.front().log_time < best->queue.front().log_time) best = &c;
    }
    if (!best) return nullptr;
    if (blocked) {
      if (buffered_ <= options_.max_buffered_bytes) return nullptr;
      ++stats_.forced;
    }
    return best;
  }

  void WriterLoop() {
    std::unique_lock lock(mu_);
    for (;;) {
      ChannelState* c = Next();
      if (!c) {
        const bool done =
            std::all_of(channels_.begin(), channels_.end(),
                        [](const ChannelState& s) { return s.ended && s.queue.empty(); });
        if (done && closed_) return;
        wake_writer_.wait(lock);
        continue;
      }
      Pending p = std::move(c->queue.front());
      c->queue.pop_front();
      const uint16_t id = c->id;
      lock.unlock();
      try {
        writer_->Write(id, p.sequence, p.log_time, p.log_time, p.data);
      } catch (...) {
        lock.lock();
        error_ = std::current_exception();
        room_.notify_all();
        return;
      }
      lock.lock();
      ++stats_.messages;
      stats_.payload_bytes += p.data.size();
      buffered_ -= p.data.size();
      room_.notify_all();
    }
  }

  RecorderOptions options_;
  std::vector<ChannelState> channels_;
  std::unique_ptr<McapWriter> writer_;  // used by the writer thread, then by Close
  mutable std::mutex mu_;
  std::condition_variable wake_writer_, room_;
  size_t buffered_ = 0;
  bool closed_ = false;
  std::exception_ptr error_;
  Stats stats_;
  std::thread thread_;
};

Recorder::Recorder(const std::filesystem::path& file, std::vector<RecordedPort> ports,
                   RecorderOptions options)
    : impl_(std::make_unique<Impl>(file, std::move(ports), std::move(options))) {}
Recorder::~Recorder() = default;
std::vector<engine::PortTap> Recorder::Taps() { return impl_->Taps(); }
void Recorder::Close() { impl_->Close(); }
Recorder::Stats Recorder::stats() const { return impl_->stats(); }
const std::filesystem::path& Recorder::path() const { return impl_->path(); }

}  // namespace navgraph::log
