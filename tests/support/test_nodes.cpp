#include "test_nodes.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace navgraph::testing {
namespace {

using engine::AtLeast;

// Port indices: the order of the inputs and outputs RegisterTestNodes declares. Every test
// type has at most one output; a sink's first input is its primary one, test.join_sink's
// second is the one joined to it.
constexpr int kInPrimary = 0, kInJoined = 1;
constexpr int kOutMessages = 0;

struct SourceConfig {
  int count = 10;
  double rate_hz = 10.0;  // stamps i / rate_hz (+ offset)
  double offset_s = 0.0;
  int points = 1;          // points per cloud
  double period_ms = 0.0;  // wall time between messages (live sources)
  int throw_at = -1;       // Poll throws at this index
  int flush = 0;           // messages Flush emits after the last one (continuing seq)
};

engine::ConfigBinder<SourceConfig> SourceBinder() {
  engine::ConfigBinder<SourceConfig> b;
  b.Param("count", &SourceConfig::count, "", "messages", AtLeast(0))
      .Param("rate_hz", &SourceConfig::rate_hz, "Hz", "stamp rate", AtLeast(1e-6))
      .Param("offset_s", &SourceConfig::offset_s, "s", "stamp offset")
      .Param("points", &SourceConfig::points, "", "points per cloud", AtLeast(0))
      .Param("period_ms", &SourceConfig::period_ms, "ms", "wall time between messages", AtLeast(0))
      .Param("throw_at", &SourceConfig::throw_at, "", "index at which Poll throws")
      .Param("flush", &SourceConfig::flush, "", "messages emitted by Flush", AtLeast(0));
  return b;
}

template <class Msg>
class CountingSource : public engine::SourceNode {
 public:
  explicit CountingSource(SourceConfig c) : c_(c) {}
  engine::PollResult Poll(engine::Emitter& out, const std::stop_token&) override {
    if (i_ >= c_.count) return engine::PollResult::kEnd;
    if (i_ == c_.throw_at) {
      ++i_;
      throw std::runtime_error("poll failure at " + std::to_string(i_ - 1));
    }
    if (c_.period_ms > 0)
      std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(c_.period_ms));
    EmitNext(out);
    return engine::PollResult::kMore;
  }
  void Flush(engine::Emitter& out) override {
    for (int k = 0; k < c_.flush; ++k) EmitNext(out);
  }

 private:
  void EmitNext(engine::Emitter& out) {
    auto m = std::make_shared<Msg>();
    m->header.seq = i_;
    m->header.stamp_ns = std::llround((c_.offset_s + i_ / c_.rate_hz) * 1e9);
    if constexpr (std::is_same_v<Msg, msgs::PointCloud>) m->points.resize(c_.points);
    ++i_;
    out.Emit(kOutMessages, std::move(m));
  }

  SourceConfig c_;
  int i_ = 0;
};

// Never produces; returns only when stop is requested.
class BlockingSource : public engine::SourceNode {
 public:
  engine::PollResult Poll(engine::Emitter&, const std::stop_token& stop) override {
    while (!stop.stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    return engine::PollResult::kEnd;
  }
};

struct PassConfig {
  int jitter_us = 0;  // sleep (seq * 7919 % 10) / 10 * jitter_us: scrambles completion order
  int throw_at = -1;  // throws on the message with this seq
  int delay_us = 0;   // fixed sleep per message
  int slow_seq = -1;  // this seq sleeps slow_us more
  int slow_us = 0;
  bool emit_on_close = false;  // Close emits one more cloud, seq = last + 1
};

engine::ConfigBinder<PassConfig> PassBinder() {
  engine::ConfigBinder<PassConfig> b;
  b.Param("jitter_us", &PassConfig::jitter_us, "us", "seq-dependent sleep", AtLeast(0))
      .Param("throw_at", &PassConfig::throw_at, "", "seq that throws")
      .Param("delay_us", &PassConfig::delay_us, "us", "fixed sleep", AtLeast(0))
      .Param("slow_seq", &PassConfig::slow_seq, "", "seq that sleeps slow_us")
      .Param("slow_us", &PassConfig::slow_us, "us", "extra sleep of slow_seq", AtLeast(0))
      .Param("emit_on_close", &PassConfig::emit_on_close, "", "emit one more cloud at close");
  return b;
}

class Pass : public engine::Node {
 public:
  explicit Pass(PassConfig c) : c_(c) {}
  void Process(engine::ProcessContext& ctx) override {
    auto in = ctx.Input<msgs::PointCloud>(kInPrimary);
    if (static_cast<int64_t>(in->header.seq) == c_.throw_at) {
      throw std::runtime_error("bad message " + std::to_string(in->header.seq));
    }
    int us = c_.delay_us + static_cast<int>((in->header.seq * 7919 % 10) * c_.jitter_us / 10);
    if (static_cast<int64_t>(in->header.seq) == c_.slow_seq) us += c_.slow_us;
    if (us > 0) std::this_thread::sleep_for(std::chrono::microseconds(us));
    last_ = in->header;
    ctx.Emit(kOutMessages, in);
  }
  void Close(engine::Emitter& out) override {
    if (!c_.emit_on_close) return;
    auto m = std::make_shared<msgs::PointCloud>();
    m->header = last_;
    m->header.seq += 1;
    m->header.stamp_ns += 100'000'000;
    out.Emit(kOutMessages, std::move(m));
  }

