#pragma once

// Helpers shared by the line-protocol source nodes, free of the engine: pacing a log's
// replay by its stamps, and keeping the first few rejected lines for a summary.

#include <chrono>
#include <cstdint>
#include <stop_token>
#include <string>
#include <vector>

namespace navgraph::stream {

// Sleeps so that stamps are emitted at `speed` x their own rate (speed > 0). The first
// stamp sets the origin; a stamp going back does not wait. Thread-compatible.
class Pacer {
 public:
  explicit Pacer(double speed) : speed_(speed) {}
  // Returns when the wall clock reaches the stamp's due time or stop is requested.
  void Wait(int64_t stamp_ns, const std::stop_token& stop);

 private:
  double speed_;
  bool started_ = false;
  std::chrono::steady_clock::time_point start_;
  int64_t first_stamp_ns_ = 0;
};

// Counts rejected lines and keeps the first `keep` of them as "NAME:LINE: message".
class IssueLog {
 public:
  explicit IssueLog(std::string source_name, size_t keep = 5)
      : name_(std::move(source_name)), keep_(keep) {}
  void Add(uint64_t line_number, const std::string& message);
  uint64_t count() const { return count_; }
  const std::vector<std::string>& first() const { return first_; }
  // "N rejected lines, first: ..." on several lines, or "" if none.
  std::string Summary() const;

 private:
  std::string name_;
  size_t keep_;
  uint64_t count_ = 0;
  std::vector<std::string> first_;
};

}  // namespace navgraph::stream
