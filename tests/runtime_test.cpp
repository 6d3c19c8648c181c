// The runtime: ordering after parallel nodes, joins, errors under skip and stop,
// cancellation, live drops, back-pressure, the trace file.

#include "navgraph/engine/runtime.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "support/test_nodes.hpp"

namespace navgraph::engine {
namespace {

using ::testing::HasSubstr;

class RuntimeTest : public ::testing::Test {
 protected:
  RuntimeTest() { testing::RegisterTestNodes(registry_, recorder_); }

  GraphSpec Graph(const std::string& yaml) {
    LoadResult r = LoadGraphString(yaml, "test.yaml", registry_);
    std::string errors;
    for (const auto& d : r.errors) errors += d.ToString() + "\n";
    EXPECT_TRUE(r.ok()) << errors;
    return r.graph;
  }
  RunReport Run(const GraphSpec& g, RunOptions options = {}) {
    Runtime runtime(g, options);
    return runtime.Run();
  }
  static const NodeStats& Stats(const RunReport& r, const std::string& node) {
    for (const auto& n : r.stats.nodes) {
      if (n.name == node) return n;
    }
    throw std::runtime_error("no node " + node);
  }

  // Registers test.bad_open, a node whose Open calls `fail`.
  void AddBadOpen(void (*fail)()) {
    NodeType t;
    t.kind = "test.bad_open";
    t.summary = "fails to open";
    t.inputs = {Port<msgs::PointCloud>("in", "")};
    struct Bad : Node {
      explicit Bad(void (*f)()) : fail(f) {}
      void Open() override { fail(); }
      void Process(ProcessContext&) override {}
      void (*fail)();
    };
    t.make_node = [fail](const ParamValues&) { return std::make_unique<Bad>(fail); };
    registry_.Add(std::move(t));
  }

  Registry registry_;
  std::shared_ptr<testing::Recorder> recorder_ = std::make_shared<testing::Recorder>();
};

TEST_F(RuntimeTest, ChainDeliversEveryMessageInOrder) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 100}}
  a: {type: test.pass}
  b: {type: test.pass}
  sink: {type: test.sink}
edges: [src.out -> a.in, a.out -> b.in, b.out -> sink.in]
)");
  const RunReport r = Run(g);
  EXPECT_TRUE(r.ok);
  const auto seen = recorder_->Of("sink");
  ASSERT_EQ(seen.size(), 100u);
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i].seq, i);
  EXPECT_EQ(Stats(r, "src").emitted, 100u);
  EXPECT_EQ(Stats(r, "sink").calls, 100u);
  EXPECT_EQ(recorder_->closed, std::vector<std::string>{"sink"});
}

// A parallel node whose calls finish out of order (seq-dependent sleeps) still hands
// its outputs on in sequence order.
class ParallelOrderTest : public RuntimeTest, public ::testing::WithParamInterface<int> {};

TEST_P(ParallelOrderTest, OrderIsRestoredAfterAParallelNode) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 200}}
  work: {type: test.pass, concurrency: parallel, params: {jitter_us: 2000}}
  sink: {type: test.sink}
edges:
  - {from: src.out, to: work.in, queue: 16}
  - work.out -> sink.in
)");
  RunOptions options;
  options.threads = GetParam();
  const RunReport r = Run(g, options);
  ASSERT_TRUE(r.ok);
  const auto seen = recorder_->Of("sink");
  ASSERT_EQ(seen.size(), 200u);
  for (size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i].seq, i) << "at " << i;
}

INSTANTIATE_TEST_SUITE_P(Threads, ParallelOrderTest, ::testing::Values(1, 2, 4));

// What a source still holds when its input ends (a GNSS epoch waiting for its last
// sentence) goes out through Flush, before the graph closes, in sequence.
TEST_F(RuntimeTest, SourceFlushEmitsWhatTheSourceHeld) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 5, flush: 2}}
  a: {type: test.pass, concurrency: parallel}
  sink: {type: test.sink}
edges: [src.out -> a.in, a.out -> sink.in]
)");
  const RunReport r = Run(g);
  EXPECT_TRUE(r.ok);
  const auto seen = recorder_->Of("sink");
  ASSERT_EQ(seen.size(), 7u);
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i].seq, i);
  EXPECT_EQ(Stats(r, "src").emitted, 7u);
}

TEST_F(RuntimeTest, FanOutDeliversToEveryConsumer) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 20}}
  s1: {type: test.sink}
  s2: {type: test.sink}
