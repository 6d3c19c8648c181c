#pragma once

// NMEA 0183 lines -> msgs::GnssFix: the sentence parser (sentence.hpp) plus an epoch
// assembler that merges the GGA and the RMC of one fix into one message.
//
// Merging. A receiver reports each epoch with several sentences carrying the same UTC
// time field; GGA brings quality, satellites, HDOP and altitude, RMC brings speed,
// course and the date. The decoder collects the GGA and RMC of one time of day and
// emits the fix when it holds every kind this stream has sent so far (so a GGA-only
// stream emits on each GGA, with no added latency), or when a sentence of another
// epoch arrives, or at Flush. A sentence of the epoch just emitted (possible only for
// the first epoch, before the decoder has seen both kinds) only updates the date and is
// counted in DecoderStats::late. A sentence with an empty time field is a fix of its own.
//
// Fix fields. Position, status, HDOP, satellites and altitude come from GGA when the
// epoch has one, else position and status from RMC. altitude is ellipsoidal (WGS84):
// GGA's MSL altitude plus its geoid separation N (h = H + N); an empty N counts as 0.
// Status from GGA quality: 0, 6 (estimated), 7 (manual), 8 (simulator) -> kNoFix;
// 1, 3 (PPS) -> kFix; 2, 5 (RTK float), 9 (SBAS) -> kDifferential; 4 (RTK fixed) -> kRtk.
// From RMC alone: V or mode N -> kNoFix, mode D -> kDifferential, mode R -> kRtk, else
// kFix. Unknown values are NaN: latitude/longitude of a no-fix, altitude and hdop of an
// RMC-only fix, satellites 0. Velocity (speed, course) from an RMC with status A and both
// fields present.
//
// Stamps (DecoderConfig::stamp). kSensor: UTC from the sentence time and the date of
// the RMC of the epoch, or of the latest RMC (a time of day more than 12 h before that
// RMC's is taken as the next day); until the stream has given a date the fix is stamped
// with the host receive time and counted in DecoderStats::receive_stamps. kReceive: the
// host receive time of the epoch's first sentence, always.
//
// Errors. A rejected line returns an Issue with its line number and the reason; nothing
// of it is used and the decoder goes on with the next line.
//
// Thread-compatible.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "navgraph/msgs/messages.hpp"
#include "nmea/sentence.hpp"

namespace navgraph::nmea {

enum class StampSource { kSensor, kReceive };

struct DecoderConfig {
  bool require_checksum = true;              // reject sentences without "*hh"
  StampSource stamp = StampSource::kSensor;  // see the header comment
  std::string frame_id = "gnss";             // header.frame_id of the fixes
};

struct Issue {
  uint64_t line = 0;  // 1-based line number in the stream
  std::string message;
};

struct DecoderStats {
  uint64_t lines = 0;           // lines fed
  uint64_t gga = 0;             // GGA sentences used
  uint64_t rmc = 0;             // RMC sentences used
  uint64_t rejected = 0;        // lines rejected with an Issue
  uint64_t late = 0;            // GGA/RMC of an epoch already emitted, or a duplicate
  uint64_t fixes = 0;           // fixes emitted
  uint64_t no_fix = 0;          // of which status kNoFix
  uint64_t receive_stamps = 0;  // of which stamped with the receive time for lack of a date
  std::map<std::string, uint64_t> skipped;  // other sentences by type ("GSV", "PGRME")
};

class Decoder {
 public:
  explicit Decoder(DecoderConfig config = {});

  // Feeds one line (terminator removed). Fixes it completes are appended to `out`.
  // Returns the issue if the line was rejected.
  std::optional<Issue> Feed(std::string_view text, uint64_t line_number, int64_t receive_ns,
                            std::vector<msgs::GnssFix>& out);

  // Emits the epoch still being collected (end of stream).
  void Flush(std::vector<msgs::GnssFix>& out);

  const DecoderStats& stats() const { return stats_; }

 private:
  struct Epoch {
    std::optional<int32_t> time_ms;
    int64_t receive_ns = 0;
    std::optional<Gga> gga;
    std::optional<Rmc> rmc;
  };

  void Emit(const Epoch& epoch, std::vector<msgs::GnssFix>& out);
  std::optional<int64_t> UtcNs(const Epoch& epoch) const;

  DecoderConfig config_;
  ParserConfig parser_;
  DecoderStats stats_;
  std::optional<Epoch> pending_;
  std::optional<int32_t> last_emitted_ms_;
  bool seen_gga_ = false;
  bool seen_rmc_ = false;
  std::optional<int32_t> date_days_;  // of the latest RMC with a date
  int32_t date_time_ms_ = 0;          // that RMC's time of day
  uint64_t seq_ = 0;
};

}  // namespace navgraph::nmea
