// Round trips of navgraph::log's MCAP writer and reader, and every kind of bad input the
// reader must survive: truncation at each byte, corrupted CRCs, wrong magic, unknown
// records, hostile lengths.

#include "navgraph/log/mcap.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "mcap_format.hpp"  // the internal CRC, to forge valid summaries around our edits
#include "mcap_test_util.hpp"

namespace navgraph::log {
namespace {

using testing::AsBytes;
using testing::Bytes;
using ::testing::HasSubstr;
using testing::Msg;
using testing::ReadAll;
using testing::TempDir;

const std::string kImage = "image.mcap";

// Deterministic payload bytes: a mix of runs (compressible) and noise.
std::string Payload(uint32_t seed, size_t size) {
  std::string s(size, '\0');
  uint32_t x = seed * 2654435761u + 1;
  for (size_t i = 0; i < size; ++i) {
    x = x * 1664525u + 1013904223u;
    s[i] = (i / 16) % 2 ? static_cast<char>(x >> 24) : static_cast<char>('a' + (i % 7));
  }
  return s;
}

// Writes `count` messages over three channels (two with schemas, one without), log
// times strictly increasing, and returns them in write order.
std::vector<Msg> WriteSample(const std::filesystem::path& file, WriterOptions options, int count) {
  McapWriter w(file, options);
  const uint16_t raw = w.AddSchema("navgraph.RawPacket", "jsonschema", R"({"type":"object"})");
  const uint16_t cloud =
      w.AddSchema("foxglove.PointCloud", "protobuf", std::string("\x0a\x00\xff", 3));
  const uint16_t packets = w.AddChannel("/velodyne/packets", "json", raw, {{"frame", "velodyne"}});
  const uint16_t points = w.AddChannel("/points", "protobuf", cloud);
  const uint16_t gnss = w.AddChannel("/gnss", "json", 0);
  const std::vector<std::pair<uint16_t, std::string>> channels = {
      {packets, "/velodyne/packets"}, {points, "/points"}, {gnss, "/gnss"}};
  const std::vector<std::string> schema = {"navgraph.RawPacket", "foxglove.PointCloud", ""};
  std::vector<Msg> written;
  for (int i = 0; i < count; ++i) {
    const size_t c = static_cast<size_t>(i) % 3;
    Msg m{channels[c].second,
          static_cast<uint32_t>(i),
          1'000'000'000ull + 1000ull * i,
          2'000'000'000ull + i,
          Payload(i, static_cast<size_t>((i * 37) % 700)),
          schema[c]};
    w.Write(channels[c].first, m.sequence, m.log_time, m.publish_time, AsBytes(m.data));
    written.push_back(std::move(m));
  }
  w.Close();
  return written;
}

// Every issue names the file and carries the byte offset it speaks of.
void ExpectIssuesNameFileAndOffset(const McapReader& reader, const std::string& name) {
  for (const ReadIssue& issue : reader.issues()) {
    EXPECT_THAT(issue.what, HasSubstr(name));
    EXPECT_THAT(issue.what, HasSubstr("byte " + std::to_string(issue.offset))) << issue.what;
  }
}

bool AnyIssue(const McapReader& reader, const std::string& text) {
  return std::any_of(reader.issues().begin(), reader.issues().end(),
                     [&](const ReadIssue& i) { return i.what.find(text) != std::string::npos; });
}

std::string IssueList(const McapReader& reader) {
  std::string s;
  for (const ReadIssue& i : reader.issues()) s += i.what + "\n";
  return s;
}

TEST(McapFormat, Crc32MatchesTheIeeeCheckValue) {
  // The CRC-32 check value of "123456789" (zlib, IEEE 802.3).
  EXPECT_EQ(mcap_internal::ComputeCrc32(AsBytes("123456789")), 0xCBF43926u);
  const std::string long_text = Payload(7, 1000);
  mcap_internal::Crc32 split;  // slicing-by-8 and the byte tail agree however it is fed
  split.Update(AsBytes(long_text.substr(0, 3)));
  split.Update(AsBytes(long_text.substr(3)));
  EXPECT_EQ(split.Value(), mcap_internal::ComputeCrc32(AsBytes(long_text)));
}

TEST(McapFormat, CompressionNames) {
  EXPECT_STREQ(CompressionName(Compression::kNone), "");
  EXPECT_STREQ(CompressionName(Compression::kZstd), "zstd");
  EXPECT_STREQ(CompressionName(Compression::kLz4), "lz4");
  EXPECT_EQ(ParseCompression("lz4"), Compression::kLz4);
  EXPECT_EQ(ParseCompression("none"), Compression::kNone);
  EXPECT_THROW(ParseCompression("gzip"), std::invalid_argument);
}

class McapRoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(McapRoundTrip, EveryMessageSchemaAndChannelComesBack) {
  TempDir dir;
  const auto file = dir / "round.mcap";
  WriterOptions options;
  options.compression = GetParam();
  options.chunk_size = 4096;  // many chunks
  options.profile = "navgraph-test";
  const std::vector<Msg> written = WriteSample(file, options, 600);