edges: [src.out -> s1.in, src.out -> s2.in]
)");
  Run(g);
  EXPECT_EQ(recorder_->Of("s1").size(), 20u);
  EXPECT_EQ(recorder_->Of("s2").size(), 20u);
}

TEST_F(RuntimeTest, ThrowUnderSkipDropsOnlyThatMessage) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 10}}
  bad: {type: test.pass, on_error: skip, params: {throw_at: 3}}
  sink: {type: test.sink}
edges: [src.out -> bad.in, bad.out -> sink.in]
)");
  const RunReport r = Run(g);
  EXPECT_TRUE(r.ok);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].node, "bad");
  EXPECT_EQ(r.errors[0].stamp_ns, 300'000'000);
  EXPECT_THAT(
      r.errors[0].ToString(),
      HasSubstr("node 'bad' (test.pass) failed in process at stamp 300000000 ns: bad message 3"));
  std::set<uint64_t> seqs;
  for (const auto& e : recorder_->Of("sink")) seqs.insert(e.seq);
  EXPECT_EQ(seqs.size(), 9u);
  EXPECT_EQ(seqs.count(3), 0u);
  EXPECT_EQ(Stats(r, "bad").errors, 1u);
}

TEST_F(RuntimeTest, ThrowUnderStopStopsTheGraphAndStillFlushes) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 100000, period_ms: 0.2}}
  bad: {type: test.pass, on_error: stop, params: {throw_at: 5}}
  sink: {type: test.sink}
edges: [src.out -> bad.in, bad.out -> sink.in]
)");
  const RunReport r = Run(g);
  EXPECT_FALSE(r.ok);
  ASSERT_GE(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].node, "bad");
  // The source stopped long before its 100000 messages (0.2 ms apart = 20 s).
  EXPECT_LT(Stats(r, "src").emitted, 50000u);
  // Everything before the failure reached the sink, and the sink was closed.
  const auto seen = recorder_->Of("sink");
  ASSERT_GE(seen.size(), 5u);
  for (uint64_t i = 0; i < 5; ++i) EXPECT_EQ(seen[i].seq, i);
  EXPECT_EQ(recorder_->closed, std::vector<std::string>{"sink"});
}

TEST_F(RuntimeTest, SourceErrorUnderStop) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 10, throw_at: 4}}
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)");
  const RunReport r = Run(g);
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].phase, "poll");
  EXPECT_EQ(recorder_->Of("sink").size(), 4u);
}

TEST_F(RuntimeTest, CancellationWithABlockedSourceReturnsPromptly) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.blocking_source}
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)");
  Runtime runtime(g, {});
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    runtime.RequestStop();
  });
  const auto t0 = std::chrono::steady_clock::now();
  const RunReport r = runtime.Run();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stopper.join();
  EXPECT_TRUE(r.ok);
  EXPECT_LT(s, 5.0);                        // generous bound; the point is that Run returns at all
  EXPECT_EQ(recorder_->closed.size(), 1u);  // the sink was closed
}

TEST_F(RuntimeTest, StopFlagInterruptsTheRun) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.blocking_source}
  sink: {type: test.sink}
edges: [src.out -> sink.in]
)");
  std::atomic<bool> flag{false};
  RunOptions options;
  options.stop_flag = &flag;
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    flag = true;
  });
  const RunReport r = Run(g, options);
  t.join();
  EXPECT_TRUE(r.interrupted);
  EXPECT_TRUE(r.ok);
}

// Replay: a slow consumer holds the source back; nothing is dropped and no queue grows
// past its capacity (plus the one message a call may add).
TEST_F(RuntimeTest, ReplayNeverDropsAndQueuesStayBounded) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 60}}
  sink: {type: test.sink, params: {delay_us: 1000}}
edges:
  - {from: src.out, to: sink.in, queue: 3}
)");
  const RunReport r = Run(g);
  EXPECT_EQ(recorder_->Of("sink").size(), 60u);
  EXPECT_EQ(Stats(r, "src").drops, 0u);
  EXPECT_LE(Stats(r, "sink").queue_depth_max, 4u);
}

// Live: the source produces faster than the sink consumes; it drops its oldest frames
// and counts every one: received + dropped = produced.
TEST_F(RuntimeTest, LiveSourceDropsTheOldestAndCountsEveryDrop) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.live_source, params: {count: 200, period_ms: 0.1}}
  sink: {type: test.sink, params: {delay_us: 2000}}
