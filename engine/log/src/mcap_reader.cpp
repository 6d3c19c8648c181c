#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <set>
#include <unordered_map>

#include "mcap_format.hpp"
#include "navgraph/log/mcap.hpp"

namespace navgraph::log {

using namespace mcap_internal;  // NOLINT(build/namespaces): the record vocabulary

namespace {

constexpr size_t kMaxIssues = 1000;  // a file of garbage must not flood the caller
constexpr uint64_t kCrcBlock = uint64_t{1} << 20;

std::string Hex(uint64_t v, int digits = 8) {
  char buf[24];
  std::snprintf(buf, sizeof(buf), "0x%0*llx", digits, static_cast<unsigned long long>(v));
  return buf;
}

std::string N(uint64_t v) { return std::to_string(v); }

// Random access to the bytes of the file (or of an image in memory). Both read exactly
// what is asked; callers have checked the range against size() first.
class Source {
 public:
  virtual ~Source() = default;
  virtual uint64_t size() const = 0;
  // The bytes [offset, offset + n): either a view of memory or `buffer` filled.
  virtual std::span<const uint8_t> View(uint64_t offset, uint64_t n,
                                        std::vector<uint8_t>& buffer) const = 0;
};

class MemorySource : public Source {
 public:
  explicit MemorySource(std::span<const uint8_t> bytes) : bytes_(bytes) {}
  uint64_t size() const override { return bytes_.size(); }
  std::span<const uint8_t> View(uint64_t offset, uint64_t n, std::vector<uint8_t>&) const override {
    return bytes_.subspan(offset, n);
  }

 private:
  std::span<const uint8_t> bytes_;
};

class FileSource : public Source {
 public:
  explicit FileSource(const std::filesystem::path& path) : name_(path.string()) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw McapError(name_ + ": cannot open: " + std::strerror(errno), 0);
    struct stat st {};
    if (::fstat(fd_, &st) != 0) {
      const std::string why = std::strerror(errno);
      ::close(fd_);
      throw McapError(name_ + ": cannot stat: " + why, 0);
    }
    if (!S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw McapError(name_ + ": not a regular file", 0);
    }
    size_ = static_cast<uint64_t>(st.st_size);
  }
  ~FileSource() override { ::close(fd_); }
  uint64_t size() const override { return size_; }
  std::span<const uint8_t> View(uint64_t offset, uint64_t n,
                                std::vector<uint8_t>& buffer) const override {
    buffer.resize(n);
    uint64_t done = 0;
    while (done < n) {
      const ssize_t got = ::pread(fd_, buffer.data() + done, n - done, offset + done);
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) {
        throw McapError(name_ + ": read failed at byte " + N(offset + done) + ": " +
                            (got < 0 ? std::strerror(errno) : "the file shrank while reading"),
                        offset + done);
      }
      done += static_cast<uint64_t>(got);
    }
    return buffer;
  }

 private:
  std::string name_;
  int fd_ = -1;
  uint64_t size_ = 0;
};

// One record inside a span of records: its opcode, its offset (of the opcode byte) and
// its content.
struct Record {
  uint8_t opcode = 0;
  uint64_t offset = 0;
  std::span<const uint8_t> content;
};

// Takes the next record off `d`. `where` names the enclosing region for messages.
Record NextRecord(Decoder& d, const char* where) {
  Record r;
  r.offset = d.offset();
  if (d.remaining() < kRecordPrefix) {
    throw FormatError(N(d.remaining()) + " stray bytes at byte " + N(r.offset) + " of the " +
                          where + ", too few for a record header (9)",
                      r.offset);
  }
  r.opcode = d.U8("opcode");
  const uint64_t length = d.U64("record length");
  if (length > d.remaining()) {
    throw FormatError(std::string(OpcodeName(r.opcode)) + " record (opcode " + Hex(r.opcode, 2) +
                          ") at byte " + N(r.offset) + " claims " + N(length) +
                          " bytes, but only " + N(d.remaining()) + " remain in the " + where,
                      r.offset);
  }
  r.content = d.Take(length, "record");
  return r;
}

Schema ParseSchema(const Record& r) {
  Decoder d(r.content, r.offset + kRecordPrefix);
  Schema s;
  s.id = d.U16("Schema.id");
  s.name = d.String("Schema.name");
  s.encoding = d.String("Schema.encoding");
  const auto data = d.Bytes32("Schema.data");
  s.data.assign(data.begin(), data.end());
  if (s.id == 0)
    throw FormatError("Schema at byte " + N(r.offset) + " has the reserved id 0", r.offset);
  return s;
}

