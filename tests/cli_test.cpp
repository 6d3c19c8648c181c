// The navgraph binary as a user runs it: exit codes, validation output, and a SIGINT
// in the middle of a run that leaves every written file complete.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "io/cloud_io.hpp"
#include "support/process.hpp"

namespace navgraph {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using Result = testing_support::RunResult;
using testing_support::Slurp;

// Runs the binary with arguments (no shell), capturing stdout and stderr.
Result Navgraph(const std::vector<std::string>& args) {
  return testing_support::Run(NAVGRAPH_BINARY, args,
                              fs::path(::testing::TempDir()) / "navgraph_cli_test");
}

const std::string kGraph = std::string(NAVGRAPH_SOURCE_DIR) + "/graphs/ground_removal.yaml";
const fs::path kKitti = fs::path(NAVGRAPH_DATA_DIR) / "scans/kitti00";

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Cli, ValidateShippedGraph) {
  const Result r = Navgraph({"validate", kGraph});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr(": ok"));
}

TEST(Cli, ValidateBadGraphExitsWith3AndNamesFileAndLine) {
  const fs::path dir = TempDir("navgraph_cli_bad");
  std::ofstream(dir / "bad.yaml")
      << "nodes:\n  src:\n    type: io.cloud_sorce\n  gr:\n    type: perception.ground_removal\n"
         "    params: {cell_size: -1, colour: red}\n";
  const Result r = Navgraph({"validate", (dir / "bad.yaml").string()});
  EXPECT_EQ(r.code, 3);
  EXPECT_THAT(r.err, HasSubstr("bad.yaml:3:11: error: nodes.src.type: unknown node type "
                               "'io.cloud_sorce' (did you mean 'io.cloud_source'"));
  EXPECT_THAT(
      r.err,
      HasSubstr("bad.yaml:6:25: error: nodes.gr.params.cell_size: value -1 is out of range"));
  EXPECT_THAT(r.err, HasSubstr("nodes.gr.params.colour: unknown parameter 'colour'"));
}

TEST(Cli, UsageErrorExitsWith2) {
  EXPECT_EQ(Navgraph({"run"}).code, 2);
  EXPECT_EQ(Navgraph({"frobnicate"}).code, 2);
  EXPECT_EQ(Navgraph({"run", kGraph, "--set", "novalue"}).code, 2);
}

TEST(Cli, NodesDescribesAType) {
  const Result r = Navgraph({"nodes", "perception.ground_removal"});
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("cell_size (double, m) = 0.5"));
  EXPECT_THAT(r.out, HasSubstr("obstacles <PointCloud>"));
  EXPECT_EQ(Navgraph({"nodes"}).code, 0);
  EXPECT_EQ(Navgraph({"nodes", "perception.groundremoval"}).code, 2);
}

TEST(Cli, GraphDrawsDotAndMermaid) {
  Result r = Navgraph({"graph", kGraph});
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("digraph navgraph"));
  EXPECT_THAT(r.out,
              HasSubstr("\"scans\" -> \"ground_removal\" [label=\"cloud → cloud <PointCloud>\"]"));
  r = Navgraph({"graph", kGraph, "--format", "mermaid"});
  EXPECT_THAT(r.out, HasSubstr("flowchart LR"));
}