  McapReader reader(file);
  EXPECT_TRUE(reader.complete()) << IssueList(reader);
  EXPECT_TRUE(reader.issues().empty()) << IssueList(reader);
  EXPECT_EQ(reader.profile(), "navgraph-test");
  EXPECT_EQ(reader.library(), "navgraph");
  ASSERT_EQ(reader.schemas().size(), 2u);
  EXPECT_EQ(reader.schemas().at(2).data, std::string("\x0a\x00\xff", 3));
  ASSERT_EQ(reader.channels().size(), 3u);
  EXPECT_EQ(reader.channels().at(1).metadata.at("frame"), "velodyne");
  EXPECT_EQ(reader.channels().at(3).schema_id, 0);
  EXPECT_EQ(ReadAll(reader), written);

  const Statistics& stats = reader.statistics();
  EXPECT_EQ(stats.message_count, 600u);
  EXPECT_EQ(stats.schema_count, 2u);
  EXPECT_EQ(stats.channel_count, 3u);
  EXPECT_EQ(stats.message_start_time, written.front().log_time);
  EXPECT_EQ(stats.message_end_time, written.back().log_time);
  EXPECT_EQ(stats.channel_message_counts.at(1), 200u);
  EXPECT_EQ(stats.channel_message_counts.at(3), 200u);
  EXPECT_GT(stats.chunk_count, 10u);
  ASSERT_EQ(reader.chunks().size(), stats.chunk_count);
  for (const ChunkInfo& c : reader.chunks()) {
    EXPECT_EQ(c.compression, CompressionName(GetParam()));
    EXPECT_GE(c.uncompressed_size, options.chunk_size);  // cut once it reached chunk_size
  }
}

TEST_P(McapRoundTrip, ScanWithoutSummaryFindsTheSameMessagesAndStatistics) {
  TempDir dir;
  const auto file = dir / "scan.mcap";
  WriterOptions options;
  options.compression = GetParam();
  options.chunk_size = 4096;
  const std::vector<Msg> written = WriteSample(file, options, 300);
  Bytes bytes = testing::ReadBytes(file);
  bytes.resize(testing::SummaryStart(bytes));  // as if the writer died before Close()

  McapReader reader(bytes, kImage);
  EXPECT_FALSE(reader.complete());
  EXPECT_EQ(reader.channels().size(), 3u);
  EXPECT_EQ(reader.schemas().size(), 2u);
  EXPECT_EQ(reader.statistics().message_count, 300u);
  EXPECT_EQ(reader.statistics().channel_message_counts.at(2), 100u);
  EXPECT_EQ(ReadAll(reader), written);
  EXPECT_TRUE(AnyIssue(reader, "truncated at byte " + std::to_string(bytes.size())))
      << IssueList(reader);
  ExpectIssuesNameFileAndOffset(reader, kImage);
}

TEST_P(McapRoundTrip, MessagesLargerThanAChunk) {
  TempDir dir;
  const auto file = dir / "large.mcap";
  WriterOptions options;
  options.compression = GetParam();
  options.chunk_size = 64 * 1024;
  std::vector<std::string> data;
  {
    McapWriter w(file, options);
    const uint16_t c = w.AddChannel("/cloud", "binary", 0);
    for (int i = 0; i < 4; ++i) {
      data.push_back(Payload(i, 3 * options.chunk_size + i));
      w.Write(c, i, 100 + i, 100 + i, AsBytes(data.back()));
    }
  }
  McapReader reader(file);
  EXPECT_TRUE(reader.complete()) << IssueList(reader);
  EXPECT_EQ(reader.chunks().size(), 4u);  // one chunk each: cut right after
  const std::vector<Msg> got = ReadAll(reader);
  ASSERT_EQ(got.size(), 4u);
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].data, data[i]);
}

