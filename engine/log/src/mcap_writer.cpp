#include <cerrno>
#include <cstdio>
#include <cstring>
#include <tuple>

#include "mcap_format.hpp"
#include "navgraph/log/mcap.hpp"

namespace navgraph::log {

using namespace mcap_internal;  // NOLINT(build/namespaces): the record vocabulary

const char* CompressionName(Compression c) {
  switch (c) {
    case Compression::kNone:
      return "";
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
  }
  return "";
}

Compression ParseCompression(const std::string& name) {
  if (name == "none") return Compression::kNone;
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  throw std::invalid_argument("unknown MCAP compression \"" + name +
                              "\"; expected one of: none, zstd, lz4");
}

// File layout (spec "File Structure"):
//   Magic Header [Chunk MessageIndex*]... Metadata... DataEnd
//   Schema* Channel* Statistics ChunkIndex* MetadataIndex*   (summary section)
//   SummaryOffset*   Footer Magic
// Each chunk carries the Schema and Channel records of the channels it holds, before
// their first message in it: every chunk then stands alone, so that a file cut off by a
// crash, or with one corrupted chunk, still decodes every other chunk fully.
class McapWriter::Impl {
 public:
  Impl(std::filesystem::path file, WriterOptions options)
      : path_(std::move(file)),
        options_(std::move(options)),
        compressor_(options_.compression, options_.compression_level) {
    file_ = std::fopen(path_.c_str(), "wb");
    if (file_ == nullptr) {
      throw McapError(path_.string() + ": cannot create the MCAP file: " + std::strerror(errno), 0);
    }
    std::vector<uint8_t> head(kMagic.begin(), kMagic.end());
    Encoder e(head);
    const size_t r = e.BeginRecord(kHeader);
    e.String(options_.profile);
    e.String(options_.library);
    e.EndRecord(r);
    Put(head);
  }

  ~Impl() {
    if (file_ != nullptr) std::fclose(file_);
  }

  uint16_t AddSchema(const std::string& name, const std::string& encoding,
                     const std::string& data) {
    auto key = std::make_tuple(name, encoding, data);
    if (auto it = schema_ids_.find(key); it != schema_ids_.end()) return it->second;
    if (schemas_.size() >= 0xFFFF) Fail("too many schemas (the spec's ids are uint16)");
    const auto id = static_cast<uint16_t>(schemas_.size() + 1);
    schemas_.push_back(Schema{id, name, encoding, data});
    schema_ids_.emplace(std::move(key), id);
    return id;
  }

  uint16_t AddChannel(const std::string& topic, const std::string& encoding, uint16_t schema_id,
                      const std::map<std::string, std::string>& metadata) {
    if (schema_id > schemas_.size()) {
      Fail("channel \"" + topic + "\" refers to schema " + std::to_string(schema_id) +
           ", which was not added");
    }
    auto key = std::make_tuple(topic, encoding, schema_id, metadata);
    if (auto it = channel_ids_.find(key); it != channel_ids_.end()) return it->second;
    if (channels_.size() >= 0xFFFF) Fail("too many channels (the spec's ids are uint16)");
    const auto id = static_cast<uint16_t>(channels_.size() + 1);
    channels_.push_back(Channel{id, schema_id, topic, encoding, metadata});
    channel_ids_.emplace(std::move(key), id);
    return id;
  }

  void Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
             std::span<const uint8_t> data) {
    CheckOpen();
    if (channel_id == 0 || channel_id > channels_.size()) {
      Fail("Write on unknown channel " + std::to_string(channel_id));
    }
    const Channel& channel = channels_[channel_id - 1];
    Encoder e(chunk_);
    if (!in_chunk_[channel_id]) {
      if (channel.schema_id != 0 && !in_chunk_schema_[channel.schema_id]) {
        AppendSchema(e, schemas_[channel.schema_id - 1]);
        in_chunk_schema_[channel.schema_id] = true;
      }
      AppendChannel(e, channel);
      in_chunk_[channel_id] = true;
    }
    if (chunk_messages_ == 0) {
      chunk_start_ = log_time;
      chunk_end_ = log_time;
    }
    chunk_start_ = std::min(chunk_start_, log_time);
    chunk_end_ = std::max(chunk_end_, log_time);
    chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
    e.U8(kMessage);
    e.U64(kMessageHeader + data.size());
    e.U16(channel_id);
    e.U32(sequence);
    e.U64(log_time);
    e.U64(publish_time);
    e.Bytes(data);
    ++chunk_messages_;

    if (stats_.message_count == 0) {
      stats_.message_start_time = log_time;
      stats_.message_end_time = log_time;
    }
    ++stats_.message_count;
    stats_.message_start_time = std::min(stats_.message_start_time, log_time);
    stats_.message_end_time = std::max(stats_.message_end_time, log_time);
    ++stats_.channel_message_counts[channel_id];

    if (chunk_.size() >= options_.chunk_size) FlushChunk();
  }