TEST(Cli, RunWritesPcdFilesAndProfile) {
  if (!fs::exists(kKitti)) GTEST_SKIP() << "no " << kKitti;
  const fs::path out = TempDir("navgraph_cli_run");
  const Result r = Navgraph({"run", kGraph, "--out", out.string(), "--profile", "--threads", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("ground_removal"));  // the summary table
  int frames = 0;
  for (const auto& f : fs::directory_iterator(out / "obstacles")) {
    ++frames;
    EXPECT_GT(io::ReadPcd(f.path()).size(), 10000u) << f.path();
  }
  EXPECT_EQ(frames, 6);
  EXPECT_GT(io::ReadPcd(out / "ground.pcd").size(), 100000u);
  const auto stats = nlohmann::json::parse(Slurp(out / "profile/stats.json"));
  EXPECT_EQ(stats["source_messages"], 6);
  const auto trace = nlohmann::json::parse(Slurp(out / "profile/trace.json"));
  EXPECT_GT(trace["traceEvents"].size(), 20u);
}

// Replaying the same scans gives byte-identical files whatever the thread count: the
// parallel ground removal hands its outputs on in sequence order.
TEST(Cli, OutputsAreIdenticalAcrossThreadCounts) {
  if (!fs::exists(kKitti)) GTEST_SKIP() << "no " << kKitti;
  const fs::path one = TempDir("navgraph_cli_t1"), two = TempDir("navgraph_cli_t2");
  ASSERT_EQ(Navgraph({"run", kGraph, "--out", one.string(), "--threads", "1", "-q"}).code, 0);
  ASSERT_EQ(Navgraph({"run", kGraph, "--out", two.string(), "--threads", "2", "-q"}).code, 0);
  int compared = 0;
  for (const auto& f : fs::recursive_directory_iterator(one)) {
    if (!f.is_regular_file()) continue;
    const fs::path rel = fs::relative(f.path(), one);
    ASSERT_TRUE(fs::exists(two / rel)) << rel;
    EXPECT_EQ(Slurp(f.path()), Slurp(two / rel)) << rel << " differs between 1 and 2 threads";
    ++compared;
  }
  EXPECT_EQ(compared, 7);  // six obstacle frames and the accumulated ground
}

// Every file under `a` exists under `b` with the same bytes; returns how many.
int CompareTrees(const fs::path& a, const fs::path& b) {
  int compared = 0;
  for (const auto& f : fs::recursive_directory_iterator(a)) {
    if (!f.is_regular_file()) continue;
    const fs::path rel = fs::relative(f.path(), a);
    EXPECT_TRUE(fs::exists(b / rel)) << rel;
    EXPECT_TRUE(Slurp(f.path()) == Slurp(b / rel)) << rel << " differs";
    ++compared;
  }
  return compared;
}

// The sensor stream recorded by a run, replayed as fast as possible, gives the very
// same outputs with one thread or two; and a log recorded during a replay is the same
// file every time.
TEST(Cli, RecordInfoReplayIsDeterministic) {
  const fs::path dir = TempDir("navgraph_cli_replay");
  const std::string log = (dir / "scans.mcap").string();
  ASSERT_EQ(Navgraph({"run", kGraph, "--out", (dir / "live").string(), "--record", log, "-q"}).code,
            0);
  const Result info = Navgraph({"info", log});
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_THAT(info.out, HasSubstr("/scans/cloud"));
  EXPECT_THAT(info.out, HasSubstr("6 msgs"));
  EXPECT_THAT(info.out, HasSubstr("foxglove.PointCloud [json]"));
  EXPECT_THAT(info.out, HasSubstr("duration: 0.500 s"));
  EXPECT_THAT(info.out, HasSubstr("complete: yes"));
  std::string first_log;
  for (const char* threads : {"1", "2"}) {
    const fs::path out = dir / (std::string("replay") + threads);
    const std::string again = (dir / (std::string("obstacles") + threads + ".mcap")).string();
    const Result r = Navgraph({"run", kGraph, "--replay", log, "--fast", "--threads", threads,
                               "--out", out.string(), "--record", again, "--record-port",
                               "ground_removal.obstacles", "--compression", "lz4", "-q"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(CompareTrees(dir / "live", out), 7) << "threads " << threads;
    if (first_log.empty()) first_log = Slurp(again);
    EXPECT_TRUE(Slurp(again) == first_log) << "the log of replay " << threads << " differs";
  }
  EXPECT_GT(first_log.size(), 100'000u);
}

// The HDL-32E capture decoded and recorded, then its packets replayed into the *live*
// graph (the UDP driver becomes a player): the same clouds as decoding the capture
// directly, with one thread or two.
TEST(Cli, HdlPacketsReplayedIntoTheLiveGraphGiveTheSameClouds) {
  const fs::path dir = TempDir("navgraph_cli_hdl");
  const std::string graphs = std::string(NAVGRAPH_SOURCE_DIR) + "/graphs/";
  Result r =
      Navgraph({"run", graphs + "hdl32e_record.yaml", "--out", (dir / "rec").string(), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string log = (dir / "rec/hdl32e.mcap").string();
  r = Navgraph({"info", log});
  EXPECT_THAT(r.out, HasSubstr("/lidar/packets      500 msgs ( 1808.51 Hz)"));
  EXPECT_THAT(r.out, HasSubstr("/decoder/cloud        2 msgs"));
  r = Navgraph(
      {"run", graphs + "ground_removal_hdl32e.yaml", "--out", (dir / "pcap").string(), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* threads : {"1", "2"}) {
    const fs::path out = dir / (std::string("live") + threads);
    r = Navgraph({"run", graphs + "hdl32e_live.yaml", "--replay", log, "--fast", "--threads",
                  threads, "--out", out.string(), "-q"});
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(CompareTrees(out / "obstacles", dir / "pcap/obstacles"), 2) << "threads " << threads;
  }
}

TEST(Cli, RecordCapturesTheSourcesAlone) {
  const fs::path dir = TempDir("navgraph_cli_record");
  const std::string log = (dir / "sensors.mcap").string();
  const Result r =
      Navgraph({"record", kGraph, "-o", log, "--set", "out=" + (dir / "out").string(), "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "ground.pcd"));  // nothing downstream ran
  const Result info = Navgraph({"info", log});
  EXPECT_THAT(info.out, HasSubstr("channels: 1"));
  EXPECT_THAT(info.out, HasSubstr("/scans/cloud"));
}

TEST(Cli, ReplayAndInfoReportBadLogs) {
  const fs::path dir = TempDir("navgraph_cli_badlog");
  Result r = Navgraph({"run", kGraph, "--replay", (dir / "missing.mcap").string(), "-q"});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("missing.mcap"));
  // A log of a port that is no source's: nothing to replay.
  const std::string obstacles = (dir / "obstacles.mcap").string();
  ASSERT_EQ(Navgraph({"run", kGraph, "--out", (dir / "o").string(), "--record", obstacles,
                      "--record-port", "ground_removal.obstacles", "-q"})
                .code,
            0);
  r = Navgraph({"run", kGraph, "--replay", obstacles, "-q"});
  EXPECT_EQ(r.code, 3);
  EXPECT_THAT(r.err, HasSubstr("no channel of the log belongs to a source node"));
  r = Navgraph({"run", kGraph, "--record", obstacles, "--record-port", "ground_removal.obstcles"});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("node 'ground_removal' has no output port 'obstcles'"));
  // Cut off in the middle: info says so and where.
  const std::string bytes = Slurp(obstacles);
  const std::string cut = (dir / "cut.mcap").string();
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 2 / 3);
  r = Navgraph({"info", cut});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("complete: no"));
  EXPECT_THAT(r.out, HasSubstr("at byte"));
  std::ofstream(dir / "not.mcap") << "hello";
  r = Navgraph({"info", (dir / "not.mcap").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.err, HasSubstr("not.mcap"));
}

TEST(Cli, BadTimesFileFailsTheRunNamingFileAndLine) {
  if (!fs::exists(kKitti)) GTEST_SKIP() << "no " << kKitti;
  const fs::path dir = TempDir("navgraph_cli_times");
  std::ofstream(dir / "times.txt") << "0.0\n0.1abc\n";
  const Result r = Navgraph({"run", kGraph, "--out", (dir / "out").string(), "-q", "--set",
                             "times=" + (dir / "times.txt").string()});
  // The shipped graph has no ${times}: the --set itself is the error (exit 3) ...
  EXPECT_EQ(r.code, 3);
  std::ofstream(dir / "g.yaml") << "nodes:\n  s: {type: io.cloud_source, params: {path: \""
                                << kKitti.string() << "\", times: \""
                                << (dir / "times.txt").string() << "\"}}\n"
                                << "  k: {type: io.cloud_sink, params: {path: \""
                                << (dir / "o").string() << "\"}}\n"
                                << "edges: [s.cloud -> k.cloud]\n";
  const Result run = Navgraph({"run", (dir / "g.yaml").string(), "-q"});
  EXPECT_EQ(run.code, 1);  // ... and a bad line in the file fails the run at open
  EXPECT_THAT(run.err, HasSubstr("times.txt:2: not a time in seconds: '0.1abc'"));
}

// A scan that cannot be read, under on_error: skip, is skipped: the other scans still
// arrive and the run succeeds, with the failure reported.
TEST(Cli, UnreadableScanIsSkippedUnderSkip) {
  if (!fs::exists(kKitti)) GTEST_SKIP() << "no " << kKitti;
  const fs::path dir = TempDir("navgraph_cli_skip");
  fs::create_directories(dir / "scans");
  for (const char* f : {"000000.bin", "000002.bin"}) fs::copy_file(kKitti / f, dir / "scans" / f);
  std::ofstream(dir / "scans/000001.bin") << "truncated";  // 9 bytes: not a multiple of 16
  std::ofstream(dir / "g.yaml")
      << "nodes:\n  s: {type: io.cloud_source, on_error: skip, params: {path: \""
      << (dir / "scans").string() << "\"}}\n"
      << "  k: {type: io.cloud_sink, params: {path: \"" << (dir / "o").string() << "\"}}\n"
      << "edges: [s.cloud -> k.cloud]\n";
  const Result r = Navgraph({"run", (dir / "g.yaml").string(), "-q"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.err, HasSubstr("000001.bin"));
  EXPECT_TRUE(fs::exists(dir / "o/000000.pcd"));
  EXPECT_TRUE(fs::exists(dir / "o/000002.pcd"));
  EXPECT_FALSE(fs::exists(dir / "o/000001.pcd"));
}

// Ctrl-C in the middle of a paced replay: exit 130, and the accumulated cloud (written
// at close) and every per-frame file on disk load as PCD.
TEST(Cli, SigintFlushesSinks) {
  if (!fs::exists(kKitti)) GTEST_SKIP() << "no " << kKitti;
  const fs::path dir = TempDir("navgraph_cli_sigint");
  std::ofstream(dir / "paced.yaml")
      << "nodes:\n"
         "  scans: {type: io.cloud_source, params: {path: "
      << kKitti.string()
      << ", rate_hz: 2, pace: 1}}\n"
         "  every: {type: io.cloud_sink, params: {path: \"${out}/frames\"}}\n"
         "  all: {type: io.cloud_sink, params: {path: \"${out}/all.pcd\", mode: accumulate}}\n"
         "edges: [scans.cloud -> every.cloud, scans.cloud -> all.cloud]\n";
  const fs::path out = dir / "out";
  const pid_t pid = fork();
  if (pid == 0) {
    freopen((dir / "stderr").c_str(), "w", stderr);
    execl(NAVGRAPH_BINARY, NAVGRAPH_BINARY, "run", (dir / "paced.yaml").c_str(), "--out",
          out.c_str(), "-q", static_cast<char*>(nullptr));
    _exit(127);
  }
  // Six scans at 2 Hz take 2.5 s; interrupt after the first ones are out.
  std::this_thread::sleep_for(std::chrono::milliseconds(1300));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << Slurp(dir / "stderr");
  EXPECT_EQ(WEXITSTATUS(status), 130) << Slurp(dir / "stderr");
  size_t frames = 0, points = 0;
  for (const auto& f : fs::directory_iterator(out / "frames")) {
    ASSERT_EQ(f.path().extension(), ".pcd") << "a temporary file was left behind: " << f.path();
    points += io::ReadPcd(f.path()).size();
    ++frames;
  }
  EXPECT_GE(frames, 1u);
  EXPECT_LT(frames, 6u);  // it really was interrupted
  ASSERT_TRUE(fs::exists(out / "all.pcd")) << Slurp(dir / "stderr");
  EXPECT_EQ(io::ReadPcd(out / "all.pcd").size(), points);  // the same frames, all of them
}

}  // namespace
}  // namespace navgraph
