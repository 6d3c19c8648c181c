// Record and replay through the engine: what a replay feeds a graph is what the
// recorded run saw, logs are byte-identical across runs and thread counts, and a log
// that is cut off or does not fit the graph is reported, not crashed on.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>

#include "navgraph/engine/graph_spec.hpp"
#include "navgraph/engine/runtime.hpp"
#include "navgraph/log/mcap.hpp"
#include "navgraph/log/player.hpp"
#include "navgraph/log/recorder.hpp"
#include "support/test_nodes.hpp"

namespace navgraph {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Clouds through a parallel pass node with seq-dependent jitter (so that finishing
// order differs from sending order), joined with IMU samples at the sink.
constexpr const char* kGraph = R"(
nodes:
  src: {type: test.source, params: {count: 60, points: 16, rate_hz: 10}}
  imu: {type: test.imu_source, params: {count: 240, rate_hz: 40}}
  pass: {type: test.pass, concurrency: parallel, params: {jitter_us: 300}}
  sink: {type: test.join_sink, join: {policy: nearest, tolerance: 0.02}}
edges:
  - src.out -> pass.in
  - pass.out -> sink.cloud
  - imu.out -> sink.imu
)";

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class RecordReplayTest : public ::testing::Test {
 protected:
  RecordReplayTest() {
    testing::RegisterTestNodes(registry_, seen_);
    fs::create_directories(dir_);
  }

  engine::GraphSpec Graph(const std::string& yaml = kGraph) {
    auto r = engine::LoadGraphString(yaml, "g.yaml", registry_);
    EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0].ToString());
    return r.graph;
  }

  static std::vector<log::RecordedPort> Ports(
      const engine::GraphSpec& g, std::vector<std::pair<std::string, std::string>> names) {
    std::vector<log::RecordedPort> ports;
    for (auto& [node, port] : names) {
      const auto* n = g.FindNode(node);
      ports.push_back({node, port, n->type->outputs[n->type->OutputIndex(port)].type});
    }
    return ports;
  }

  // Runs the graph, recording `ports` to `file` (if given), replaying `replay` (if
  // given). Returns the run's report; the sink's entries are in seen_.
  engine::RunReport RunGraph(const engine::GraphSpec& g, const fs::path& file,
                             std::vector<std::pair<std::string, std::string>> ports, int threads,
                             const fs::path& replay = {}, log::ReplayOptions replay_options = {}) {
    engine::RunOptions options;
    options.threads = threads;
    std::unique_ptr<log::Recorder> recorder;
    if (!file.empty()) {
      log::RecorderOptions ro;
      ro.writer.chunk_size = 8 * 1024;  // many chunks
      recorder = std::make_unique<log::Recorder>(file, Ports(g, ports), ro);
      options.taps = recorder->Taps();
    }
    if (!replay.empty()) {
      auto plan = log::PlanReplay(replay, g, replay_options);
      EXPECT_TRUE(plan.errors.empty()) << plan.errors[0];
      options.replace_sources = std::move(plan.sources);
    }
    {
      std::lock_guard lock(seen_->mu);
      seen_->entries.clear();
    }
    engine::Runtime runtime(g, options);
    auto report = runtime.Run();
    if (recorder) {
      recorder->Close();
      EXPECT_EQ(recorder->stats().forced, 0u);
    }
    return report;
  }

  // Replays `log` with `options` (a loop) until the sink has seen `count` messages, then
  // stops the run as Ctrl-C would; returns what the sink saw.
  std::vector<testing::Recorder::Entry> ReplayUntil(const engine::GraphSpec& g, const fs::path& log,
                                                    const log::ReplayOptions& options,
                                                    size_t count) {
    auto plan = log::PlanReplay(log, g, options);
    EXPECT_TRUE(plan.errors.empty()) << plan.errors[0];
    engine::RunOptions run;
    run.replace_sources = std::move(plan.sources);
    {
      std::lock_guard lock(seen_->mu);
      seen_->entries.clear();
    }
    engine::Runtime runtime(g, run);
    std::jthread stopper([&] {
      while (seen_->Of("sink").size() < count)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
      runtime.RequestStop();
    });
    runtime.Run();
    return seen_->Of("sink");
  }

  engine::Registry registry_;
  std::shared_ptr<testing::Recorder> seen_ = std::make_shared<testing::Recorder>();
  fs::path dir_ = fs::path(::testing::TempDir()) / "navgraph_record_replay_test";
};

