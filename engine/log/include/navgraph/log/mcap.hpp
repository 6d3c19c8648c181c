#pragma once

// MCAP (https://mcap.dev/spec), the log format of ROS 2 and Foxglove: a writer and a
// reader of our own. Files are chunked (zstd, lz4 or uncompressed), carry message
// indexes, a chunk index, statistics and summary offsets, and CRC-32s over chunks, the
// data section and the summary. The reader verifies CRCs, skips unknown records (as
// the specification asks), and reads a file cut off by a crash up to its last complete
// chunk, saying where it stopped.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace navgraph::log {

enum class Compression { kNone, kZstd, kLz4 };
const char* CompressionName(Compression c);  // "", "zstd", "lz4" as in the spec
// Parses "none", "zstd", "lz4"; throws std::invalid_argument otherwise.
Compression ParseCompression(const std::string& name);

struct Schema {
  uint16_t id = 0;
  std::string name;      // e.g. "foxglove.PointCloud"
  std::string encoding;  // e.g. "jsonschema"
  std::string data;      // the schema text or bytes
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;  // 0 = no schema
  std::string topic;
  std::string message_encoding;  // e.g. "json"
  std::map<std::string, std::string> metadata;
};

struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0;
  uint32_t attachment_count = 0;
  uint32_t metadata_count = 0;
  uint32_t chunk_count = 0;
  uint64_t message_start_time = 0;  // [ns]
  uint64_t message_end_time = 0;    // [ns]
  std::map<uint16_t, uint64_t> channel_message_counts;
};

// A failure to read or write a log. what() names the file and, for reads, the byte
// offset of the offending record.
class McapError : public std::runtime_error {
 public:
  McapError(const std::string& what, uint64_t offset) : std::runtime_error(what), offset_(offset) {}
  uint64_t offset() const { return offset_; }

 private:
  uint64_t offset_;
};

struct WriterOptions {
  Compression compression = Compression::kZstd;
  int compression_level = 0;              // 0 = the library's default
  uint64_t chunk_size = 4 * 1024 * 1024;  // uncompressed bytes per chunk, before it is cut
  std::string profile;                    // Header.profile ("" or e.g. "ros2")
  std::string library = "navgraph";       // Header.library
};

// Writes one MCAP file. Not thread-safe: one writer thread (the recorder serialises).
// The file is written to its final name as it grows, so that a crash leaves every
// chunk closed so far readable; Close() writes the summary and footer.
class McapWriter {
 public:
  // Throws McapError if the file cannot be created.
  McapWriter(const std::filesystem::path& file, WriterOptions options = {});
  ~McapWriter();  // Close()s; never throws
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Ids start at 1. Adding the same schema (name, encoding, data) twice returns the
  // first id; the same for channels (topic, encoding, schema, metadata).
  uint16_t AddSchema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t AddChannel(const std::string& topic, const std::string& message_encoding,
                      uint16_t schema_id, const std::map<std::string, std::string>& metadata = {});

  // log_time and publish_time in ns. Throws McapError on an unknown channel or a
  // failed write.
  void Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
             std::span<const uint8_t> data);
  void WriteMetadata(const std::string& name, const std::map<std::string, std::string>& data);

  // Flushes the open chunk, writes the summary section and the footer. Idempotent.
  void Close();

  const std::filesystem::path& path() const;
  uint64_t bytes_written() const;  // so far, on disk

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

// One message as the reader hands it out. `data` is valid only during the callback.
struct MessageView {
  const Channel* channel = nullptr;
  const Schema* schema = nullptr;  // null when channel->schema_id == 0
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  std::span<const uint8_t> data;
};

// Something the reader met and went past (or stopped at), with the byte offset.
struct ReadIssue {
  uint64_t offset = 0;
  std::string what;  // e.g. "truncated chunk: 1200 of 4096 bytes"
};

struct ReadOptions {
  std::vector<std::string> topics;  // empty = all
  uint64_t start_time = 0;          // [ns], inclusive
  uint64_t end_time = UINT64_MAX;   // [ns], exclusive
};

// How a reader opens a file.
struct OpenOptions {
  // Reads the whole data section once at open to check DataEnd.data_section_crc when
  // the file is complete (a scan checks it anyway). Off: open costs only the summary.
  bool verify_data_section_crc = true;
};

// One chunk as the summary's chunk index (or the scan) describes it.
struct ChunkInfo {
  uint64_t offset = 0;  // of the Chunk record, in the file
  uint64_t length = 0;  // of the whole record
  uint64_t message_start_time = 0;
  uint64_t message_end_time = 0;
  std::string compression;  // "", "zstd", "lz4"
  uint64_t compressed_size = 0;
  uint64_t uncompressed_size = 0;
};

// Reads one MCAP file. Construction reads the header and, if the file is complete,
// its summary (schemas, channels, statistics, chunk index); a file without a usable
// summary (cut off, or written without one) is scanned from the start instead, and
// issues() says why and where the scan stopped.
class McapReader {
 public:
  // Throws McapError for a file that is not MCAP at all (missing, wrong magic).
  explicit McapReader(const std::filesystem::path& file);
  McapReader(const std::filesystem::path& file, const OpenOptions& options);
  // Reads an MCAP image in memory (which must outlive the reader); `name` stands for
  // the file name in messages.
  McapReader(std::span<const uint8_t> bytes, const std::string& name,
             const OpenOptions& options = {});
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  const std::map<uint16_t, Schema>& schemas() const;
  const std::map<uint16_t, Channel>& channels() const;
  const std::string& profile() const;
  const std::string& library() const;
  // From the Statistics record if present; otherwise computed by the scan.
  const Statistics& statistics() const;
  // True when the footer, summary and every CRC checked out.
  bool complete() const;
  // Everything the reader skipped or stopped at, in file order.
  const std::vector<ReadIssue>& issues() const;
  // The chunks in file order (from the chunk index, or found by the scan).
  const std::vector<ChunkInfo>& chunks() const;

  // Calls `fn` for each message in log-time order (ties in file order) that matches
  // `options`, until `fn` returns false. A chunk with a bad CRC or a decompression
  // error is skipped and reported in issues(); reading goes on with the next one.
  // Returns the number of messages delivered.
  uint64_t ReadMessages(const ReadOptions& options,
                        const std::function<bool(const MessageView&)>& fn);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navgraph::log