INSTANTIATE_TEST_SUITE_P(AllCompressions, McapRoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kZstd,
                                           Compression::kLz4),
                         [](const auto& param_info) {
                           return std::string(param_info.param == Compression::kNone   ? "none"
                                              : param_info.param == Compression::kZstd ? "zstd"
                                                                                       : "lz4");
                         });

TEST(McapWriter, SameSchemaAndChannelGetTheSameId) {
  TempDir dir;
  McapWriter w(dir / "ids.mcap");
  const uint16_t a = w.AddSchema("A", "jsonschema", "{}");
  EXPECT_EQ(a, 1);
  EXPECT_EQ(w.AddSchema("A", "jsonschema", "{}"), a);
  EXPECT_EQ(w.AddSchema("A", "jsonschema", "{ }"), 2);
  const uint16_t c = w.AddChannel("/t", "json", a);
  EXPECT_EQ(c, 1);
  EXPECT_EQ(w.AddChannel("/t", "json", a), c);
  EXPECT_EQ(w.AddChannel("/t", "json", a, {{"k", "v"}}), 2);
  EXPECT_THROW(w.AddChannel("/u", "json", 9), McapError);  // schema 9 was never added
  EXPECT_THROW(w.Write(7, 0, 0, 0, {}), McapError);        // unknown channel
}

TEST(McapWriter, CannotCreateNamesTheFile) {
  try {
    McapWriter w("/nonexistent-dir/x.mcap");
    FAIL() << "expected McapError";
  } catch (const McapError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent-dir/x.mcap"));
  }
}

TEST(McapWriter, SameCallsGiveIdenticalBytes) {
  TempDir dir;
  for (Compression c : {Compression::kNone, Compression::kZstd, Compression::kLz4}) {
    WriterOptions options;
    options.compression = c;
    options.chunk_size = 2048;
    auto write = [&](const std::filesystem::path& file) {
      WriteSample(file, options, 200);
      McapWriter w(file.string() + ".meta", options);
      w.WriteMetadata("calibration", {{"lidar", "hdl32e"}});
    };
    write(dir / "a.mcap");
    write(dir / "b.mcap");
    EXPECT_EQ(testing::ReadBytes(dir / "a.mcap"), testing::ReadBytes(dir / "b.mcap"));
    EXPECT_EQ(testing::ReadBytes(dir / "a.mcap.meta"), testing::ReadBytes(dir / "b.mcap.meta"));
  }
}

TEST(McapWriter, EmptyFileHasASummaryAndNoMessages) {
  TempDir dir;
  const auto file = dir / "empty.mcap";
  {
    McapWriter w(file);
    w.AddChannel("/nothing", "json", w.AddSchema("S", "jsonschema", "{}"));
  }
  McapReader reader(file);
  EXPECT_TRUE(reader.complete()) << IssueList(reader);
  EXPECT_TRUE(reader.issues().empty());
  EXPECT_EQ(reader.channels().size(), 1u);
  EXPECT_EQ(reader.statistics().message_count, 0u);
  EXPECT_EQ(reader.statistics().chunk_count, 0u);
  EXPECT_EQ(reader.ReadMessages({}, [](const MessageView&) { return true; }), 0u);
}

TEST(McapWriter, MetadataIsCountedAndKeepsTheFileValid) {
  TempDir dir;
  const auto file = dir / "meta.mcap";
  {
    McapWriter w(file);
    const uint16_t c = w.AddChannel("/a", "json", 0);
    w.Write(c, 0, 5, 5, AsBytes("{}"));
    w.WriteMetadata("run", {{"robot", "r1"}, {"site", "campus"}});
    w.Write(c, 1, 6, 6, AsBytes("{}"));
  }
  McapReader reader(file);
  EXPECT_TRUE(reader.complete()) << IssueList(reader);
  EXPECT_EQ(reader.statistics().metadata_count, 1u);
  EXPECT_EQ(ReadAll(reader).size(), 2u);
}

