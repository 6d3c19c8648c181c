#include "stream/replay.hpp"

#include <algorithm>
#include <thread>

namespace navgraph::stream {

void Pacer::Wait(int64_t stamp_ns, const std::stop_token& stop) {
  using Clock = std::chrono::steady_clock;
  if (!started_) {
    started_ = true;
    start_ = Clock::now();
    first_stamp_ns_ = stamp_ns;
    return;
  }
  const auto offset = std::chrono::duration<double>(
      static_cast<double>(stamp_ns - first_stamp_ns_) * 1e-9 / speed_);
  const auto due = start_ + std::chrono::duration_cast<Clock::duration>(offset);
  // Short sleeps so that a stop request is seen within 20 ms.
  while (!stop.stop_requested() && Clock::now() < due) {
    std::this_thread::sleep_for(
        std::min<Clock::duration>(due - Clock::now(), std::chrono::milliseconds(20)));
  }
}

void IssueLog::Add(uint64_t line_number, const std::string& message) {
  ++count_;
  if (first_.size() < keep_)
    first_.push_back(name_ + ":" + std::to_string(line_number) + ": " + message);
}

std::string IssueLog::Summary() const {
  if (count_ == 0) return "";
  std::string s = std::to_string(count_) + " rejected line" + (count_ == 1 ? "" : "s");
  s += count_ > first_.size() ? ", the first " + std::to_string(first_.size()) + ":" : ":";
  for (const auto& m : first_) s += "\n  " + m;
  return s;
}

}  // namespace navgraph::stream