Channel ParseChannel(const Record& r) {
  Decoder d(r.content, r.offset + kRecordPrefix);
  Channel c;
  c.id = d.U16("Channel.id");
  c.schema_id = d.U16("Channel.schema_id");
  c.topic = d.String("Channel.topic");
  c.message_encoding = d.String("Channel.message_encoding");
  c.metadata = d.StringMap("Channel.metadata");
  return c;
}

// The fixed part of a Message record and its data.
struct MessageFields {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  std::span<const uint8_t> data;
};

MessageFields ParseMessage(const Record& r) {
  Decoder d(r.content, r.offset + kRecordPrefix);
  MessageFields m;
  m.channel_id = d.U16("Message.channel_id");
  m.sequence = d.U32("Message.sequence");
  m.log_time = d.U64("Message.log_time");
  m.publish_time = d.U64("Message.publish_time");
  m.data = d.Rest();
  return m;
}

// A chunk or a lone Message record, the unit ReadMessages loads.
struct Block {
  uint64_t offset = 0;  // of the record
  uint64_t length = 0;  // of the whole record
  uint64_t start_time = 0;
  uint64_t end_time = 0;
  bool chunk = true;
  std::vector<uint16_t> channels;  // from the chunk index; empty = not known
};

// One message of a loaded block, ready to hand out.
struct Entry {
  uint64_t log_time;
  uint64_t pos;  // of its record inside the block: file order
  MessageFields fields;
};

// A loaded block: the bytes it was read into and its matching messages, time-sorted.
struct Loaded {
  std::vector<uint8_t> raw;
  std::vector<uint8_t> decompressed;
  std::vector<Entry> entries;
  size_t next = 0;
  uint64_t order = 0;  // block offset: ties in log time go in file order
  const Entry& head() const { return entries[next]; }
};

bool HeadAfter(const std::unique_ptr<Loaded>& a, const std::unique_ptr<Loaded>& b) {
  const Entry& x = a->head();
  const Entry& y = b->head();
  if (x.log_time != y.log_time) return x.log_time > y.log_time;
  if (a->order != b->order) return a->order > b->order;
  return x.pos > y.pos;
}

}  // namespace