TEST(McapWriter, ManyChannelsAndSchemas) {
  TempDir dir;
  const auto file = dir / "many.mcap";
  std::vector<Msg> written;
  {
    WriterOptions options;
    options.chunk_size = 1500;
    McapWriter w(file, options);
    for (int i = 0; i < 400; ++i) {
      const uint16_t s = w.AddSchema("S" + std::to_string(i % 150), "jsonschema", "{}");
      const std::string topic = "/topic/" + std::to_string(i);
      const uint16_t c = w.AddChannel(topic, "json", s);
      Msg m{topic,
            0,
            static_cast<uint64_t>(i),
            0,
            "{\"i\":" + std::to_string(i) + "}",
            "S" + std::to_string(i % 150)};
      w.Write(c, 0, m.log_time, 0, AsBytes(m.data));
      written.push_back(m);
    }
  }
  McapReader reader(file);
  EXPECT_TRUE(reader.complete()) << IssueList(reader);
  EXPECT_EQ(reader.schemas().size(), 150u);
  EXPECT_EQ(reader.channels().size(), 400u);
  EXPECT_EQ(reader.statistics().channel_message_counts.size(), 400u);
  EXPECT_EQ(ReadAll(reader), written);
}

// Chunks that overlap in time (a late sensor) come out merged in log-time order; equal
// times keep file order, across chunks as within one.
TEST(McapReader, MergesOverlappingChunksInTimeOrderWithTiesInFileOrder) {
  TempDir dir;
  const auto file = dir / "overlap.mcap";
  std::vector<Msg> written;
  {
    WriterOptions options;
    options.compression = Compression::kLz4;
    options.chunk_size = 600;
    McapWriter w(file, options);
    const uint16_t a = w.AddChannel("/a", "json", 0);
    const uint16_t b = w.AddChannel("/b", "json", 0);
    uint32_t seq = 0;
    auto put = [&](uint16_t ch, const std::string& topic, uint64_t t) {
      Msg m{topic, seq++, t, 0, Payload(seq, 40), ""};
      w.Write(ch, m.sequence, t, 0, AsBytes(m.data));
      written.push_back(m);
    };
    for (int round = 0; round < 6; ++round) {  // each round spans several chunks
      for (int i = 0; i < 40; ++i) put(a, "/a", 1000 * round + 10 * i);
      for (int i = 0; i < 40; ++i) put(b, "/b", 1000 * round + 10 * i + (i % 3 == 0 ? 0 : 5));
      for (int i = 0; i < 5; ++i) put(a, "/a", 1000 * round + 10 * i);  // late duplicates
    }
  }
  std::vector<Msg> expected = written;
  std::stable_sort(expected.begin(), expected.end(),
                   [](const Msg& x, const Msg& y) { return x.log_time < y.log_time; });
  McapReader reader(file);
  ASSERT_GT(reader.chunks().size(), 10u);
  EXPECT_EQ(ReadAll(reader), expected);

  Bytes cut = testing::ReadBytes(file);  // the same order from a scan
  cut.resize(testing::SummaryStart(cut));
  McapReader scanned(cut, kImage);
  EXPECT_EQ(ReadAll(scanned), expected);
}

TEST(McapReader, FiltersTopicsAndTimeRange) {
  TempDir dir;
  const auto file = dir / "filter.mcap";
  WriterOptions options;
  options.chunk_size = 2048;
  const std::vector<Msg> written = WriteSample(file, options, 300);
  McapReader reader(file);
  ReadOptions only;
  only.topics = {"/gnss", "/points"};
  only.start_time = written[50].log_time;
  only.end_time = written[200].log_time;
  std::vector<Msg> expected;
  for (const Msg& m : written) {
    if ((m.topic == "/gnss" || m.topic == "/points") && m.log_time >= only.start_time &&
        m.log_time < only.end_time) {
      expected.push_back(m);
    }
  }
  ASSERT_FALSE(expected.empty());
  EXPECT_EQ(ReadAll(reader, only), expected);

  ReadOptions none;
  none.topics = {"/not-there"};
  EXPECT_TRUE(ReadAll(reader, none).empty());

  uint64_t calls = 0;  // the callback stops the read
  EXPECT_EQ(reader.ReadMessages({}, [&](const MessageView&) { return ++calls < 7; }), 7u);
}