TEST_F(RecordReplayTest, ReplayFeedsTheGraphWhatTheRecordedRunSaw) {
  const auto g = Graph();
  const fs::path log = dir_ / "sensors.mcap";
  ASSERT_TRUE(RunGraph(g, log, {{"src", "out"}, {"imu", "out"}}, 2).ok);
  const auto live = seen_->Of("sink");
  ASSERT_EQ(live.size(), 60u);

  log::McapReader reader(log);
  EXPECT_TRUE(reader.complete());
  EXPECT_EQ(reader.statistics().message_count, 300u);
  ASSERT_EQ(reader.channels().size(), 2u);
  EXPECT_EQ(reader.channels().begin()->second.topic, "/src/out");
  EXPECT_EQ(reader.channels().begin()->second.metadata.at("navgraph.type"), "PointCloud");

  ASSERT_TRUE(RunGraph(g, {}, {}, 2, log).ok);
  const auto replayed = seen_->Of("sink");
  ASSERT_EQ(replayed.size(), live.size());
  for (size_t i = 0; i < live.size(); ++i) {
    EXPECT_EQ(replayed[i].seq, live[i].seq) << i;
    EXPECT_EQ(replayed[i].stamp_ns, live[i].stamp_ns) << i;
    EXPECT_EQ(replayed[i].joined_stamp_ns, live[i].joined_stamp_ns) << i;
    EXPECT_EQ(replayed[i].joined_seq, live[i].joined_seq) << i;
  }
}

TEST_F(RecordReplayTest, LogsAreByteIdenticalAcrossRunsAndThreadCounts) {
  const auto g = Graph();
  // The parallel node's outputs and both sources: three channels merged by time.
  const std::vector<std::pair<std::string, std::string>> ports = {
      {"pass", "out"}, {"src", "out"}, {"imu", "out"}};
  std::string first;
  for (int threads : {1, 2, 2, 1}) {
    const fs::path file = dir_ / ("det_" + std::to_string(threads) + ".mcap");
    ASSERT_TRUE(RunGraph(g, file, ports, threads).ok);
    const std::string bytes = ReadAll(file);
    ASSERT_GT(bytes.size(), 10'000u);
    if (first.empty()) first = bytes;
    EXPECT_TRUE(bytes == first) << "threads " << threads << ": the log differs";
  }
  // Replaying the log and recording the same ports again gives the same file.
  const fs::path sensors = dir_ / "det_sensors.mcap";
  ASSERT_TRUE(RunGraph(g, sensors, ports, 2).ok);
  for (int threads : {1, 2}) {
    const fs::path again = dir_ / ("det_again_" + std::to_string(threads) + ".mcap");
    ASSERT_TRUE(RunGraph(g, again, ports, threads, sensors).ok);
    EXPECT_TRUE(ReadAll(again) == ReadAll(sensors)) << "threads " << threads;
  }
}

TEST_F(RecordReplayTest, StartAndDurationSelectAWindowOfLogTime) {
  const auto g = Graph();
  const fs::path log = dir_ / "window.mcap";
  ASSERT_TRUE(RunGraph(g, log, {{"src", "out"}, {"imu", "out"}}, 2).ok);
  log::ReplayOptions window;
  window.start_s = 1.0;     // clouds at 10 Hz from t0: skip the first 10
  window.duration_s = 2.0;  // and keep the next 20
  ASSERT_TRUE(RunGraph(g, {}, {}, 2, log, window).ok);
  const auto seen = seen_->Of("sink");
  ASSERT_EQ(seen.size(), 20u);
  EXPECT_EQ(seen.front().seq, 10u);
  EXPECT_EQ(seen.back().seq, 29u);
}

TEST_F(RecordReplayTest, LoopKeepsStampsIncreasing) {
  const auto g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 5, points: 1, rate_hz: 10}}
  sink: {type: test.sink}
edges:
  - src.out -> sink.in
)");
  const fs::path log = dir_ / "loop.mcap";
  ASSERT_TRUE(RunGraph(g, log, {{"src", "out"}}, 1).ok);
  log::ReplayOptions loop;
  loop.loop = true;
  const auto seen = ReplayUntil(g, log, loop, 23);
  ASSERT_GE(seen.size(), 23u);
  for (size_t i = 0; i < seen.size(); ++i) {
    // One pass spans the 5 stamps plus one period: the passes continue the 10 Hz
    // stream, and sequence numbers run on.
    EXPECT_EQ(seen[i].stamp_ns - seen[0].stamp_ns, static_cast<int64_t>(i) * 100'000'000) << i;
    EXPECT_EQ(seen[i].seq, i) << i;
  }
}

