#pragma once

// Internals shared by the MCAP writer and reader: record opcodes and sizes, CRC-32,
// little-endian encoding and bounds-checked decoding, and chunk (de)compression.
// Everything follows https://mcap.dev/spec ("Records", "Serialization"): integers are
// little-endian, strings and byte arrays carry a uint32 length prefix (chunk records
// and attachment data a uint64 one), maps and arrays a uint32 prefix counting bytes.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "navgraph/log/mcap.hpp"

namespace navgraph::log::mcap_internal {

inline constexpr std::array<uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

// Spec "Opcodes". 0x80-0xFF are reserved for user records; all others unknown to us are
// skipped by the reader.
enum Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

const char* OpcodeName(uint8_t opcode);  // "Chunk", ..., or "unknown"

inline constexpr uint64_t kRecordPrefix = 1 + 8;       // opcode + content length
inline constexpr uint64_t kFooterContent = 8 + 8 + 4;  // summary_start, offset, crc
inline constexpr uint64_t kFooterRecord = kRecordPrefix + kFooterContent;
inline constexpr uint64_t kDataEndRecord = kRecordPrefix + 4;  // data_section_crc
// Message record content before its data: channel_id, sequence, log_time, publish_time.
inline constexpr uint64_t kMessageHeader = 2 + 4 + 8 + 8;

// CRC-32 with the zlib/IEEE 802.3 polynomial (reflected 0xEDB88320), as the spec
// requires; slicing-by-8 so that checking is not the bottleneck of reading.
class Crc32 {
 public:
  void Update(const uint8_t* data, size_t size);
  void Update(std::span<const uint8_t> data) { Update(data.data(), data.size()); }
  uint32_t Value() const { return ~state_; }

 private:
  uint32_t state_ = 0xFFFFFFFFu;
};
uint32_t ComputeCrc32(std::span<const uint8_t> data);

// Appends little-endian fields to a byte buffer.
class Encoder {
 public:
  explicit Encoder(std::vector<uint8_t>& out) : out_(out) {}
  void U8(uint8_t v) { out_.push_back(v); }
  void U16(uint16_t v) { Le(v, 2); }
  void U32(uint32_t v) { Le(v, 4); }
  void U64(uint64_t v) { Le(v, 8); }
  void Bytes(std::span<const uint8_t> b) { out_.insert(out_.end(), b.begin(), b.end()); }
  void String(const std::string& s);  // uint32 length prefix
  void StringMap(const std::map<std::string, std::string>& m);
  // Starts a record (opcode + a length patched by EndRecord); returns its position.
  size_t BeginRecord(uint8_t opcode);
  void EndRecord(size_t begin);

 private:
  void Le(uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  std::vector<uint8_t>& out_;
};

// A malformed field: `offset` is the byte of the file (or, inside a chunk, of the
// uncompressed chunk records) where the offending field starts.
class FormatError : public std::runtime_error {
 public:
  FormatError(const std::string& what, uint64_t offset)
      : std::runtime_error(what), offset_(offset) {}
  uint64_t offset() const { return offset_; }

 private:
  uint64_t offset_;
};

// Reads little-endian fields from a span whose first byte sits at `base` in the file;
// every read is bounds-checked and throws FormatError naming the field and the offset,
// so that a hostile length can never make us read or allocate past the record.
class Decoder {
 public:
  Decoder(std::span<const uint8_t> bytes, uint64_t base) : bytes_(bytes), base_(base) {}
  uint8_t U8(const char* field) { return static_cast<uint8_t>(Le(field, 1)); }
  uint16_t U16(const char* field) { return static_cast<uint16_t>(Le(field, 2)); }
  uint32_t U32(const char* field) { return static_cast<uint32_t>(Le(field, 4)); }
  uint64_t U64(const char* field) { return Le(field, 8); }
  std::string String(const char* field);
  std::span<const uint8_t> Bytes32(const char* field);  // uint32 length prefix
  std::span<const uint8_t> Bytes64(const char* field);  // uint64 length prefix
  std::span<const uint8_t> Take(uint64_t size, const char* field);
  std::map<std::string, std::string> StringMap(const char* field);
  // A Map<uint16, uint64> (ChunkIndex.message_index_offsets, Statistics counts).
  std::map<uint16_t, uint64_t> U16U64Map(const char* field);
  std::span<const uint8_t> Rest() { return Take(remaining(), "rest"); }

  uint64_t remaining() const { return bytes_.size() - pos_; }
  uint64_t offset() const { return base_ + pos_; }  // of the next byte, in the file

 private:
  uint64_t Le(const char* field, int bytes);
  [[noreturn]] void Overrun(const char* field, uint64_t need) const;
  std::span<const uint8_t> bytes_;
  uint64_t base_;
  size_t pos_ = 0;
};

// Compresses `in` into `out` (replacing its contents). level 0 = the library default.
// Throws std::runtime_error on a library failure.
class Compressor {
 public:
  Compressor(Compression compression, int level);
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;
  void Compress(std::span<const uint8_t> in, std::vector<uint8_t>& out);

 private:
  Compression compression_;
  int level_;
  void* zstd_ = nullptr;  // ZSTD_CCtx*, reused across chunks
};

// Decompresses chunk records compressed with `compression` ("", "zstd", "lz4") into
// `out`, which must come out exactly `uncompressed_size` bytes long. Returns "" or why
// it failed. Refuses sizes no valid stream of `in.size()` bytes can expand to, so that a
// forged uncompressed_size cannot make us allocate gigabytes.
std::string Decompress(const std::string& compression, std::span<const uint8_t> in,
                       uint64_t uncompressed_size, std::vector<uint8_t>& out);

}  // namespace navgraph::log::mcap_internal