// A file cut at any byte: never a crash, exactly the messages of the chunks that are
// complete, and an issue saying where it was cut.
TEST(McapReader, TruncatedAtEveryByteDeliversTheCompleteChunks) {
  for (Compression compression : {Compression::kNone, Compression::kZstd, Compression::kLz4}) {
    TempDir dir;
    const auto file = dir / "cut.mcap";
    WriterOptions options;
    options.compression = compression;
    options.chunk_size = 300;
    const std::vector<Msg> written = WriteSample(file, options, 24);
    const Bytes full = testing::ReadBytes(file);
    McapReader whole(full, kImage);
    ASSERT_GE(whole.chunks().size(), 4u);
    // Log times strictly increase and chunks follow one another, so a message belongs to
    // the chunk whose time range holds it.
    auto chunk_end_of = [&](const Msg& m) {
      for (const ChunkInfo& c : whole.chunks()) {
        if (m.log_time >= c.message_start_time && m.log_time <= c.message_end_time) {
          return c.offset + c.length;
        }
      }
      return uint64_t{0};
    };
    for (size_t size = 0; size < full.size(); ++size) {
      const Bytes cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(size));
      if (size < 8) {
        EXPECT_THROW(McapReader(cut, kImage), McapError);
        continue;
      }
      McapReader reader(cut, kImage);
      std::vector<Msg> expected;
      for (const Msg& m : written) {
        if (chunk_end_of(m) <= size) expected.push_back(m);
      }
      ASSERT_EQ(ReadAll(reader), expected) << "cut at " << size << "\n" << IssueList(reader);
      EXPECT_FALSE(reader.complete());
      EXPECT_TRUE(AnyIssue(reader, "truncated at byte ")) << size;
      ExpectIssuesNameFileAndOffset(reader, kImage);
    }
  }
}

TEST(McapReader, TruncatedFileOnDiskSaysWhereItStopped) {
  TempDir dir;
  const auto file = dir / "crash.mcap";
  WriterOptions options;
  options.compression = Compression::kNone;
  options.chunk_size = 1000;
  WriteSample(file, options, 60);
  Bytes bytes = testing::ReadBytes(file);
  McapReader whole(bytes, kImage);
  ASSERT_GE(whole.chunks().size(), 3u);
  const ChunkInfo third = whole.chunks()[2];
  bytes.resize(third.offset + third.length / 2);  // cut in the middle of the third chunk
  testing::WriteBytes(file, bytes);

  McapReader reader(file);
  EXPECT_FALSE(reader.complete());
  EXPECT_EQ(reader.chunks().size(), 2u);
  EXPECT_TRUE(AnyIssue(reader, file.string() + ": truncated at byte " +
                                   std::to_string(third.offset) +
                                   ": the Chunk record there (opcode 0x06) claims"))
      << IssueList(reader);
  ExpectIssuesNameFileAndOffset(reader, file.string());
}

// Byte positions of the three chunks of a small uncompressed file, and its bytes.
struct Corruptible {
  Bytes bytes;
  std::vector<ChunkInfo> chunks;
  std::vector<Msg> written;
};

Corruptible MakeCorruptible(Compression compression = Compression::kNone) {
  TempDir dir;
  WriterOptions options;
  options.compression = compression;
  options.chunk_size = 1500;
  Corruptible c;
  c.written = WriteSample(dir / "c.mcap", options, 30);
  c.bytes = testing::ReadBytes(dir / "c.mcap");
  McapReader reader(c.bytes, kImage);
  c.chunks = reader.chunks();
  EXPECT_GE(c.chunks.size(), 3u);
  return c;
}

std::vector<Msg> OutsideChunk(const Corruptible& c, size_t chunk) {
  std::vector<Msg> out;
  for (const Msg& m : c.written) {
    if (m.log_time < c.chunks[chunk].message_start_time ||
        m.log_time > c.chunks[chunk].message_end_time) {
      out.push_back(m);
    }
  }
  return out;
}

