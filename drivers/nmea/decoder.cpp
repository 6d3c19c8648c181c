#include "nmea/decoder.hpp"

#include <cmath>
#include <limits>
#include <utility>

namespace navgraph::nmea {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int32_t kDayMs = 86'400'000;

msgs::GnssFix::Status FromQuality(int quality) {
  using S = msgs::GnssFix::Status;
  switch (quality) {
    case 1:
    case 3:
      return S::kFix;
    case 2:
    case 5:
    case 9:
      return S::kDifferential;
    case 4:
      return S::kRtk;
    default:
      return S::kNoFix;
  }
}

msgs::GnssFix::Status FromRmc(const Rmc& r) {
  using S = msgs::GnssFix::Status;
  if (!r.active || r.mode == 'N') return S::kNoFix;
  if (r.mode == 'D') return S::kDifferential;
  if (r.mode == 'R') return S::kRtk;
  return S::kFix;
}

}  // namespace

Decoder::Decoder(DecoderConfig config) : config_(std::move(config)) {
  parser_.require_checksum = config_.require_checksum;
}

std::optional<Issue> Decoder::Feed(std::string_view text, uint64_t line_number, int64_t receive_ns,
                                   std::vector<msgs::GnssFix>& out) {
  ++stats_.lines;
  ParseOutcome parsed = ParseSentence(text, parser_);
  if (!parsed.sentence) {
    ++stats_.rejected;
    return Issue{line_number, std::move(parsed.error)};
  }
  const Sentence& s = *parsed.sentence;
  if (s.kind == SentenceKind::kOther) {
    ++stats_.skipped[s.talker == "P" ? "P" + s.type : s.type];
    return std::nullopt;
  }
  const bool is_gga = s.kind == SentenceKind::kGga;
  const std::optional<int32_t> time_ms = is_gga ? s.gga.time_ms : s.rmc.time_ms;
  if (is_gga) {
    ++stats_.gga;
    seen_gga_ = true;
  } else {
    ++stats_.rmc;
    seen_rmc_ = true;
    if (s.rmc.date_days && s.rmc.time_ms) {
      date_days_ = s.rmc.date_days;
      date_time_ms_ = *s.rmc.time_ms;
    }
  }

  if (!time_ms) {  // no epoch to merge by: a fix of its own
    if (pending_) Emit(*std::exchange(pending_, std::nullopt), out);
    Epoch alone{std::nullopt, receive_ns, {}, {}};
    if (is_gga) {
      alone.gga = s.gga;
    } else {
      alone.rmc = s.rmc;
    }
    Emit(alone, out);
    return std::nullopt;
  }
  if (pending_ && pending_->time_ms != time_ms) Emit(*std::exchange(pending_, std::nullopt), out);
  if (!pending_) {
    if (last_emitted_ms_ == time_ms) {
      ++stats_.late;
      return std::nullopt;
    }
    pending_ = Epoch{time_ms, receive_ns, {}, {}};
  }
  if ((is_gga && pending_->gga) || (!is_gga && pending_->rmc)) {
    ++stats_.late;  // the same kind twice in one epoch: keep the first
    return std::nullopt;
  }
  if (is_gga) {
    pending_->gga = s.gga;
  } else {
    pending_->rmc = s.rmc;
  }
  const bool complete = (pending_->gga || !seen_gga_) && (pending_->rmc || !seen_rmc_);
  if (complete) Emit(*std::exchange(pending_, std::nullopt), out);
  return std::nullopt;
}

void Decoder::Flush(std::vector<msgs::GnssFix>& out) {
  if (pending_) Emit(*std::exchange(pending_, std::nullopt), out);
}

std::optional<int64_t> Decoder::UtcNs(const Epoch& e) const {
  if (!e.time_ms) return std::nullopt;
  std::optional<int32_t> days;
  if (e.rmc && e.rmc->date_days) {
    days = e.rmc->date_days;
  } else if (date_days_) {
    days = *date_days_;
    // Midnight passed since that RMC (or, rarely, this line is from before it).
    if (*e.time_ms < date_time_ms_ - kDayMs / 2) ++*days;
    if (*e.time_ms > date_time_ms_ + kDayMs / 2) --*days;
  }
  if (!days) return std::nullopt;
  return (static_cast<int64_t>(*days) * kDayMs + *e.time_ms) * 1'000'000;
}

void Decoder::Emit(const Epoch& e, std::vector<msgs::GnssFix>& out) {
  msgs::GnssFix fix;
  fix.header.frame_id = config_.frame_id;
  fix.header.seq = seq_++;
  fix.latitude = kNaN;
  fix.longitude = kNaN;
  fix.altitude = kNaN;
  fix.hdop = kNaN;
  if (e.gga) {
    const Gga& g = *e.gga;
    fix.status = FromQuality(g.quality);
    if (g.latitude) {
      fix.latitude = *g.latitude;
      fix.longitude = *g.longitude;
    } else if (e.rmc && e.rmc->latitude) {
      fix.latitude = *e.rmc->latitude;
      fix.longitude = *e.rmc->longitude;
    }
    if (g.altitude_msl) fix.altitude = *g.altitude_msl + g.geoid_separation.value_or(0.0);
    if (g.hdop) fix.hdop = *g.hdop;
    fix.satellites = static_cast<uint8_t>(g.satellites.value_or(0));
  } else if (e.rmc) {
    fix.status = FromRmc(*e.rmc);
    if (e.rmc->latitude) {
      fix.latitude = *e.rmc->latitude;
      fix.longitude = *e.rmc->longitude;
    }
  }
  if (std::isnan(fix.latitude)) fix.status = msgs::GnssFix::Status::kNoFix;
  if (fix.status == msgs::GnssFix::Status::kNoFix) {
    // A position the receiver itself calls invalid is not passed on.
    fix.latitude = fix.longitude = fix.altitude = kNaN;
  }
  if (e.rmc && e.rmc->active && e.rmc->speed_mps && e.rmc->course_deg) {
    fix.has_velocity = true;
    fix.speed = *e.rmc->speed_mps;
    fix.course = *e.rmc->course_deg;
  }
  const std::optional<int64_t> utc =
      config_.stamp == StampSource::kSensor ? UtcNs(e) : std::nullopt;
  if (utc) {
    fix.header.stamp_ns = *utc;
  } else {
    fix.header.stamp_ns = e.receive_ns;
    if (config_.stamp == StampSource::kSensor) ++stats_.receive_stamps;
  }
  ++stats_.fixes;
  if (fix.status == msgs::GnssFix::Status::kNoFix) ++stats_.no_fix;
  last_emitted_ms_ = e.time_ms;
  out.push_back(std::move(fix));
}

}  // namespace navgraph::nmea