 private:
  PassConfig c_;
  msgs::Header last_;
};

struct SinkConfig {
  int delay_us = 0;
};

class Sink : public engine::Node {
 public:
  Sink(SinkConfig c, std::shared_ptr<Recorder> r) : c_(c), r_(std::move(r)) {}
  void Process(engine::ProcessContext& ctx) override {
    if (c_.delay_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(c_.delay_us));
    name_ = ctx.node_name();
    Recorder::Entry e{ctx.node_name(), ctx.header().seq, ctx.header().stamp_ns};
    if (ctx.Has(kInJoined)) {
      auto imu = ctx.Input<msgs::Imu>(kInJoined);
      e.joined_stamp_ns = imu->header.stamp_ns;
      e.joined_seq = imu->header.seq;
    }
    std::lock_guard lock(r_->mu);
    r_->entries.push_back(e);
  }
  void Close(engine::Emitter&) override {
    std::lock_guard lock(r_->mu);
    r_->closed.push_back(name_);
  }

 private:
  std::string name_;  // the instance name, known from the first message
  SinkConfig c_;
  std::shared_ptr<Recorder> r_;
};

}  // namespace

void RegisterTestNodes(engine::Registry& registry, std::shared_ptr<Recorder> recorder) {
  auto source = [&](std::string kind, engine::SourceMode mode, auto tag) {
    using Msg = decltype(tag);
    engine::NodeType t;
    t.kind = std::move(kind);
    t.summary = "test source";
    t.outputs = {engine::Port<Msg>("out", "counted messages")};
    t.params = SourceBinder().specs();
    t.source_mode = mode;
    t.make_source = [](const engine::ParamValues& v) {
      return std::make_unique<CountingSource<Msg>>(SourceBinder().Build(v));
    };
    registry.Add(std::move(t));
  };
  source("test.source", engine::SourceMode::kReplay, msgs::PointCloud{});
  source("test.live_source", engine::SourceMode::kLive, msgs::PointCloud{});
  source("test.imu_source", engine::SourceMode::kReplay, msgs::Imu{});

  engine::NodeType blocking;
  blocking.kind = "test.blocking_source";
  blocking.summary = "blocks until stopped";
  blocking.outputs = {engine::Port<msgs::PointCloud>("out", "nothing, ever")};
  blocking.make_source = [](const engine::ParamValues&) {
    return std::make_unique<BlockingSource>();
  };
  registry.Add(std::move(blocking));

  engine::NodeType pass;
  pass.kind = "test.pass";
  pass.summary = "pass-through";
  pass.inputs = {engine::Port<msgs::PointCloud>("in", "clouds")};
  pass.outputs = {engine::Port<msgs::PointCloud>("out", "the same clouds")};
  pass.params = PassBinder().specs();
  pass.parallel_safe = true;
  pass.make_node = [](const engine::ParamValues& v) {
    return std::make_unique<Pass>(PassBinder().Build(v));
  };
  registry.Add(std::move(pass));

  engine::ConfigBinder<SinkConfig> sink_binder;
  sink_binder.Param("delay_us", &SinkConfig::delay_us, "us", "sleep per message", AtLeast(0));
  auto sink = [&](std::string kind, std::vector<engine::PortSpec> inputs, engine::JoinPolicy join) {
    engine::NodeType t;
    t.kind = std::move(kind);
    t.summary = "records what it receives";
    t.inputs = std::move(inputs);
    t.params = sink_binder.specs();
    t.join = join;
    t.make_node = [recorder, sink_binder](const engine::ParamValues& v) {
      return std::make_unique<Sink>(sink_binder.Build(v), recorder);
    };
    registry.Add(std::move(t));
  };
  sink("test.sink", {engine::Port<msgs::PointCloud>("in", "clouds")}, engine::JoinPolicy::kNone);
  sink("test.join_sink",
       {engine::Port<msgs::PointCloud>("cloud", "primary"),
        engine::Port<msgs::Imu>("imu", "secondary")},
       engine::JoinPolicy::kNearestStamp);
  sink("test.imu_sink", {engine::Port<msgs::Imu>("in", "imu")}, engine::JoinPolicy::kNone);
}

}  // namespace navgraph::testing