  void WriteMetadata(const std::string& name, const std::map<std::string, std::string>& data) {
    CheckOpen();
    std::vector<uint8_t> record;
    Encoder e(record);
    const size_t r = e.BeginRecord(kMetadata);
    e.String(name);
    e.StringMap(data);
    e.EndRecord(r);
    metadata_index_.push_back({offset_, record.size(), name});
    Put(record);
    ++stats_.metadata_count;
    if (std::fflush(file_) != 0) Fail(std::string("flush failed: ") + std::strerror(errno));
  }

  void Close() {
    if (closed_) return;
    closed_ = true;  // also after a failure below: the file is then left as a crash would
    FlushChunk();
    std::vector<uint8_t> out;
    Encoder e(out);
    const size_t r = e.BeginRecord(kDataEnd);
    e.U32(data_crc_.Value());
    e.EndRecord(r);
    Put(out);

    // Summary section, one group per record type, each group located by a SummaryOffset.
    summary_ = true;
    const uint64_t summary_start = offset_;
    std::vector<std::tuple<uint8_t, uint64_t, uint64_t>> groups;
    auto group = [&](uint8_t opcode, auto&& write_records) {
      out.clear();
      write_records();
      if (out.empty()) return;
      groups.emplace_back(opcode, offset_, out.size());
      Put(out);
    };
    group(kSchema, [&] {
      for (const Schema& s : schemas_) AppendSchema(e, s);
    });
    group(kChannel, [&] {
      for (const Channel& c : channels_) AppendChannel(e, c);
    });
    group(kStatistics, [&] {
      const size_t s = e.BeginRecord(kStatistics);
      e.U64(stats_.message_count);
      e.U16(static_cast<uint16_t>(schemas_.size()));
      e.U32(static_cast<uint32_t>(channels_.size()));
      e.U32(0);  // attachments: we write none
      e.U32(stats_.metadata_count);
      e.U32(static_cast<uint32_t>(chunk_indexes_.size()));
      e.U64(stats_.message_start_time);
      e.U64(stats_.message_end_time);
      e.U32(static_cast<uint32_t>(stats_.channel_message_counts.size() * 10));
      for (const auto& [id, n] : stats_.channel_message_counts) {
        e.U16(id);
        e.U64(n);
      }
      e.EndRecord(s);
    });
    group(kChunkIndex, [&] {
      for (const std::vector<uint8_t>& ci : chunk_indexes_) e.Bytes(ci);
    });
    group(kMetadataIndex, [&] {
      for (const auto& m : metadata_index_) {
        const size_t s = e.BeginRecord(kMetadataIndex);
        e.U64(m.offset);
        e.U64(m.length);
        e.String(m.name);
        e.EndRecord(s);
      }
    });
    const uint64_t summary_offset_start = offset_;
    out.clear();
    for (const auto& [opcode, start, length] : groups) {
      const size_t s = e.BeginRecord(kSummaryOffset);
      e.U8(opcode);
      e.U64(start);
      e.U64(length);
      e.EndRecord(s);
    }
    // Footer: the summary CRC runs from summary_start through summary_offset_start.
    e.U8(kFooter);
    e.U64(kFooterContent);
    e.U64(summary_start);
    e.U64(summary_offset_start);
    summary_crc_.Update(out);
    e.U32(summary_crc_.Value());
    e.Bytes(kMagic);
    Put(out);
    if (std::fclose(file_) != 0) {
      file_ = nullptr;
      Fail(std::string("cannot close the file: ") + std::strerror(errno));
    }
    file_ = nullptr;
  }

  const std::filesystem::path& path() const { return path_; }
  uint64_t bytes_written() const { return offset_; }

 private:
  struct MetadataIndexEntry {
    uint64_t offset;
    uint64_t length;
    std::string name;
  };

  [[noreturn]] void Fail(const std::string& why) const {
    throw McapError(path_.string() + ": " + why, offset_);
  }

  void CheckOpen() const {
    if (closed_) Fail("the writer is closed");
  }

  static void AppendSchema(Encoder& e, const Schema& s) {
    const size_t r = e.BeginRecord(kSchema);
    e.U16(s.id);
    e.String(s.name);
    e.String(s.encoding);
    e.String(s.data);  // uint32 length + bytes, like a string
    e.EndRecord(r);
  }

  static void AppendChannel(Encoder& e, const Channel& c) {
    const size_t r = e.BeginRecord(kChannel);
    e.U16(c.id);
    e.U16(c.schema_id);
    e.String(c.topic);
    e.String(c.message_encoding);
    e.StringMap(c.metadata);
    e.EndRecord(r);
  }