edges:
  - {from: src.out, to: sink.in, queue: 2}
)");
  const RunReport r = Run(g);
  const auto seen = recorder_->Of("sink");
  const uint64_t drops = Stats(r, "src").drops;
  EXPECT_GT(drops, 0u);
  EXPECT_EQ(seen.size() + drops, 200u);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_LT(seen[i - 1].seq, seen[i].seq);
  // The newest frame is never the one dropped.
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back().seq, 199u);
}

TEST_F(RuntimeTest, LiveDropsAreCountersInTheTrace) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.live_source, params: {count: 100, period_ms: 0.1}}
  sink: {type: test.sink, params: {delay_us: 2000}}
edges:
  - {from: src.out, to: sink.in, queue: 1}
)");
  RunOptions options;
  options.profile = true;
  Runtime runtime(g, options);
  const RunReport r = runtime.Run();
  const auto file = std::filesystem::path(::testing::TempDir()) / "navgraph_drops_trace.json";
  runtime.WriteTrace(file);
  std::ifstream in(file);
  const nlohmann::json trace = nlohmann::json::parse(in);
  uint64_t last = 0;
  for (const auto& e : trace["traceEvents"]) {
    if (e["ph"] == "C" && e["name"] == "drops src")
      last = std::max<uint64_t>(last, e["args"]["drops"].get<uint64_t>());
  }
  EXPECT_GT(last, 0u);
  EXPECT_EQ(last, Stats(r, "src").drops);
}

TEST_F(RuntimeTest, DropOldestEdgeCountsDrops) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 100}}
  fast: {type: test.sink}
  slow: {type: test.sink, params: {delay_us: 2000}}
edges:
  - src.out -> fast.in
  - {from: src.out, to: slow.in, queue: 2, policy: drop_oldest}
)");
  const RunReport r = Run(g);
  EXPECT_EQ(recorder_->Of("fast").size(), 100u);
  const uint64_t drops = Stats(r, "slow").drops;
  EXPECT_GT(drops, 0u);
  EXPECT_EQ(recorder_->Of("slow").size() + drops, 100u);
  EXPECT_EQ(recorder_->Of("slow").back().seq, 99u);
}

// ---- joins ----------------------------------------------------------------------

// Clouds at 10 Hz; IMU at 100 Hz offset by 3 ms: the nearest IMU sample of cloud i is
// sample 10 i (3 ms away).
TEST_F(RuntimeTest, NearestStampJoin) {
  const GraphSpec g = Graph(R"(
nodes:
  cloud: {type: test.source, params: {count: 20, rate_hz: 10}}
  imu: {type: test.imu_source, params: {count: 200, rate_hz: 100, offset_s: 0.003}}
  join:
    type: test.join_sink
    join: {policy: nearest, tolerance: 0.004}
edges: [cloud.out -> join.cloud, imu.out -> join.imu]
)");
  const RunReport r = Run(g);
  const auto seen = recorder_->Of("join");
  ASSERT_EQ(seen.size(), 20u);
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].seq, i);
    EXPECT_EQ(seen[i].joined_seq, 10 * i);
    EXPECT_EQ(seen[i].joined_stamp_ns - seen[i].stamp_ns, 3'000'000);
  }
}

TEST_F(RuntimeTest, NearestStampJoinRespectsTheTolerance) {
  const GraphSpec g = Graph(R"(
nodes:
  cloud: {type: test.source, params: {count: 10, rate_hz: 10}}
  imu: {type: test.imu_source, params: {count: 10, rate_hz: 10, offset_s: 0.02}}
  join:
    type: test.join_sink
    join: {policy: nearest, tolerance: 0.01}
edges: [cloud.out -> join.cloud, imu.out -> join.imu]
)");
  const RunReport r = Run(g);
  EXPECT_TRUE(recorder_->Of("join").empty());
  EXPECT_EQ(Stats(r, "join").join_discarded, 10u);  // every cloud, none matched
  EXPECT_THAT(r.stats.ToTable(), HasSubstr("join join: 10 primary messages formed no set"));
}