class McapReader::Impl {
 public:
  Impl(std::unique_ptr<Source> source, std::string name, const OpenOptions& options)
      : src_(std::move(source)), name_(std::move(name)), options_(options) {
    Open();
  }

  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }
  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }
  const Statistics& statistics() const { return stats_; }
  bool complete() const { return complete_; }
  const std::vector<ReadIssue>& issues() const { return issues_; }
  const std::vector<ChunkInfo>& chunks() const { return chunks_; }

  uint64_t ReadMessages(const ReadOptions& options,
                        const std::function<bool(const MessageView&)>& fn) {
    const std::set<std::string> topics(options.topics.begin(), options.topics.end());
    std::unordered_map<uint16_t, bool> wanted_cache;
    auto wanted = [&](uint16_t channel_id) {
      if (topics.empty()) return true;
      auto [it, inserted] = wanted_cache.try_emplace(channel_id, false);
      if (inserted) {
        auto c = channels_.find(channel_id);
        // A channel not (yet) known may be defined inside its chunk: keep it for now.
        it->second = c == channels_.end() || topics.count(c->second.topic) > 0;
      }
      return it->second;
    };

    std::vector<const Block*> todo;
    for (const Block& b : blocks_) {
      if (b.end_time < options.start_time || b.start_time >= options.end_time) continue;
      if (!b.channels.empty() && std::none_of(b.channels.begin(), b.channels.end(), wanted)) {
        continue;
      }
      todo.push_back(&b);
    }
    std::stable_sort(todo.begin(), todo.end(), [](const Block* a, const Block* b) {
      return a->start_time != b->start_time ? a->start_time < b->start_time : a->offset < b->offset;
    });

    // k-way merge: a block is loaded once the earliest pending message is not before its
    // start time, so only blocks overlapping in time are held together.
    std::vector<std::unique_ptr<Loaded>> heap;
    size_t next_block = 0;
    uint64_t delivered = 0;
    while (true) {
      while (next_block < todo.size() &&
             (heap.empty() || todo[next_block]->start_time <= heap.front()->head().log_time)) {
        wanted_cache.clear();  // loading may define channels
        auto loaded = Load(*todo[next_block++], options, wanted);
        if (loaded && !loaded->entries.empty()) {
          heap.push_back(std::move(loaded));
          std::push_heap(heap.begin(), heap.end(), HeadAfter);
        }
      }
      if (heap.empty()) break;
      std::pop_heap(heap.begin(), heap.end(), HeadAfter);
      Loaded& top = *heap.back();
      const Entry& e = top.entries[top.next++];
      if (Deliver(e, top.order, fn, delivered)) return delivered;
      if (top.next < top.entries.size()) {
        std::push_heap(heap.begin(), heap.end(), HeadAfter);
      } else {
        if (spare_.size() < 2) spare_.push_back(std::move(heap.back()));
        heap.pop_back();
      }
    }
    return delivered;
  }

 private:
  void Issue(uint64_t offset, const std::string& what) {
    if (issues_.size() < kMaxIssues) {
      // Kept in file order, though a chunk's failure may be found after later problems.
      const auto at =
          std::upper_bound(issues_.begin(), issues_.end(), offset,
                           [](uint64_t o, const ReadIssue& issue) { return o < issue.offset; });
      issues_.insert(at, {offset, name_ + ": " + what});
    } else if (issues_.size() == kMaxIssues) {
      issues_.push_back({offset, name_ + ": further issues not listed"});
    }
  }

  std::span<const uint8_t> View(uint64_t offset, uint64_t n, std::vector<uint8_t>& buffer) {
    return src_->View(offset, n, buffer);
  }

  void Open() {
    const uint64_t size = src_->size();
    std::vector<uint8_t> buf;
    if (size < kMagic.size()) {
      throw McapError(name_ + ": not an MCAP file: " + N(size) +
                          " bytes, shorter than the 8-byte magic at byte 0",
                      0);
    }
    const auto magic = View(0, kMagic.size(), buf);
    if (!std::equal(magic.begin(), magic.end(), kMagic.begin())) {
      std::string seen;
      for (uint8_t b : magic) seen += Hex(b, 2).substr(2) + " ";
      throw McapError(name_ + ": not an MCAP file: bytes 0-7 are " + seen +
                          "where the magic 89 4d 43 41 50 30 0d 0a (\\x89MCAP0\\r\\n) belongs",
                      0);
    }
    if (!ReadHeader() || !ReadSummary()) {
      Scan();
      return;
    }
    if (options_.verify_data_section_crc && data_crc_ != 0) {
      Crc32 crc;
      CrcRange(crc, 0, data_end_);
      if (crc.Value() != data_crc_) {
        Issue(data_end_, "data section CRC mismatch: the bytes before byte " + N(data_end_) +
                             " have CRC " + Hex(crc.Value()) + ", the DataEnd record at byte " +
                             N(data_end_) + " says " + Hex(data_crc_) +
                             " (chunks are still checked one by one by their own CRCs)");
        complete_ = false;
      }
    }
  }

  // The Header record right after the magic. False when there is none to speak of.
  bool ReadHeader() {
    const uint64_t size = src_->size();
    std::vector<uint8_t> buf;
    data_start_ = kMagic.size();
    if (size - data_start_ < kRecordPrefix) {
      Issue(data_start_, "truncated at byte " + N(data_start_) +
                             ": the file ends inside the Header record; no messages");
      data_start_ = size;
      return false;
    }
    Decoder pre(View(data_start_, kRecordPrefix, buf), data_start_);
    const uint8_t opcode = pre.U8("opcode");
    const uint64_t length = pre.U64("length");
    if (opcode != kHeader) {
      Issue(data_start_, "expected the Header record at byte 8, found opcode " + Hex(opcode, 2) +
                             "; reading on without it");
      return false;
    }
    if (length > size - data_start_ - kRecordPrefix) {
      Issue(data_start_, "truncated at byte " + N(data_start_) + ": the Header record claims " +
                             N(length) + " bytes, but the file ends " +
                             N(size - data_start_ - kRecordPrefix) + " bytes after its start");
      data_start_ = size;
      return false;
    }
    try {
      Decoder d(View(data_start_ + kRecordPrefix, length, buf), data_start_ + kRecordPrefix);
      profile_ = d.String("Header.profile");
      library_ = d.String("Header.library");
    } catch (const FormatError& e) {
      Issue(e.offset(), std::string("bad Header record: ") + e.what());
    }
    data_start_ += kRecordPrefix + length;
    return true;
  }

  // Footer, DataEnd and summary section. False (with the reason in issues()) when they
  // are missing or damaged; the caller then scans the data section.
  bool ReadSummary() {
    const uint64_t size = src_->size();
    std::vector<uint8_t> buf;
    const std::string scan = "; scanning the records from byte " + N(data_start_) + " instead";
    if (size < data_start_ + kFooterRecord + kMagic.size() ||
        !std::equal(kMagic.begin(), kMagic.end(), View(size - 8, 8, buf).begin())) {
      Issue(size, "truncated at byte " + N(size) +
                      ": no closing magic (the file was cut off, or its writer never closed "
                      "it)" +
                      scan);
      return false;
    }
    const uint64_t footer_at = size - kMagic.size() - kFooterRecord;
    Decoder f(View(footer_at, kFooterRecord, buf), footer_at);
    const uint8_t opcode = f.U8("opcode");
    const uint64_t length = f.U64("length");
    const uint64_t summary_start = f.U64("Footer.summary_start");
    const uint64_t summary_offset_start = f.U64("Footer.summary_offset_start");
    const uint32_t summary_crc = f.U32("Footer.summary_crc");
    if (opcode != kFooter || length != kFooterContent) {
      Issue(footer_at, "no Footer record at byte " + N(footer_at) +
                           " before the closing magic (opcode " + Hex(opcode, 2) + ", length " +
                           N(length) + ")" + scan);
      return false;
    }
    if (summary_start == 0) {
      Issue(footer_at,
            "the Footer at byte " + N(footer_at) + " says the file has no summary" + scan);
      return false;
    }
    if (summary_start < data_start_ + kDataEndRecord || summary_start > footer_at ||
        (summary_offset_start != 0 &&
         (summary_offset_start < summary_start || summary_offset_start > footer_at))) {
      Issue(footer_at, "the Footer at byte " + N(footer_at) +
                           " points outside the file: summary_start " + N(summary_start) +
                           ", summary_offset_start " + N(summary_offset_start) + scan);
      return false;
    }
    data_end_ = summary_start - kDataEndRecord;
    {
      Decoder de(View(data_end_, kDataEndRecord, buf), data_end_);
      const uint8_t de_opcode = de.U8("opcode");
      const uint64_t de_length = de.U64("length");
      if (de_opcode != kDataEnd || de_length != 4) {
        Issue(data_end_, "no DataEnd record at byte " + N(data_end_) +
                             " right before the summary (opcode " + Hex(de_opcode, 2) + ")" + scan);
        return false;
      }
      data_crc_ = de.U32("DataEnd.data_section_crc");
    }
    const auto summary = View(summary_start, footer_at - summary_start, buf);
    if (summary_crc != 0) {
      Crc32 crc;
      crc.Update(summary);
      std::vector<uint8_t> footer_buf;
      crc.Update(View(footer_at, kRecordPrefix + 16, footer_buf));
      if (crc.Value() != summary_crc) {
        Issue(summary_start, "summary CRC mismatch: the bytes from byte " + N(summary_start) +
                                 " to " + N(footer_at + kRecordPrefix + 16) + " have CRC " +
                                 Hex(crc.Value()) + ", the Footer at byte " + N(footer_at) +
                                 " says " + Hex(summary_crc) + scan);
        return false;
      }
    }
    try {
      ParseSummary(summary, summary_start);
    } catch (const FormatError& e) {
      Issue(e.offset(), std::string("bad summary: ") + e.what() + scan);
      schemas_.clear();
      channels_.clear();
      chunks_.clear();
      blocks_.clear();
      stats_ = {};
      return false;
    }
    complete_ = true;
    return true;
  }

  void ParseSummary(std::span<const uint8_t> summary, uint64_t base) {
    Decoder d(summary, base);
    bool have_statistics = false;
    while (d.remaining() > 0) {
      const Record r = NextRecord(d, "summary section");
      Decoder c(r.content, r.offset + kRecordPrefix);
      switch (r.opcode) {
        case kSchema: {
          Schema s = ParseSchema(r);
          schemas_[s.id] = std::move(s);
          break;
        }
        case kChannel: {
          Channel ch = ParseChannel(r);
          channels_[ch.id] = std::move(ch);
          break;
        }
        case kStatistics: {
          stats_.message_count = c.U64("Statistics.message_count");
          stats_.schema_count = c.U16("Statistics.schema_count");
          stats_.channel_count = c.U32("Statistics.channel_count");
          stats_.attachment_count = c.U32("Statistics.attachment_count");
          stats_.metadata_count = c.U32("Statistics.metadata_count");
          stats_.chunk_count = c.U32("Statistics.chunk_count");
          stats_.message_start_time = c.U64("Statistics.message_start_time");
          stats_.message_end_time = c.U64("Statistics.message_end_time");
          stats_.channel_message_counts = c.U16U64Map("Statistics.channel_message_counts");
          have_statistics = true;
          break;
        }
        case kChunkIndex: {
          ChunkInfo info;
          Block b;
          b.start_time = info.message_start_time = c.U64("ChunkIndex.message_start_time");
          b.end_time = info.message_end_time = c.U64("ChunkIndex.message_end_time");
          b.offset = info.offset = c.U64("ChunkIndex.chunk_start_offset");
          b.length = info.length = c.U64("ChunkIndex.chunk_length");
          for (const auto& [id, at] : c.U16U64Map("ChunkIndex.message_index_offsets")) {
            b.channels.push_back(id);
          }
          c.U64("ChunkIndex.message_index_length");
          info.compression = c.String("ChunkIndex.compression");
          info.compressed_size = c.U64("ChunkIndex.compressed_size");
          info.uncompressed_size = c.U64("ChunkIndex.uncompressed_size");
          if (b.offset < data_start_ || b.length < kRecordPrefix || b.offset > data_end_ ||
              b.length > data_end_ - b.offset) {
            throw FormatError("the ChunkIndex at byte " + N(r.offset) + " points to bytes " +
                                  N(b.offset) + "+" + N(b.length) + ", outside the data section [" +
                                  N(data_start_) + ", " + N(data_end_) + ")",
                              r.offset);
          }
          chunks_.push_back(std::move(info));
          blocks_.push_back(std::move(b));
          break;
        }
        case kMetadataIndex:
        case kAttachmentIndex:
        case kSummaryOffset:
          break;  // valid here; we do not need them to read messages
        default:
          if (OpcodeName(r.opcode) == std::string("unknown")) {
            Issue(r.offset, "skipped a record of unknown opcode " + Hex(r.opcode, 2) + " (" +
                                N(r.content.size()) + " bytes) at byte " + N(r.offset) +
                                " in the summary");
          } else {
            Issue(r.offset, std::string("skipped a ") + OpcodeName(r.opcode) + " record at byte " +
                                N(r.offset) + ", which does not belong in the summary");
          }
      }
    }
    std::sort(chunks_.begin(), chunks_.end(),
              [](const ChunkInfo& a, const ChunkInfo& b) { return a.offset < b.offset; });
    if (!have_statistics) {
      Issue(base, "the summary at byte " + N(base) +
                      " has no Statistics record; message counts are not known");
      stats_.schema_count = static_cast<uint16_t>(std::min<size_t>(schemas_.size(), 0xFFFF));
      stats_.channel_count = static_cast<uint32_t>(channels_.size());
      stats_.chunk_count = static_cast<uint32_t>(chunks_.size());
    }
  }

  void CrcRange(Crc32& crc, uint64_t begin, uint64_t end) {
    std::vector<uint8_t> buf;
    for (uint64_t at = begin; at < end; at += kCrcBlock) {
      crc.Update(View(at, std::min(kCrcBlock, end - at), buf));
    }
  }

  // Reads the data section record by record, for a file without a usable summary.
  // Every chunk is decoded (its CRC checked) to learn the schemas and channels it
  // defines; messages are not kept, only where each chunk is.
  void Scan() {
    const uint64_t size = src_->size();
    std::vector<uint8_t> buf;
    Crc32 crc;
    CrcRange(crc, 0, std::min(data_start_, size));
    uint64_t at = data_start_;
    while (at < size) {
      const uint64_t left = size - at;
      if (left < kRecordPrefix) {
        Issue(at, "truncated at byte " + N(at) + ": " + N(left) +
                      " trailing bytes, too few for a record header (9); read up to byte " + N(at));
        break;
      }
      Decoder pre(View(at, kRecordPrefix, buf), at);
      const uint8_t opcode = pre.U8("opcode");
      const uint64_t length = pre.U64("length");
      if (length > left - kRecordPrefix) {
        Issue(at, "truncated at byte " + N(at) + ": the " + OpcodeName(opcode) +
                      " record there (opcode " + Hex(opcode, 2) + ") claims " + N(length) +
                      " bytes, but the file ends " + N(left - kRecordPrefix) +
                      " bytes after its header; read up to byte " + N(at));
        break;
      }
      const uint64_t total = kRecordPrefix + length;
      bool end = false;
      switch (opcode) {
        case kChunk:
        case kMessage:
        case kSchema:
        case kChannel:
        case kDataEnd: {
          const auto bytes = View(at, total, buf);
          const Record r{opcode, at, bytes.subspan(kRecordPrefix)};
          if (opcode == kDataEnd) {
            end = true;
            CheckDataEnd(r, crc.Value());
            break;
          }
          crc.Update(bytes);
          try {
            if (opcode == kChunk) {
              ScanChunk(r);
            } else if (opcode == kMessage) {
              const MessageFields m = ParseMessage(r);
              Count(m);
              blocks_.push_back({at, total, m.log_time, m.log_time, false, {}});
            } else if (opcode == kSchema) {
              Define(ParseSchema(r));
            } else {
              Define(ParseChannel(r));
            }
          } catch (const FormatError& e) {
            Issue(e.offset(), std::string("bad ") + OpcodeName(opcode) + " record at byte " +
                                  N(at) + ": " + e.what() + "; skipped");
          }
          break;
        }
        case kFooter:
          end = true;
          break;
        default:
          CrcRange(crc, at, at + total);
          if (opcode == kMetadata) ++stats_.metadata_count;
          if (opcode == kAttachment) ++stats_.attachment_count;
          if (opcode == kHeader) {
            Issue(at, "a second Header record at byte " + N(at) + "; skipped");
          } else if (OpcodeName(opcode) == std::string("unknown")) {
            Issue(at, "skipped a record of unknown opcode " + Hex(opcode, 2) + " (" + N(length) +
                          " bytes) at byte " + N(at));
          }
      }
      if (end) break;
      at += total;
    }
    stats_.schema_count = static_cast<uint16_t>(std::min<size_t>(schemas_.size(), 0xFFFF));
    stats_.channel_count = static_cast<uint32_t>(channels_.size());
    stats_.chunk_count = static_cast<uint32_t>(chunks_.size());
  }

  void CheckDataEnd(const Record& r, uint32_t computed) {
    Decoder d(r.content, r.offset + kRecordPrefix);
    try {
      const uint32_t expected = d.U32("DataEnd.data_section_crc");
      if (expected != 0 && expected != computed) {
        Issue(r.offset, "data section CRC mismatch: the bytes before byte " + N(r.offset) +
                            " have CRC " + Hex(computed) + ", the DataEnd record at byte " +
                            N(r.offset) + " says " + Hex(expected));
      }
    } catch (const FormatError& e) {
      Issue(e.offset(), std::string("bad DataEnd record: ") + e.what());
    }
  }

  void Define(Schema s) {
    const uint16_t id = s.id;
    schemas_.try_emplace(id, std::move(s));
  }
  void Define(Channel c) {
    const uint16_t id = c.id;
    channels_.try_emplace(id, std::move(c));
  }

  void Count(const MessageFields& m) {
    if (stats_.message_count == 0) {
      stats_.message_start_time = m.log_time;
      stats_.message_end_time = m.log_time;
    }
    ++stats_.message_count;
    stats_.message_start_time = std::min(stats_.message_start_time, m.log_time);
    stats_.message_end_time = std::max(stats_.message_end_time, m.log_time);
    ++stats_.channel_message_counts[m.channel_id];
  }

  // The fields of a Chunk record and its records, decompressed and CRC-checked.
  // Throws FormatError (offset = the chunk's) on any failure.
  std::span<const uint8_t> DecodeChunk(const Record& r, ChunkInfo& info,
                                       std::vector<uint8_t>& out) {
    Decoder d(r.content, r.offset + kRecordPrefix);
    info.offset = r.offset;
    info.length = kRecordPrefix + r.content.size();
    info.message_start_time = d.U64("Chunk.message_start_time");
    info.message_end_time = d.U64("Chunk.message_end_time");
    info.uncompressed_size = d.U64("Chunk.uncompressed_size");
    const uint32_t expected_crc = d.U32("Chunk.uncompressed_crc");
    info.compression = d.String("Chunk.compression");
    const auto compressed = d.Bytes64("Chunk.records");
    info.compressed_size = compressed.size();
    std::span<const uint8_t> records = compressed;
    if (!info.compression.empty() || compressed.size() != info.uncompressed_size) {
      const std::string error =
          Decompress(info.compression, compressed, info.uncompressed_size, out);
      if (!error.empty()) {
        throw FormatError("chunk at byte " + N(r.offset) + " cannot be decompressed: " + error,
                          r.offset);
      }
      records = out;
    }
    if (expected_crc != 0) {
      const uint32_t crc = ComputeCrc32(records);
      if (crc != expected_crc) {
        throw FormatError("chunk at byte " + N(r.offset) + ": CRC mismatch: its " +
                              N(records.size()) + " uncompressed bytes have CRC " + Hex(crc) +
                              ", the chunk says " + Hex(expected_crc),
                          r.offset);
      }
    }
    return records;
  }

  // Calls fn(record, pos) for each record of a decoded chunk; a malformed record ends
  // the walk with an issue, keeping what came before it.
  template <typename Fn>
  void ForEachInChunk(const ChunkInfo& info, std::span<const uint8_t> records, Fn&& fn) {
    Decoder d(records, 0);  // offsets relative to the uncompressed records
    try {
      while (d.remaining() > 0) {
        const Record r = NextRecord(d, "chunk");
        fn(r);
      }
    } catch (const FormatError& e) {
      if (!reported_.insert(info.offset).second) return;  // said when it was first read
      Issue(info.offset, "chunk at byte " + N(info.offset) + ", at offset " + N(e.offset()) +
                             " of its uncompressed records: " + e.what() +
                             "; the rest of the chunk is skipped");
    }
  }

  void ScanChunk(const Record& r) {
    ChunkInfo info;
    std::vector<uint8_t> out;
    std::span<const uint8_t> records;
    try {
      records = DecodeChunk(r, info, out);
    } catch (const FormatError& e) {
      Issue(r.offset, std::string(e.what()) + "; chunk skipped");
      return;
    }
    Block b{r.offset, info.length, 0, 0, true, {}};
    bool any = false;
    ForEachInChunk(info, records, [&](const Record& inner) {
      switch (inner.opcode) {
        case kSchema:
          Define(ParseSchema(inner));
          break;
        case kChannel:
          Define(ParseChannel(inner));
          break;
        case kMessage: {
          const MessageFields m = ParseMessage(inner);
          Count(m);
          b.start_time = any ? std::min(b.start_time, m.log_time) : m.log_time;
          b.end_time = any ? std::max(b.end_time, m.log_time) : m.log_time;
          any = true;
          break;
        }
        default:
          if (OpcodeName(inner.opcode) == std::string("unknown")) {
            Issue(r.offset, "skipped a record of unknown opcode " + Hex(inner.opcode, 2) +
                                " at offset " + N(inner.offset) + " of the chunk at byte " +
                                N(r.offset));
          }
      }
    });
    chunks_.push_back(info);
    if (any) blocks_.push_back(std::move(b));
  }

  // Reads a block and keeps its messages that pass the filters, sorted by log time
  // (stable: file order among equal times). Null when the block cannot be read.
  template <typename Wanted>
  std::unique_ptr<Loaded> Load(const Block& block, const ReadOptions& options, Wanted& wanted) {
    std::unique_ptr<Loaded> loaded;
    if (spare_.empty()) {
      loaded = std::make_unique<Loaded>();
    } else {  // reuse the buffers of a finished block: no fresh pages to fault in
      loaded = std::move(spare_.back());
      spare_.pop_back();
      loaded->entries.clear();
      loaded->next = 0;
    }
    loaded->order = block.offset;
    auto keep = [&](const MessageFields& m, uint64_t pos) {
      if (m.log_time < options.start_time || m.log_time >= options.end_time) return;
      if (!wanted(m.channel_id)) return;
      loaded->entries.push_back({m.log_time, pos, m});
    };
    const auto bytes = View(block.offset, block.length, loaded->raw);
    const Record r{bytes.empty() ? uint8_t{0} : bytes[0], block.offset,
                   bytes.subspan(std::min<uint64_t>(kRecordPrefix, bytes.size()))};
    try {
      if (!block.chunk) {
        keep(ParseMessage(r), 0);
        return loaded;
      }
      if (r.opcode != kChunk) {
        throw FormatError("the chunk index points to byte " + N(block.offset) + ", which holds a " +
                              OpcodeName(r.opcode) + " record (opcode " + Hex(r.opcode, 2) +
                              "), not a Chunk",
                          block.offset);
      }
      Decoder pre(bytes, block.offset);
      pre.U8("opcode");
      if (pre.U64("length") != block.length - kRecordPrefix) {
        throw FormatError("the Chunk record at byte " + N(block.offset) +
                              " is not as long as the chunk index says (" + N(block.length) +
                              " bytes)",
                          block.offset);
      }
      ChunkInfo info;
      const auto records = DecodeChunk(r, info, loaded->decompressed);
      ForEachInChunk(info, records, [&](const Record& inner) {
        switch (inner.opcode) {
          case kSchema:
            Define(ParseSchema(inner));
            break;
          case kChannel:
            Define(ParseChannel(inner));
            break;
          case kMessage:
            keep(ParseMessage(inner), inner.offset);
            break;
          default:
            break;  // unknown records were noted by the scan or are harmless
        }
      });
    } catch (const FormatError& e) {
      if (reported_.insert(block.offset).second) {
        Issue(block.offset, std::string(e.what()) + "; chunk skipped");
      }
      complete_ = false;
      return nullptr;
    }
    std::stable_sort(loaded->entries.begin(), loaded->entries.end(),
                     [](const Entry& a, const Entry& b) { return a.log_time < b.log_time; });
    return loaded;
  }

  // Hands one message to fn; true when fn asks to stop.
  bool Deliver(const Entry& e, uint64_t block, const std::function<bool(const MessageView&)>& fn,
               uint64_t& delivered) {
    const auto c = channels_.find(e.fields.channel_id);
    if (c == channels_.end()) {
      if (unknown_channels_.insert(e.fields.channel_id).second) {
        Issue(block, "messages on channel " + N(e.fields.channel_id) +
                         " (first in the record at byte " + N(block) +
                         ") have no Channel record; skipped");
      }
      return false;
    }
    MessageView view;
    view.channel = &c->second;
    if (c->second.schema_id != 0) {
      const auto s = schemas_.find(c->second.schema_id);
      if (s != schemas_.end()) view.schema = &s->second;
    }
    view.sequence = e.fields.sequence;
    view.log_time = e.fields.log_time;
    view.publish_time = e.fields.publish_time;
    view.data = e.fields.data;
    ++delivered;
    return !fn(view);
  }

  std::unique_ptr<Source> src_;
  std::string name_;
  OpenOptions options_;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::string profile_;
  std::string library_;
  Statistics stats_;
  bool complete_ = false;
  std::vector<ReadIssue> issues_;
  std::vector<ChunkInfo> chunks_;
  std::vector<Block> blocks_;
  uint64_t data_start_ = 0;  // first byte after the Header record
  uint64_t data_end_ = 0;    // the DataEnd record (when the summary was read)
  uint32_t data_crc_ = 0;
  std::vector<std::unique_ptr<Loaded>> spare_;  // finished blocks, buffers kept for reuse
  std::set<uint64_t> reported_;                 // blocks whose failure is in issues_
  std::set<uint16_t> unknown_channels_;         // channel ids whose absence is in issues_
};