TEST(McapReader, ChunkWithBadCrcIsSkippedAndTheRestRead) {
  for (Compression compression : {Compression::kNone, Compression::kZstd, Compression::kLz4}) {
    Corruptible c = MakeCorruptible(compression);
    const ChunkInfo& bad = c.chunks[1];
    c.bytes[bad.offset + bad.length - 10] ^= 0x5A;  // inside its records
    const std::vector<Msg> expected = OutsideChunk(c, 1);

    McapReader indexed(c.bytes, kImage);
    EXPECT_EQ(ReadAll(indexed), expected);
    EXPECT_FALSE(indexed.complete());
    EXPECT_TRUE(AnyIssue(indexed, "chunk at byte " + std::to_string(bad.offset)))
        << IssueList(indexed);
    EXPECT_TRUE(AnyIssue(indexed, "data section CRC mismatch")) << IssueList(indexed);
    ExpectIssuesNameFileAndOffset(indexed, kImage);

    Bytes cut = c.bytes;  // and the same when scanning
    cut.resize(testing::SummaryStart(cut));
    McapReader scanned(cut, kImage);
    EXPECT_EQ(ReadAll(scanned), expected);
    EXPECT_TRUE(AnyIssue(scanned, "chunk at byte " + std::to_string(bad.offset)));
    ExpectIssuesNameFileAndOffset(scanned, kImage);
  }
}

TEST(McapReader, CorruptedSummaryFallsBackToTheScan) {
  Corruptible c = MakeCorruptible();
  const uint64_t summary = testing::SummaryStart(c.bytes);
  c.bytes[summary + 20] ^= 0x01;  // inside the first summary Schema record
  McapReader reader(c.bytes, kImage);
  EXPECT_FALSE(reader.complete());
  EXPECT_TRUE(AnyIssue(reader, "summary CRC mismatch")) << IssueList(reader);
  EXPECT_EQ(ReadAll(reader), c.written);
  EXPECT_EQ(reader.statistics().message_count, c.written.size());
  ExpectIssuesNameFileAndOffset(reader, kImage);
}

TEST(McapReader, CorruptedDataSectionIsReported) {
  Corruptible c = MakeCorruptible();
  c.bytes[8 + 9 + 4 + 2] ^= 0x20;  // Header.library, outside every chunk
  McapReader reader(c.bytes, kImage);
  EXPECT_FALSE(reader.complete());
  EXPECT_TRUE(AnyIssue(reader, "data section CRC mismatch")) << IssueList(reader);
  EXPECT_EQ(ReadAll(reader), c.written);  // every chunk checks out by its own CRC
  ExpectIssuesNameFileAndOffset(reader, kImage);

  OpenOptions fast;  // the check can be left out when opening must be cheap
  fast.verify_data_section_crc = false;
  McapReader unchecked(c.bytes, kImage, fast);
  EXPECT_TRUE(unchecked.complete());
}

TEST(McapReader, WrongMagicOrMissingFileThrowsNamingTheFile) {
  TempDir dir;
  const auto file = dir / "not.mcap";
  testing::WriteBytes(file, Bytes{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 0});
  try {
    McapReader reader(file);
    FAIL() << "expected McapError";
  } catch (const McapError& e) {
    EXPECT_THAT(e.what(), HasSubstr(file.string() + ": not an MCAP file"));
    EXPECT_THAT(e.what(), HasSubstr("byte"));
    EXPECT_EQ(e.offset(), 0u);
  }
  EXPECT_THROW(McapReader(dir / "missing.mcap"), McapError);
}

// Appends an unknown record (opcode 0x42) at the end of the summary's record groups and
// fixes the footer and its CRC, as a newer writer might produce.
Bytes WithUnknownInSummary(Bytes bytes) {
  const uint64_t footer = testing::FooterOffset(bytes);
  const uint64_t offsets = testing::GetLe(bytes, footer + 17, 8);
  const Bytes unknown = {0x42, 3, 0, 0, 0, 0, 0, 0, 0, 'x', 'y', 'z'};
  bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(offsets), unknown.begin(),
               unknown.end());
  const uint64_t new_footer = testing::FooterOffset(bytes);
  testing::PutLe(bytes, new_footer + 17, offsets + unknown.size(), 8);
  const uint64_t summary = testing::GetLe(bytes, new_footer + 9, 8);
  const uint32_t crc = mcap_internal::ComputeCrc32(
      std::span<const uint8_t>(bytes).subspan(summary, new_footer + 25 - summary));
  testing::PutLe(bytes, new_footer + 25, crc, 4);
  return bytes;
}

