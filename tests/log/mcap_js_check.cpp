// Independent check of our MCAP files: they are written here with navgraph's writer
// (each compression, several channels, binary and JSON payloads, metadata) and read by
// the reference TypeScript reader @mcap/core (tests/log/js/check_mcap.mjs, with both its
// indexed and its streaming reader, CRCs validated). Every schema, channel, message
// count, time range and the SHA-256 of each channel's data must match what we wrote.
//
// Needs node and the packages of tests/log/js (scripts/setup.sh runs `npm ci` there);
// without them the test fails, saying so.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "mcap_test_util.hpp"
#include "navgraph/log/mcap.hpp"

namespace navgraph::log {
namespace {

using testing::AsBytes;
using testing::TempDir;

const std::filesystem::path kJsDir = std::filesystem::path(NAVGRAPH_SOURCE_DIR) / "tests/log/js";

// SHA-256 (FIPS 180-4), to compare with node's crypto without another library.
class Sha256 {
 public:
  void Update(std::span<const uint8_t> data) {
    for (uint8_t b : data) {
      block_[fill_++] = b;
      if (fill_ == 64) Compress();
    }
    bits_ += 8 * data.size();
  }
  std::string HexDigest() {
    const uint64_t bits = bits_;
    block_[fill_++] = 0x80;
    if (fill_ > 56) {
      while (fill_ < 64) block_[fill_++] = 0;
      Compress();
    }
    while (fill_ < 56) block_[fill_++] = 0;
    for (int i = 7; i >= 0; --i) block_[fill_++] = static_cast<uint8_t>(bits >> (8 * i));
    Compress();
    std::string out;
    char buf[9];
    for (uint32_t v : h_) {
      std::snprintf(buf, sizeof(buf), "%08x", v);
      out += buf;
    }
    return out;
  }