McapReader::McapReader(const std::filesystem::path& file) : McapReader(file, OpenOptions{}) {}

McapReader::McapReader(const std::filesystem::path& file, const OpenOptions& options)
    : impl_(std::make_unique<Impl>(std::make_unique<FileSource>(file), file.string(), options)) {}

McapReader::McapReader(std::span<const uint8_t> bytes, const std::string& name,
                       const OpenOptions& options)
    : impl_(std::make_unique<Impl>(std::make_unique<MemorySource>(bytes), name, options)) {}

McapReader::~McapReader() = default;

const std::map<uint16_t, Schema>& McapReader::schemas() const { return impl_->schemas(); }
const std::map<uint16_t, Channel>& McapReader::channels() const { return impl_->channels(); }
const std::string& McapReader::profile() const { return impl_->profile(); }
const std::string& McapReader::library() const { return impl_->library(); }
const Statistics& McapReader::statistics() const { return impl_->statistics(); }
bool McapReader::complete() const { return impl_->complete(); }
const std::vector<ReadIssue>& McapReader::issues() const { return impl_->issues(); }
const std::vector<ChunkInfo>& McapReader::chunks() const { return impl_->chunks(); }

uint64_t McapReader::ReadMessages(const ReadOptions& options,
                                  const std::function<bool(const MessageView&)>& fn) {
  return impl_->ReadMessages(options, fn);
}

}  // namespace navgraph::log