// A join whose secondary stream never comes names that stream as its blocker.
TEST_F(RuntimeTest, StalledJoinNamesItsBlocker) {
  const GraphSpec g = Graph(R"(
nodes:
  cloud: {type: test.source, params: {count: 5}}
  imu: {type: test.imu_source, params: {count: 0}}
  join: {type: test.join_sink, join: exact}
edges: [cloud.out -> join.cloud, imu.out -> join.imu]
)");
  const RunReport r = Run(g);
  EXPECT_TRUE(recorder_->Of("join").empty());
  EXPECT_EQ(Stats(r, "join").join_blocked_on, "imu");
  EXPECT_EQ(Stats(r, "join").join_discarded, 5u);
  EXPECT_THAT(r.stats.ToTable(), HasSubstr("waiting for 'imu'"));
}

TEST_F(RuntimeTest, ExactSequenceJoin) {
  // Clouds 0..9, IMU 0..14: sets for seq 0..9, IMU 10..14 unmatched.
  const GraphSpec g = Graph(R"(
nodes:
  cloud: {type: test.source, params: {count: 10}}
  imu: {type: test.imu_source, params: {count: 15, rate_hz: 37}}
  join: {type: test.join_sink, join: exact}
edges: [cloud.out -> join.cloud, imu.out -> join.imu]
)");
  Run(g);
  const auto seen = recorder_->Of("join");
  ASSERT_EQ(seen.size(), 10u);
  for (size_t i = 0; i < seen.size(); ++i) {
    EXPECT_EQ(seen[i].seq, i);
    EXPECT_EQ(seen[i].joined_seq, i);
  }
}

TEST_F(RuntimeTest, LatestValueJoin) {
  // The IMU stream finishes before the first cloud is even produced (1 ms periods on
  // the clouds), so every cloud sees the last IMU sample.
  const GraphSpec g = Graph(R"(
nodes:
  cloud: {type: test.source, params: {count: 5, period_ms: 20}}
  imu: {type: test.imu_source, params: {count: 3}}
  join: {type: test.join_sink, join: latest}
edges: [cloud.out -> join.cloud, imu.out -> join.imu]
)");
  Run(g);
  const auto seen = recorder_->Of("join");
  ASSERT_EQ(seen.size(), 5u);
  for (const auto& e : seen) EXPECT_EQ(e.joined_seq, 2u);
}

// ---- profiling --------------------------------------------------------------------

TEST_F(RuntimeTest, TraceIsJsonWithEventsForEveryNode) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 30}}
  a: {type: test.pass, concurrency: parallel}
  b: {type: test.pass}
  sink: {type: test.sink}
edges: [src.out -> a.in, a.out -> b.in, b.out -> sink.in]
)");
  RunOptions options;
  options.profile = true;
  options.threads = 2;
  Runtime runtime(g, options);
  const RunReport r = runtime.Run();
  ASSERT_TRUE(r.ok);
  const auto file = std::filesystem::path(::testing::TempDir()) / "navgraph_trace.json";
  runtime.WriteTrace(file);
  std::ifstream in(file);
  const nlohmann::json trace = nlohmann::json::parse(in);  // throws if not JSON
  std::map<std::string, int> slices;
  std::set<uint64_t> flow_starts, flow_ends;
  bool counter = false;
  for (const auto& e : trace["traceEvents"]) {
    const std::string ph = e["ph"];
    if (ph == "X") {
      ++slices[e["name"]];
      EXPECT_GT(e["tid"].get<int>(), 0);
      EXPECT_GE(e["dur"].get<double>(), 0.0);
    }
    if (ph == "s") flow_starts.insert(e["id"].get<uint64_t>());
    if (ph == "f") flow_ends.insert(e["id"].get<uint64_t>());
    if (ph == "C") counter = true;
  }
  EXPECT_EQ(slices["src"], 30);  // a source's slice is its emission
  EXPECT_EQ(slices["a"], 30);
  EXPECT_EQ(slices["b"], 30);
  EXPECT_EQ(slices["sink"], 30);
  // One flow per hop (src->a, a->b, b->sink), each started in the producer's slice and
  // ended in the consumer's: Perfetto draws every message's path.
  EXPECT_EQ(flow_starts.size(), 90u);
  EXPECT_EQ(flow_ends, flow_starts);
  // Perfetto binds a flow event to the slice enclosing it on its thread: there must be one.
  for (const auto& e : trace["traceEvents"]) {
    if (e["ph"] != "s" && e["ph"] != "f") continue;
    const double t = e["ts"];
    bool enclosed = false;
    for (const auto& x : trace["traceEvents"]) {
      if (x["ph"] == "X" && x["tid"] == e["tid"] && x["ts"].get<double>() <= t &&
          t <= x["ts"].get<double>() + x["dur"].get<double>()) {
        enclosed = true;
        break;
      }
    }
    ASSERT_TRUE(enclosed) << e.dump();
  }
  EXPECT_TRUE(counter);
  // Stats: latencies and end-to-end at the sink.
  EXPECT_EQ(Stats(r, "a").latency.count, 30u);
  EXPECT_EQ(Stats(r, "sink").end_to_end.count, 30u);
  const nlohmann::json stats = nlohmann::json::parse(r.stats.ToJson());
  EXPECT_EQ(stats["nodes"].size(), 4u);
  EXPECT_EQ(stats["nodes"][3]["calls"], 30);
}

