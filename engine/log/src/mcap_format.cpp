#include "mcap_format.hpp"

#include <lz4frame.h>
#define ZSTD_STATIC_LINKING_ONLY  // ZSTD_findDecompressedSize
#include <zstd.h>

#include <bit>
#include <cstring>

namespace navgraph::log::mcap_internal {
namespace {

// Slicing-by-8 tables: table[0] is the classic byte-wise table, table[k][b] the CRC of
// byte b followed by k zero bytes.
using CrcTables = std::array<std::array<uint32_t, 256>, 8>;

constexpr CrcTables MakeCrcTables() {
  CrcTables t{};
  for (uint32_t b = 0; b < 256; ++b) {
    uint32_t c = b;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
    t[0][b] = c;
  }
  for (uint32_t b = 0; b < 256; ++b) {
    for (size_t k = 1; k < 8; ++k) t[k][b] = (t[k - 1][b] >> 8) ^ t[0][t[k - 1][b] & 0xFFu];
  }
  return t;
}
constexpr CrcTables kCrcTables = MakeCrcTables();

// The largest expansion a valid stream can have: a zstd RLE block turns 4 bytes (3 of
// block header, 1 of payload) into at most 128 KiB (RFC 8878 3.1.1.2); an LZ4 sequence
// grows by at most 255 bytes per input byte (lz4 Block_format.md). The 1 MiB slack
// covers frame headers of tiny inputs. Chunks above 4 GiB are refused outright.
constexpr uint64_t kMaxChunkBytes = uint64_t{4} << 30;
constexpr uint64_t kSlack = uint64_t{1} << 20;

}  // namespace

const char* OpcodeName(uint8_t opcode) {
  switch (opcode) {
    case kHeader:
      return "Header";
    case kFooter:
      return "Footer";
    case kSchema:
      return "Schema";
    case kChannel:
      return "Channel";
    case kMessage:
      return "Message";
    case kChunk:
      return "Chunk";
    case kMessageIndex:
      return "MessageIndex";
    case kChunkIndex:
      return "ChunkIndex";
    case kAttachment:
      return "Attachment";
    case kAttachmentIndex:
      return "AttachmentIndex";
    case kStatistics:
      return "Statistics";
    case kMetadata:
      return "Metadata";
    case kMetadataIndex:
      return "MetadataIndex";
    case kSummaryOffset:
      return "SummaryOffset";
    case kDataEnd:
      return "DataEnd";
    default:
      return "unknown";
  }
}

void Crc32::Update(const uint8_t* data, size_t size) {
  uint32_t c = state_;
  while (size >= 8) {
    uint32_t lo;
    uint32_t hi;
    std::memcpy(&lo, data, 4);
    std::memcpy(&hi, data + 4, 4);
    if constexpr (std::endian::native == std::endian::big) {
      lo = __builtin_bswap32(lo);
      hi = __builtin_bswap32(hi);
    }
    lo ^= c;
    c = kCrcTables[7][lo & 0xFF] ^ kCrcTables[6][(lo >> 8) & 0xFF] ^
        kCrcTables[5][(lo >> 16) & 0xFF] ^ kCrcTables[4][lo >> 24] ^ kCrcTables[3][hi & 0xFF] ^
        kCrcTables[2][(hi >> 8) & 0xFF] ^ kCrcTables[1][(hi >> 16) & 0xFF] ^
        kCrcTables[0][hi >> 24];
    data += 8;
    size -= 8;
  }
  while (size-- > 0) c = (c >> 8) ^ kCrcTables[0][(c ^ *data++) & 0xFFu];
  state_ = c;
}

uint32_t ComputeCrc32(std::span<const uint8_t> data) {
  Crc32 crc;
  crc.Update(data);
  return crc.Value();
}

void Encoder::String(const std::string& s) {
  U32(static_cast<uint32_t>(s.size()));
  out_.insert(out_.end(), s.begin(), s.end());
}

void Encoder::StringMap(const std::map<std::string, std::string>& m) {
  uint64_t bytes = 0;
  for (const auto& [k, v] : m) bytes += 4 + k.size() + 4 + v.size();
  U32(static_cast<uint32_t>(bytes));
  for (const auto& [k, v] : m) {
    String(k);
    String(v);
  }
}

size_t Encoder::BeginRecord(uint8_t opcode) {
  const size_t begin = out_.size();
  U8(opcode);
  U64(0);
  return begin;
}

void Encoder::EndRecord(size_t begin) {
  const uint64_t length = out_.size() - begin - kRecordPrefix;
  for (int i = 0; i < 8; ++i) out_[begin + 1 + i] = static_cast<uint8_t>(length >> (8 * i));
}

uint64_t Decoder::Le(const char* field, int bytes) {
  if (remaining() < static_cast<uint64_t>(bytes)) Overrun(field, bytes);
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= uint64_t{bytes_[pos_ + i]} << (8 * i);
  pos_ += bytes;
  return v;
}

void Decoder::Overrun(const char* field, uint64_t need) const {
  throw FormatError(std::string(field) + " needs " + std::to_string(need) + " bytes at byte " +
                        std::to_string(offset()) + " but only " + std::to_string(remaining()) +
                        " remain in the record",
                    offset());
}

std::span<const uint8_t> Decoder::Take(uint64_t size, const char* field) {
  if (size > remaining()) Overrun(field, size);
  const auto out = bytes_.subspan(pos_, size);
  pos_ += size;
  return out;
}

std::string Decoder::String(const char* field) {
  const uint64_t at = offset();
  const uint32_t size = U32(field);
  if (size > remaining()) {
    throw FormatError(std::string(field) + " at byte " + std::to_string(at) + " claims " +
                          std::to_string(size) + " bytes but only " + std::to_string(remaining()) +
                          " remain in the record",
                      at);
  }
  const auto b = Take(size, field);
  return std::string(b.begin(), b.end());
}

std::span<const uint8_t> Decoder::Bytes32(const char* field) { return Take(U32(field), field); }
std::span<const uint8_t> Decoder::Bytes64(const char* field) { return Take(U64(field), field); }

std::map<std::string, std::string> Decoder::StringMap(const char* field) {
  const auto bytes = Bytes32(field);
  Decoder map(bytes, offset() - bytes.size());
  std::map<std::string, std::string> out;
  while (map.remaining() > 0) {
    std::string key = map.String(field);
    out[std::move(key)] = map.String(field);
  }
  return out;
}

std::map<uint16_t, uint64_t> Decoder::U16U64Map(const char* field) {
  const auto bytes = Bytes32(field);
  Decoder map(bytes, offset() - bytes.size());
  std::map<uint16_t, uint64_t> out;
  while (map.remaining() > 0) {
    const uint16_t key = map.U16(field);
    out[key] = map.U64(field);
  }
  return out;
}

Compressor::Compressor(Compression compression, int level)
    : compression_(compression), level_(level) {
  if (compression_ == Compression::kZstd) {
    zstd_ = ZSTD_createCCtx();
    if (zstd_ == nullptr) throw std::runtime_error("ZSTD_createCCtx failed");
  }
}

Compressor::~Compressor() { ZSTD_freeCCtx(static_cast<ZSTD_CCtx*>(zstd_)); }

void Compressor::Compress(std::span<const uint8_t> in, std::vector<uint8_t>& out) {
  switch (compression_) {
    case Compression::kNone:
      out.assign(in.begin(), in.end());
      return;
    case Compression::kZstd: {
      out.resize(ZSTD_compressBound(in.size()));
      const size_t n = ZSTD_compressCCtx(static_cast<ZSTD_CCtx*>(zstd_), out.data(), out.size(),
                                         in.data(), in.size(), level_);
      if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
      out.resize(n);
      return;
    }
    case Compression::kLz4: {
      // The spec's "lz4" is the LZ4 frame format. The content size goes in the frame
      // header; no frame checksum, the chunk's uncompressed_crc covers the content.
      // 64 KiB blocks (lz4's default) keep every decoder's buffers small.
      LZ4F_preferences_t prefs{};
      prefs.frameInfo.contentSize = in.size();
      prefs.frameInfo.blockSizeID = LZ4F_max64KB;
      prefs.compressionLevel = level_;
      out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
      const size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
      if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(n));
      out.resize(n);
      return;
    }
  }
}