 private:
  static uint32_t Rotr(uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }
  void Compress() {
    static constexpr std::array<uint32_t, 64> k = {
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
        0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
        0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
        0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
        0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
        0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
        0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
        0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
        0xc67178f2};
    std::array<uint32_t, 64> w{};
    for (int i = 0; i < 16; ++i) {
      w[i] = uint32_t{block_[4 * i]} << 24 | uint32_t{block_[4 * i + 1]} << 16 |
             uint32_t{block_[4 * i + 2]} << 8 | block_[4 * i + 3];
    }
    for (int i = 16; i < 64; ++i) {
      const uint32_t s0 = Rotr(w[i - 15], 7) ^ Rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      const uint32_t s1 = Rotr(w[i - 2], 17) ^ Rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    auto v = h_;
    for (int i = 0; i < 64; ++i) {
      const uint32_t s1 = Rotr(v[4], 6) ^ Rotr(v[4], 11) ^ Rotr(v[4], 25);
      const uint32_t ch = (v[4] & v[5]) ^ (~v[4] & v[6]);
      const uint32_t t1 = v[7] + s1 + ch + k[i] + w[i];
      const uint32_t s0 = Rotr(v[0], 2) ^ Rotr(v[0], 13) ^ Rotr(v[0], 22);
      const uint32_t maj = (v[0] & v[1]) ^ (v[0] & v[2]) ^ (v[1] & v[2]);
      const uint32_t t2 = s0 + maj;
      v = {t1 + t2, v[0], v[1], v[2], v[3] + t1, v[4], v[5], v[6]};
    }
    for (int i = 0; i < 8; ++i) h_[i] += v[i];
    fill_ = 0;
  }
  std::array<uint32_t, 8> h_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  std::array<uint8_t, 64> block_{};
  size_t fill_ = 0;
  uint64_t bits_ = 0;
};

// What we wrote on one channel.
struct Expected {
  std::string encoding;
  std::string schema;  // "" = none
  uint64_t count = 0;
  uint64_t first = 0;
  uint64_t last = 0;
  Sha256 hash;
};

// Runs a command, returns its stdout and exit status.
std::pair<std::string, int> RunCommand(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return {"", -1};
  std::array<char, 4096> buf;
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) out.append(buf.data(), n);
  const int status = ::pclose(pipe);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

// Runs `node ARGUMENTS`, stderr with stdout. Node 18 (Debian 12) now and then deadlocks
// while it loads the reference reader's WASM decompressors: every thread waits on a futex
// and nothing is read (seen under ctest -j2; strace shows no I/O). So a run over 60 s is
// killed and run again, three runs at most; a file that hangs the reader every time still
// fails the test, with the command in the message.
std::pair<std::string, int> RunNode(const std::string& arguments) {
  std::pair<std::string, int> result;
  for (int attempt = 0; attempt < 3; ++attempt) {
    result = RunCommand("timeout -k 5 60 node " + arguments + " 2>&1");
    if (result.second != 124 && result.second != 137) return result;  // 124, 137: timed out
  }
  result.first += "\n(node timed out three times)";
  return result;
}

TEST(McapJsCheck, SampleSha256) {  // the FIPS 180-4 example, so that a mismatch below is real
  Sha256 h;
  h.Update(AsBytes("abc"));
  EXPECT_EQ(h.HexDigest(), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

class McapJsCheck : public ::testing::TestWithParam<Compression> {};

TEST_P(McapJsCheck, ReferenceReaderSeesWhatWeWrote) {
  const auto [version, node_status] = RunCommand("node --version 2>&1");
  ASSERT_EQ(node_status, 0) << "node is missing (Debian package nodejs; scripts/setup.sh)";
  ASSERT_TRUE(std::filesystem::exists(kJsDir / "node_modules/@mcap/core/package.json"))
      << "the npm packages of " << kJsDir << " are missing: run scripts/setup.sh (it runs "
      << "`npm ci` there)";

  TempDir dir;
  const auto file = dir / "js.mcap";
  std::map<std::string, Expected> expected;
  {
    WriterOptions options;
    options.compression = GetParam();
    options.chunk_size = 16 * 1024;
    McapWriter w(file, options);
    const uint16_t json_schema =
        w.AddSchema("navgraph.GnssFix", "jsonschema", R"({"type":"object","properties":{}})");
    const uint16_t bin_schema = w.AddSchema("navgraph.RawPacket", "ros2msg", "uint8[] data");
    struct Topic {
      std::string name;
      std::string encoding;
      uint16_t schema;
      std::string schema_name;
    };
    const std::vector<Topic> topics = {
        {"/gnss/fix", "json", json_schema, "navgraph.GnssFix"},
        {"/velodyne/packets", "cdr", bin_schema, "navgraph.RawPacket"},
        {"/imu", "json", json_schema, "navgraph.GnssFix"},
        {"/wheel", "binary", 0, ""}};
    std::vector<uint16_t> ids;
    for (const Topic& t : topics) {
      ids.push_back(w.AddChannel(t.name, t.encoding, t.schema, {{"source", "test"}}));
      expected[t.name].encoding = t.encoding;
      expected[t.name].schema = t.schema_name;
    }
    w.AddChannel("/silent", "json", 0);  // a channel without messages
    w.WriteMetadata("run", {{"robot", "test"}});
    uint32_t x = 12345;
    for (uint32_t i = 0; i < 3000; ++i) {
      const size_t c = (i * 7) % topics.size();
      std::string data;
      if (topics[c].encoding == "json") {
        data =
            R"({"i":)" + std::to_string(i) + R"(,"lat":48.)" + std::to_string(i * 31 % 997) + "}";
      } else {
        data.resize(c == 1 ? 1206 : 24);
        for (char& ch : data) {
          x = x * 1664525u + 1013904223u;
          ch = static_cast<char>(x >> 24);
        }
      }
      const uint64_t t = 5'000'000'000ull + 1'000'000ull * i + (i % 5) * 3'000'000ull;  // jitter
      w.Write(ids[c], i, t, t, AsBytes(data));
      Expected& e = expected[topics[c].name];
      e.first = e.count == 0 ? t : std::min(e.first, t);
      e.last = std::max(e.last, t);
      ++e.count;
      e.hash.Update(AsBytes(data));
    }
  }

  const std::string command = (kJsDir / "check_mcap.mjs").string() + " " + file.string();
  const auto [out, status] = RunNode(command);
  ASSERT_EQ(status, 0) << command << "\n" << out;
  const nlohmann::json report = nlohmann::json::parse(out);

  EXPECT_EQ(report["stream"]["library"], "navgraph");
  EXPECT_TRUE(report["stream"]["footer"].get<bool>());
  EXPECT_EQ(report["indexed"]["statistics"]["message_count"], "3000");
  EXPECT_EQ(report["indexed"]["statistics"]["metadata_count"], 1);
  EXPECT_EQ(report["indexed"]["metadata_index_count"], 1);
  EXPECT_EQ(report["indexed"]["chunk_count"], report["indexed"]["statistics"]["chunk_count"]);
  EXPECT_GT(report["indexed"]["chunk_count"].get<int>(), 10);
  for (const char* reader : {"indexed", "stream"}) {
    SCOPED_TRACE(reader);
    const nlohmann::json& r = report[reader];
    ASSERT_EQ(r["schemas"].size(), 2u);
    EXPECT_EQ(r["schemas"][0]["name"], "navgraph.GnssFix");
    EXPECT_EQ(r["schemas"][0]["encoding"], "jsonschema");
    EXPECT_EQ(r["schemas"][0]["data_length"], 33);
    EXPECT_EQ(r["schemas"][1]["data_length"], 12);
    // Both see /silent too: the summary has it, though no chunk does.
    ASSERT_EQ(r["channels"].size(), 5u);
    EXPECT_EQ(r["message_count"], 3000);
    std::map<uint16_t, std::string> schema_names = {{0, ""}};
    for (const auto& s : r["schemas"]) schema_names[s["id"].get<uint16_t>()] = s["name"];
    for (const auto& c : r["channels"]) {
      const std::string topic = c["topic"];
      if (topic == "/silent") continue;
      SCOPED_TRACE(topic);
      Expected& e = expected.at(topic);
      EXPECT_EQ(c["message_encoding"], e.encoding);
      EXPECT_EQ(schema_names.at(c["schema_id"].get<uint16_t>()), e.schema);
      EXPECT_EQ(c["metadata"]["source"], "test");
      const nlohmann::json& m = r["messages"][topic];
      EXPECT_EQ(m["count"].get<uint64_t>(), e.count);
      EXPECT_EQ(m["first_log_time"], std::to_string(e.first));
      EXPECT_EQ(m["last_log_time"], std::to_string(e.last));
    }
  }
  for (auto& [topic, e] : expected) {  // one digest per channel, the same for both readers
    const std::string digest = e.hash.HexDigest();
    EXPECT_EQ(report["indexed"]["messages"][topic]["sha256"], digest) << topic;
    EXPECT_EQ(report["stream"]["messages"][topic]["sha256"], digest) << topic;
  }
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, McapJsCheck,
                         ::testing::Values(Compression::kNone, Compression::kZstd,
                                           Compression::kLz4),
                         [](const auto& param_info) {
                           return std::string(param_info.param == Compression::kNone   ? "none"
                                              : param_info.param == Compression::kZstd ? "zstd"
                                                                                       : "lz4");
                         });

}  // namespace
}  // namespace navgraph::log