TEST_F(RuntimeTest, OpenFailureRefusesToStart) {
  AddBadOpen([] { throw std::runtime_error("cannot open device /dev/null0"); });
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source}
  bad: {type: test.bad_open}
edges: [src.out -> bad.in]
)");
  const RunReport r = Run(g);
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_THAT(r.errors[0].ToString(),
              HasSubstr("node 'bad' (test.bad_open) failed in open: cannot open device"));
  EXPECT_EQ(Stats(r, "src").emitted, 0u);
}

// A failed start closes nothing: no sink flushes (e.g. an empty file over a good one)
// and no close-time emission reaches a node that never opened.
TEST_F(RuntimeTest, FailedStartClosesNothing) {
  AddBadOpen([] { throw 42; });  // not even a std::exception
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source}
  closer: {type: test.pass, params: {emit_on_close: true}}
  sink: {type: test.sink}
  bad: {type: test.bad_open}
edges: [src.out -> closer.in, closer.out -> sink.in, closer.out -> bad.in]
)");
  const RunReport r = Run(g);
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_THAT(r.errors[0].what, HasSubstr("unknown exception"));
  EXPECT_TRUE(recorder_->closed.empty());
  EXPECT_TRUE(recorder_->entries.empty());
}

// ---- back-pressure through parallel nodes and joins ------------------------------

// One slow call in a parallel node: the messages behind it wait in the reorder buffer,
// and they keep their places in the input edge, so the source is held back instead of
// filling the sink's queue.
TEST_F(RuntimeTest, BackPressureHoldsBehindASlowParallelCall) {
  const GraphSpec g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 300}}
  work: {type: test.pass, concurrency: parallel, params: {slow_seq: 5, slow_us: 200000}}
  sink: {type: test.sink}
edges:
  - {from: src.out, to: work.in, queue: 2}
  - {from: work.out, to: sink.in, queue: 2}
)");
  RunOptions options;
  options.threads = 2;
  const RunReport r = Run(g, options);
  ASSERT_EQ(recorder_->Of("sink").size(), 300u);
  EXPECT_LE(Stats(r, "sink").queue_depth_max, 4u);
  EXPECT_LE(Stats(r, "work").queue_depth_max, 4u);
}

// The primary stream goes through a slow stage, the 100 Hz secondary comes straight
// from a cheap source: the join holds the secondary back instead of overflowing its
// history, and every primary finds its partner, on every run.
TEST_F(RuntimeTest, NearestJoinBehindASlowStageLosesNothing) {
  const GraphSpec g = Graph(R"(
nodes:
  cloud: {type: test.source, params: {count: 50, rate_hz: 10}}
  slow: {type: test.pass, params: {delay_us: 2000}}
  imu: {type: test.imu_source, params: {count: 500, rate_hz: 100, offset_s: 0.003}}
  join:
    type: test.join_sink
    join: {policy: nearest, tolerance: 0.004, history: 8}
edges: [cloud.out -> slow.in, slow.out -> join.cloud, imu.out -> join.imu]
)");
  const RunReport r = Run(g);
  const auto seen = recorder_->Of("join");
  ASSERT_EQ(seen.size(), 50u);
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i].joined_seq, 10 * i);
  EXPECT_EQ(Stats(r, "join").join_discarded, 0u);
}

TEST_F(RuntimeTest, ExactJoinOfTwoFastStreamsLosesNothing) {
  const GraphSpec g = Graph(R"(
nodes:
  cloud: {type: test.source, params: {count: 5000}}
  imu: {type: test.imu_source, params: {count: 5000}}
  join: {type: test.join_sink, join: {policy: exact, history: 16}}
edges: [cloud.out -> join.cloud, imu.out -> join.imu]
)");
  const RunReport r = Run(g);
  const auto seen = recorder_->Of("join");
  ASSERT_EQ(seen.size(), 5000u);
  for (size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i].joined_seq, i);
  EXPECT_EQ(Stats(r, "join").join_discarded, 0u);
}