std::string Decompress(const std::string& compression, std::span<const uint8_t> in,
                       uint64_t uncompressed_size, std::vector<uint8_t>& out) {
  const std::string claimed = "uncompressed_size " + std::to_string(uncompressed_size);
  if (uncompressed_size > kMaxChunkBytes) return claimed + " exceeds the 4 GiB limit";
  if (compression.empty()) {
    if (in.size() != uncompressed_size) {
      return claimed + " differs from the " + std::to_string(in.size()) +
             " bytes of an uncompressed chunk";
    }
    out.assign(in.begin(), in.end());
    return "";
  }
  const uint64_t ratio = compression == "zstd" ? 32768 : 256;
  if (compression != "zstd" && compression != "lz4") {
    return "unsupported compression \"" + compression + "\"";
  }
  if (uncompressed_size > in.size() * ratio + kSlack) {
    return claimed + " is more than " + compression + " can expand " + std::to_string(in.size()) +
           " bytes to";
  }
  if (compression == "zstd") {
    // Frames normally state their content size: check it before allocating anything.
    const unsigned long long stated = ZSTD_findDecompressedSize(in.data(), in.size());
    if (stated == ZSTD_CONTENTSIZE_ERROR) return "zstd: not a valid zstd frame";
    if (stated != ZSTD_CONTENTSIZE_UNKNOWN && stated != uncompressed_size) {
      return "the zstd frames hold " + std::to_string(stated) + " bytes, the chunk says " + claimed;
    }
  }
  out.resize(uncompressed_size);
  if (compression == "zstd") {
    const size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n)) return std::string("zstd: ") + ZSTD_getErrorName(n);
    if (n != uncompressed_size) {
      return "zstd produced " + std::to_string(n) + " bytes, chunk says " + claimed;
    }
    return "";
  }
  LZ4F_dctx* dctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&dctx, LZ4F_VERSION))) {
    return "lz4: cannot create a decompression context";
  }
  size_t in_pos = 0;
  size_t out_pos = 0;
  std::string error;
  while (true) {
    size_t in_left = in.size() - in_pos;
    size_t out_left = out.size() - out_pos;
    const size_t hint = LZ4F_decompress(dctx, out.data() + out_pos, &out_left, in.data() + in_pos,
                                        &in_left, nullptr);
    if (LZ4F_isError(hint)) {
      error = std::string("lz4: ") + LZ4F_getErrorName(hint);
      break;
    }
    in_pos += in_left;
    out_pos += out_left;
    if (hint == 0) {  // a frame ended; another may follow (concatenated frames are valid)
      if (in_pos == in.size()) break;
      continue;
    }
    if (in_left == 0 && out_left == 0) {  // no progress: input cut short or output full
      error = in_pos == in.size() ? "lz4: the frame is cut short"
                                  : "lz4: output exceeds the chunk's " + claimed;
      break;
    }
  }
  LZ4F_freeDecompressionContext(dctx);
  if (!error.empty()) return error;
  if (out_pos != uncompressed_size) {
    return "lz4 produced " + std::to_string(out_pos) + " bytes, chunk says " + claimed;
  }
  return "";
}

}  // namespace navgraph::log::mcap_internal