TEST(McapReader, UnknownRecordsAreSkippedAndNoted) {
  Corruptible c = MakeCorruptible();
  {  // in the summary of a complete file
    const Bytes bytes = WithUnknownInSummary(c.bytes);
    McapReader reader(bytes, kImage);
    EXPECT_TRUE(reader.complete()) << IssueList(reader);
    EXPECT_TRUE(AnyIssue(reader, "unknown opcode 0x42")) << IssueList(reader);
    EXPECT_EQ(ReadAll(reader), c.written);
    ExpectIssuesNameFileAndOffset(reader, kImage);
  }
  {  // between chunks of a file read by the scan
    Bytes bytes = c.bytes;
    bytes.resize(testing::SummaryStart(bytes));
    const Bytes unknown = {0x99, 2, 0, 0, 0, 0, 0, 0, 0, 'h', 'i'};
    bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(c.chunks[1].offset), unknown.begin(),
                 unknown.end());
    McapReader reader(bytes, kImage);
    EXPECT_TRUE(AnyIssue(
        reader, "unknown opcode 0x99 (2 bytes) at byte " + std::to_string(c.chunks[1].offset)))
        << IssueList(reader);
    EXPECT_EQ(ReadAll(reader), c.written);
    ExpectIssuesNameFileAndOffset(reader, kImage);
  }
}

TEST(McapReader, OversizedLengthsAreErrorsWithOffsets) {
  Corruptible c = MakeCorruptible(Compression::kLz4);
  {  // a chunk record claiming more than the file holds: the scan stops there
    Bytes bytes = c.bytes;
    bytes.resize(testing::SummaryStart(bytes));
    testing::PutLe(bytes, c.chunks[1].offset + 1, uint64_t{1} << 62, 8);
    McapReader reader(bytes, kImage);
    EXPECT_TRUE(AnyIssue(reader, "truncated at byte " + std::to_string(c.chunks[1].offset)))
        << IssueList(reader);
    std::vector<Msg> first;
    for (const Msg& m : c.written) {
      if (m.log_time <= c.chunks[0].message_end_time) first.push_back(m);
    }
    EXPECT_EQ(ReadAll(reader), first);
    ExpectIssuesNameFileAndOffset(reader, kImage);
  }
  {  // a forged uncompressed_size (not covered by any CRC): that chunk is skipped
    Bytes bytes = c.bytes;
    testing::PutLe(bytes, c.chunks[2].offset + 9 + 16, uint64_t{1} << 40, 8);
    McapReader reader(bytes, kImage, OpenOptions{false});
    EXPECT_EQ(ReadAll(reader), OutsideChunk(c, 2));
    EXPECT_TRUE(AnyIssue(reader, "chunk at byte " + std::to_string(c.chunks[2].offset) +
                                     " cannot be decompressed: uncompressed_size"))
        << IssueList(reader);
    ExpectIssuesNameFileAndOffset(reader, kImage);
  }
  {  // an absurd string length in the summary (its CRC zeroed, so parsing must catch it)
    Bytes bytes = c.bytes;
    const uint64_t summary = testing::SummaryStart(bytes);
    testing::PutLe(bytes, testing::FooterOffset(bytes) + 25, 0, 4);
    testing::PutLe(bytes, summary + 9 + 2, 0xFFFFFFFFu, 4);  // first Schema's name
    McapReader reader(bytes, kImage);
    EXPECT_FALSE(reader.complete());
    EXPECT_TRUE(AnyIssue(reader, "bad summary: Schema.name at byte " +
                                     std::to_string(summary + 9 + 2) + " claims 4294967295 bytes"))
        << IssueList(reader);
    EXPECT_EQ(ReadAll(reader), c.written);
    ExpectIssuesNameFileAndOffset(reader, kImage);
  }
}

}  // namespace
}  // namespace navgraph::log
