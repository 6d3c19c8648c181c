// A log written by a navgraph run, read back by the independent TypeScript reader
// @mcap/core (tests/log/js): every channel, schema and message, CRCs validated by both
// its indexed and its streaming reader, and every foxglove.* message shaped as
// Foxglove's well-known schema says. Needs node and the packages that scripts/setup.sh
// installs; without them the test fails, saying so.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "navgraph/log/mcap.hpp"

namespace navgraph {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kJs = fs::path(NAVGRAPH_SOURCE_DIR) / "tests/log/js";

// Runs a command, returning its exit code and stdout.
std::pair<int, std::string> Shell(const std::string& command) {
  std::string out;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return {-1, ""};
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// Runs `node ARGUMENTS` (stdout only), killed and run again when it takes over 60 s, three
// runs at most: Node 18 (Debian 12) now and then deadlocks while it loads the reference
// reader's WASM decompressors (tests/log/mcap_js_check.cpp has the details).
std::pair<int, std::string> Node(const std::string& arguments) {
  std::pair<int, std::string> result;
  for (int attempt = 0; attempt < 3; ++attempt) {
    result = Shell("timeout -k 5 60 node " + arguments);
    if (result.first != 124 && result.first != 137) return result;  // 124, 137: timed out
  }
  return result;
}

void RequireNode() {
  ASSERT_TRUE(fs::exists(kJs / "node_modules/@mcap/core"))
      << "the npm packages of " << kJs << " are missing: run scripts/setup.sh";
  ASSERT_EQ(Shell("node --version > /dev/null 2>&1").first, 0) << "node is not installed";
}

struct Run {
  std::string graph;
  std::vector<std::string> args;
};

void CheckLogOfARun(const Run& run, const fs::path& dir, size_t expect_channels) {
  RequireNode();
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path log = dir / "run.mcap";
  std::string cmd = std::string(NAVGRAPH_BINARY) + " run " + run.graph + " -q --out " +
                    (dir / "out").string() + " --record " + log.string();
  for (const auto& a : run.args) cmd += " " + a;
  ASSERT_EQ(Shell(cmd + " 2>&1").first, 0) << cmd;

  log::McapReader ours(log);
  ASSERT_TRUE(ours.complete());
  ASSERT_EQ(ours.channels().size(), expect_channels);

  const auto [code, text] = Node((kJs / "check_mcap.mjs").string() + " " + log.string());
  ASSERT_EQ(code, 0) << text;
  const json theirs = json::parse(text);
  for (const char* reader : {"indexed", "stream"}) {
    const json& r = theirs.at(reader);
    EXPECT_EQ(r.at("message_count").get<uint64_t>(), ours.statistics().message_count) << reader;
    ASSERT_EQ(r.at("channels").size(), ours.channels().size()) << reader;
    for (const auto& [id, channel] : ours.channels()) {
      const json& m = r.at("messages").at(channel.topic);
      EXPECT_EQ(m.at("count").get<uint64_t>(), ours.statistics().channel_message_counts.at(id))
          << reader << " " << channel.topic;
    }
    size_t schemas = 0;
    for (const auto& s : r.at("schemas")) {
      const auto it = ours.schemas().find(s.at("id").get<uint16_t>());
      ASSERT_NE(it, ours.schemas().end());
      EXPECT_EQ(s.at("name"), it->second.name);
      EXPECT_EQ(s.at("data_length").get<size_t>(), it->second.data.size());
      ++schemas;
    }
    EXPECT_EQ(schemas, ours.schemas().size()) << reader;
  }

  const auto [fcode, ftext] =
      Node((kJs / "check_foxglove.mjs").string() + " " + log.string() + " 2>&1");
  ASSERT_EQ(fcode, 0) << ftext;
  const json fox = json::parse(ftext);
  for (const auto& [id, channel] : ours.channels()) {
    const json& t = fox.at(channel.topic);
    if (t.at("schema").get<std::string>().rfind("foxglove.", 0) == 0) {
      EXPECT_EQ(t.at("checked"), t.at("count")) << channel.topic;
    }
  }
}

TEST(RunLogJs, KittiGroundRemovalLog) {
  CheckLogOfARun({std::string(NAVGRAPH_SOURCE_DIR) + "/graphs/ground_removal.yaml",
                  {"--record-port scans.cloud", "--record-port ground_removal.obstacles",
                   "--record-port ground_removal.ground", "--compression lz4"}},
                 fs::path(::testing::TempDir()) / "navgraph_run_log_js_kitti", 3);
}

// The raw HDL-32E packets (navgraph.raw) and the decoded revolutions
// (foxglove.PointCloud) of the real capture.
TEST(RunLogJs, Hdl32eRecordLog) {
  CheckLogOfARun({std::string(NAVGRAPH_SOURCE_DIR) + "/graphs/hdl32e_record.yaml", {}},
                 fs::path(::testing::TempDir()) / "navgraph_run_log_js_hdl", 2);
}

}  // namespace
}  // namespace navgraph