TEST_F(RecordReplayTest, LoopOverADurationRepeatsThatWindowExactly) {
  const auto g = Graph(R"(
nodes:
  src: {type: test.source, params: {count: 10, points: 1, rate_hz: 10}}
  sink: {type: test.sink}
edges:
  - src.out -> sink.in
)");
  const fs::path log = dir_ / "loop_window.mcap";
  ASSERT_TRUE(RunGraph(g, log, {{"src", "out"}}, 1).ok);
  log::ReplayOptions loop;
  loop.loop = true;
  loop.start_s = 0.2;
  loop.duration_s = 0.3;  // stamps 0.2, 0.3, 0.4; the next pass 0.3 s later
  const auto seen = ReplayUntil(g, log, loop, 9);
  ASSERT_GE(seen.size(), 9u);
  for (size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(seen[i].stamp_ns, 200'000'000 + static_cast<int64_t>(i) * 100'000'000) << i;
    EXPECT_EQ(seen[i].seq, 2 + i) << i;
  }
}

TEST_F(RecordReplayTest, AnEmptyWindowIsAnError) {
  const auto g = Graph();
  const fs::path log = dir_ / "empty_window.mcap";
  ASSERT_TRUE(RunGraph(g, log, {{"src", "out"}, {"imu", "out"}}, 2).ok);
  log::ReplayOptions late;
  late.start_s = 1e11;  // far beyond the log, and beyond what fits in ns arithmetic
  const auto plan = log::PlanReplay(log, g, late);
  ASSERT_EQ(plan.errors.size(), 1u);
  EXPECT_THAT(plan.errors[0], HasSubstr("the replay window holds no message"));
}

TEST_F(RecordReplayTest, ALogThatDoesNotFitTheGraphIsReported) {
  const auto g = Graph();
  const fs::path log = dir_ / "misfit.mcap";
  ASSERT_TRUE(RunGraph(g, log, {{"src", "out"}, {"imu", "out"}}, 2).ok);
  // The same node names, other types: src is now an IMU source, imu a cloud source.
  const auto swapped = Graph(R"(
nodes:
  src: {type: test.imu_source}
  imu: {type: test.source}
  other: {type: test.source}
  a: {type: test.imu_sink}
  b: {type: test.sink}
  c: {type: test.sink}
edges:
  - src.out -> a.in
  - imu.out -> b.in
  - other.out -> c.in
)");
  const auto plan = log::PlanReplay(log, swapped, {});
  ASSERT_EQ(plan.errors.size(), 2u);
  EXPECT_THAT(plan.errors[0],
              HasSubstr("log channel /src/out holds PointCloud but src.out sends Imu"));
  EXPECT_THAT(plan.errors[1],
              HasSubstr("log channel /imu/out holds Imu but imu.out sends PointCloud"));
  EXPECT_THAT(plan.kept, ::testing::ElementsAre("other"));
  EXPECT_THROW(log::PlanReplay(dir_ / "missing.mcap", g, {}), log::McapError);
}

TEST_F(RecordReplayTest, ACutOffLogReplaysItsCompleteChunks) {
  const auto g = Graph();
  const fs::path log = dir_ / "full.mcap";
  ASSERT_TRUE(RunGraph(g, log, {{"src", "out"}, {"imu", "out"}}, 2).ok);
  const std::string bytes = ReadAll(log);
  const fs::path cut = dir_ / "cut.mcap";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  log::McapReader reader(cut);
  EXPECT_FALSE(reader.complete());
  ASSERT_FALSE(reader.issues().empty());
  ASSERT_TRUE(RunGraph(g, {}, {}, 2, cut).ok);
  const auto seen = seen_->Of("sink");
  EXPECT_GT(seen.size(), 5u);
  EXPECT_LT(seen.size(), 60u);
  for (size_t i = 0; i < seen.size(); ++i) EXPECT_EQ(seen[i].seq, i);  // a prefix, in order
}

}  // namespace
}  // namespace navgraph
