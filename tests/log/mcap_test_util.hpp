#pragma once

// Helpers shared by the MCAP tests: temporary files, byte surgery on images, and a
// reader that collects every delivered message.

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "navgraph/log/mcap.hpp"

namespace navgraph::log::testing {

using Bytes = std::vector<uint8_t>;

// A fresh directory removed at destruction.
class TempDir {
 public:
  TempDir() {
    path_ = std::filesystem::temp_directory_path() /
            ("navgraph_mcap_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  static inline int counter_ = 0;
  std::filesystem::path path_;
};

inline Bytes ReadBytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void WriteBytes(const std::filesystem::path& file, const Bytes& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

inline uint64_t GetLe(const Bytes& b, size_t at, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= uint64_t{b.at(at + i)} << (8 * i);
  return v;
}

inline void PutLe(Bytes& b, size_t at, uint64_t v, int n) {
  for (int i = 0; i < n; ++i) b.at(at + i) = static_cast<uint8_t>(v >> (8 * i));
}

// Where the footer says the summary starts, and where the footer itself is.
inline uint64_t FooterOffset(const Bytes& b) { return b.size() - 8 - 29; }
inline uint64_t SummaryStart(const Bytes& b) { return GetLe(b, FooterOffset(b) + 9, 8); }

inline std::span<const uint8_t> AsBytes(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

// A message as written or as read back.
struct Msg {
  std::string topic;
  uint32_t sequence = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  std::string data;
  std::string schema;  // name, "" when none
  bool operator==(const Msg&) const = default;
};

inline std::vector<Msg> ReadAll(McapReader& reader, const ReadOptions& options = {}) {
  std::vector<Msg> out;
  reader.ReadMessages(options, [&](const MessageView& m) {
    out.push_back({m.channel->topic, m.sequence, m.log_time, m.publish_time,
                   std::string(m.data.begin(), m.data.end()), m.schema ? m.schema->name : ""});
    return true;
  });
  return out;
}

}  // namespace navgraph::log::testing