// The primary stream ends long before the secondary: the join would hold the secondary
// source back forever; the runtime sees that every source waits and nothing runs,
// lets the join's held messages go, and the run ends.
TEST_F(RuntimeTest, JoinOutlivedByItsSecondaryStreamStillEnds) {
  const GraphSpec g = Graph(R"(
nodes:
  cloud: {type: test.source, params: {count: 5}}
  imu: {type: test.imu_source, params: {count: 2000}}
  join: {type: test.join_sink, join: exact}
edges: [cloud.out -> join.cloud, imu.out -> join.imu]
)");
  const RunReport r = Run(g);
  EXPECT_EQ(recorder_->Of("join").size(), 5u);
  EXPECT_TRUE(Stats(r, "join").join_released_on_stall);
  EXPECT_THAT(r.stats.ToTable(), HasSubstr("stopped holding its inputs back"));
}

// Two joins share a secondary stream; one primary stream ends early. Only that join
// stops holding; the other keeps its back-pressure and loses nothing, and the run ends.
TEST_F(RuntimeTest, AJoinWhosePrimaryEndedDoesNotHurtItsNeighbour) {
  const GraphSpec g = Graph(R"(
nodes:
  c1: {type: test.source, params: {count: 100, rate_hz: 10}}
  c2: {type: test.source, params: {count: 5, rate_hz: 10}}
  imu: {type: test.imu_source, params: {count: 1000, rate_hz: 100}}
  j1: {type: test.join_sink, join: {policy: nearest, tolerance: 0.004, history: 8}}
  j2: {type: test.join_sink, join: {policy: nearest, tolerance: 0.004, history: 8}}
edges: [c1.out -> j1.cloud, c2.out -> j2.cloud, imu.out -> j1.imu, imu.out -> j2.imu]
)");
  const RunReport r = Run(g);
  EXPECT_EQ(recorder_->Of("j1").size(), 100u);
  EXPECT_EQ(recorder_->Of("j2").size(), 5u);
  EXPECT_EQ(Stats(r, "j1").join_discarded, 0u);
  EXPECT_TRUE(Stats(r, "j2").join_released_on_stall);
}

// A source that never ends and never waits (a live sensor, say) elsewhere in the graph
// does not keep a join whose primary stream ended from letting go.
TEST_F(RuntimeTest, EndedPrimaryIsDetectedBesideANeverEndingSource) {
  const GraphSpec g = Graph(R"(
nodes:
  cloud: {type: test.source, params: {count: 5}}
  imu: {type: test.imu_source, params: {count: 2000}}
  join: {type: test.join_sink, join: exact}
  forever: {type: test.blocking_source}
  other: {type: test.sink}
edges: [cloud.out -> join.cloud, imu.out -> join.imu, forever.out -> other.in]
)");
  Runtime runtime(g, {});
  std::thread stopper([&] {
    // The imu stream ends by itself once the join lets go; only `forever` needs a stop.
    for (int i = 0; i < 500 && recorder_->Of("join").size() < 5; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    runtime.RequestStop();
  });
  const RunReport r = runtime.Run();
  stopper.join();
  EXPECT_EQ(recorder_->Of("join").size(), 5u);
  EXPECT_EQ(Stats(r, "imu").emitted, 2000u);  // the secondary ran to its end before the stop
}

// What a node emits when it closes reaches a join downstream before the join flushes.
TEST_F(RuntimeTest, CloseEmissionsReachAJoin) {
  const GraphSpec g = Graph(R"(
nodes:
  cloud: {type: test.source, params: {count: 5, rate_hz: 10}}
  closer: {type: test.pass, params: {emit_on_close: true}}
  imu: {type: test.imu_source, params: {count: 100, rate_hz: 100}}
  join: {type: test.join_sink, join: {policy: nearest, tolerance: 0.01}}
edges: [cloud.out -> closer.in, closer.out -> join.cloud, imu.out -> join.imu]
)");
  Run(g);
  const auto seen = recorder_->Of("join");
  ASSERT_EQ(seen.size(), 6u);
  EXPECT_EQ(seen.back().seq, 5u);
  EXPECT_EQ(seen.back().joined_seq, 50u);
}

}  // namespace
}  // namespace navgraph::engine