  // Appends bytes to the file and to the CRC of the section they belong to.
  void Put(std::span<const uint8_t> bytes) {
    if (bytes.empty()) return;
    if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) {
      Fail(std::string("write failed: ") + std::strerror(errno));
    }
    (summary_ ? summary_crc_ : data_crc_).Update(bytes);
    offset_ += bytes.size();
  }

  // Writes the open chunk, then one MessageIndex per channel in it, and keeps its
  // ChunkIndex for the summary. Flushed to the OS at once, so that a crash of the
  // process loses at most the chunk being filled.
  void FlushChunk() {
    if (chunk_messages_ == 0) return;
    std::span<const uint8_t> body = chunk_;
    if (options_.compression != Compression::kNone) {
      compressor_.Compress(chunk_, compressed_);
      body = compressed_;
    }
    const std::string compression = CompressionName(options_.compression);
    const uint64_t chunk_start = offset_;

    std::vector<uint8_t> head;
    Encoder h(head);
    h.U8(kChunk);
    h.U64(8 + 8 + 8 + 4 + 4 + compression.size() + 8 + body.size());
    h.U64(chunk_start_);
    h.U64(chunk_end_);
    h.U64(chunk_.size());
    h.U32(ComputeCrc32(chunk_));
    h.String(compression);
    h.U64(body.size());
    Put(head);
    Put(body);
    const uint64_t chunk_length = offset_ - chunk_start;

    std::vector<uint8_t> indexes;
    Encoder ie(indexes);
    std::map<uint16_t, uint64_t> index_offsets;
    for (const auto& [channel_id, entries] : chunk_index_) {
      index_offsets[channel_id] = offset_ + indexes.size();
      const size_t r = ie.BeginRecord(kMessageIndex);
      ie.U16(channel_id);
      ie.U32(static_cast<uint32_t>(entries.size() * 16));
      for (const auto& [time, at] : entries) {
        ie.U64(time);
        ie.U64(at);
      }
      ie.EndRecord(r);
    }
    Put(indexes);

    std::vector<uint8_t>& ci = chunk_indexes_.emplace_back();
    Encoder c(ci);
    const size_t r = c.BeginRecord(kChunkIndex);
    c.U64(chunk_start_);
    c.U64(chunk_end_);
    c.U64(chunk_start);
    c.U64(chunk_length);
    c.U32(static_cast<uint32_t>(index_offsets.size() * 10));
    for (const auto& [id, at] : index_offsets) {
      c.U16(id);
      c.U64(at);
    }
    c.U64(indexes.size());
    c.String(compression);
    c.U64(body.size());
    c.U64(chunk_.size());
    c.EndRecord(r);

    if (std::fflush(file_) != 0) Fail(std::string("flush failed: ") + std::strerror(errno));
    chunk_.clear();
    chunk_index_.clear();
    in_chunk_.clear();
    in_chunk_schema_.clear();
    chunk_messages_ = 0;
  }

  std::filesystem::path path_;
  WriterOptions options_;
  Compressor compressor_;
  std::FILE* file_ = nullptr;
  uint64_t offset_ = 0;
  bool closed_ = false;
  bool summary_ = false;  // past DataEnd: bytes go to the summary CRC
  Crc32 data_crc_;
  Crc32 summary_crc_;

  std::vector<Schema> schemas_;  // id - 1
  std::map<std::tuple<std::string, std::string, std::string>, uint16_t> schema_ids_;
  std::vector<Channel> channels_;  // id - 1
  std::map<std::tuple<std::string, std::string, uint16_t, std::map<std::string, std::string>>,
           uint16_t>
      channel_ids_;

  // The chunk being filled (uncompressed records) and its index.
  std::vector<uint8_t> chunk_;
  std::vector<uint8_t> compressed_;
  uint64_t chunk_messages_ = 0;
  uint64_t chunk_start_ = 0;
  uint64_t chunk_end_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  std::map<uint16_t, bool> in_chunk_;         // channel records already in the chunk
  std::map<uint16_t, bool> in_chunk_schema_;  // schema records already in the chunk

  std::vector<std::vector<uint8_t>> chunk_indexes_;  // encoded ChunkIndex records
  std::vector<MetadataIndexEntry> metadata_index_;
  Statistics stats_;
};

McapWriter::McapWriter(const std::filesystem::path& file, WriterOptions options)
    : impl_(std::make_unique<Impl>(file, std::move(options))) {}

McapWriter::~McapWriter() {
  try {
    impl_->Close();
  } catch (...) {  // a destructor must not throw; Close() reports errors to who calls it
  }
}

uint16_t McapWriter::AddSchema(const std::string& name, const std::string& encoding,
                               const std::string& data) {
  return impl_->AddSchema(name, encoding, data);
}

uint16_t McapWriter::AddChannel(const std::string& topic, const std::string& message_encoding,
                                uint16_t schema_id,
                                const std::map<std::string, std::string>& metadata) {
  return impl_->AddChannel(topic, message_encoding, schema_id, metadata);
}

void McapWriter::Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time,
                       uint64_t publish_time, std::span<const uint8_t> data) {
  impl_->Write(channel_id, sequence, log_time, publish_time, data);
}

void McapWriter::WriteMetadata(const std::string& name,
                               const std::map<std::string, std::string>& data) {
  impl_->WriteMetadata(name, data);
}

void McapWriter::Close() { impl_->Close(); }
const std::filesystem::path& McapWriter::path() const { return impl_->path(); }
uint64_t McapWriter::bytes_written() const { return impl_->bytes_written(); }

}  // namespace navgraph::log
