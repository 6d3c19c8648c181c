#include "nmea/sentence.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <vector>

#include "stream/checked_line.hpp"

namespace navgraph::nmea {
namespace {

// A sentence-level failure; caught in ParseSentence and returned as the error text.
struct Reject {
  std::string message;
};

std::string Quote(std::string_view s) { return "'" + std::string(s) + "'"; }

// Field access by the 1-based field number used in the NMEA tables (0 is the address).
class Fields {
 public:
  Fields(std::string type, std::vector<std::string_view> f)
      : type_(std::move(type)), f_(std::move(f)) {}
  std::string_view operator[](size_t i) const { return i < f_.size() ? f_[i] : ""; }
  size_t count() const { return f_.size() - 1; }

  [[noreturn]] void Fail(size_t i, const std::string& name, const std::string& why) const {
    throw Reject{type_ + " field " + std::to_string(i) + " (" + name + ") " + Quote((*this)[i]) +
                 ": " + why};
  }

  std::optional<double> Number(size_t i, const std::string& name) const {
    const std::string_view s = (*this)[i];
    if (s.empty()) return std::nullopt;
    double v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) {
      Fail(i, name, "not a number");
    }
    return v;
  }

  std::optional<int> Integer(size_t i, const std::string& name, int lo, int hi) const {
    const std::string_view s = (*this)[i];
    if (s.empty()) return std::nullopt;
    int v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size()) Fail(i, name, "not an integer");
    if (v < lo || v > hi) {
      Fail(i, name, "out of range " + std::to_string(lo) + ".." + std::to_string(hi));
    }
    return v;
  }

  // hhmmss[.s...] -> ms of day. Second 60 is a leap second.
  std::optional<int32_t> Time(size_t i) const {
    const std::string_view s = (*this)[i];
    if (s.empty()) return std::nullopt;
    if (s.size() < 6) Fail(i, "UTC time", "expected hhmmss[.ss]");
    for (size_t k = 0; k < 6; ++k) {
      if (s[k] < '0' || s[k] > '9') Fail(i, "UTC time", "expected hhmmss[.ss]");
    }
    const int hh = (s[0] - '0') * 10 + (s[1] - '0');
    const int mm = (s[2] - '0') * 10 + (s[3] - '0');
    double ss = 0;
    const auto [end, ec] = std::from_chars(s.data() + 4, s.data() + s.size(), ss);
    if (ec != std::errc() || end != s.data() + s.size()) {
      Fail(i, "UTC time", "expected hhmmss[.ss]");
    }
    if (hh > 23 || mm > 59 || ss >= 61.0) Fail(i, "UTC time", "not a time of day");
    return static_cast<int32_t>((hh * 3600 + mm * 60) * 1000 + std::llround(ss * 1000.0));
  }

  // ddmmyy -> days since 1970-01-01. Two-digit years: 80..99 are 1980..1999 (GPS began
  // in 1980), 00..79 are 2000..2079.
  std::optional<int32_t> Date(size_t i) const {
    const std::string_view s = (*this)[i];
    if (s.empty()) return std::nullopt;
    if (s.size() != 6) Fail(i, "date", "expected ddmmyy");
    for (char c : s) {
      if (c < '0' || c > '9') Fail(i, "date", "expected ddmmyy");
    }
    const unsigned dd = (s[0] - '0') * 10 + (s[1] - '0');
    const unsigned mm = (s[2] - '0') * 10 + (s[3] - '0');
    const int yy = (s[4] - '0') * 10 + (s[5] - '0');
    const int year = yy >= 80 ? 1900 + yy : 2000 + yy;
    static constexpr unsigned kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
    const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    if (mm < 1 || mm > 12 || dd < 1 || dd > kDays[mm - 1] + (mm == 2 && leap ? 1 : 0)) {
      Fail(i, "date", "not a calendar date");
    }
    return DaysFromCivil(year, mm, dd);
  }

  // (d)ddmm.mmmm and its hemisphere field -> signed degrees. Both empty = no position.
  std::optional<double> Angle(size_t i, bool latitude) const {
    const std::string name = latitude ? "latitude" : "longitude";
    const std::string_view s = (*this)[i];
    const std::string_view h = (*this)[i + 1];
    if (s.empty() && h.empty()) return std::nullopt;
    if (s.empty()) Fail(i, name, "empty while its hemisphere is given");
    const char positive = latitude ? 'N' : 'E';
    const char negative = latitude ? 'S' : 'W';
    if (h.size() != 1 || (h[0] != positive && h[0] != negative)) {
      Fail(i + 1, name + " hemisphere", std::string("expected ") + positive + " or " + negative);
    }
    const size_t dot = s.find('.');
    const size_t int_digits = dot == std::string_view::npos ? s.size() : dot;
    // Two minute digits before the point, the degrees before them (2 or 3 digits).
    if (int_digits < 3 || int_digits > (latitude ? 4u : 5u) || s[0] == '-') {
      Fail(i, name, latitude ? "expected ddmm.mmmm" : "expected dddmm.mmmm");
    }
    const std::optional<double> value = Number(i, name);
    const double degrees = std::floor(*value / 100.0);
    const double minutes = *value - degrees * 100.0;
    const double max = latitude ? 90.0 : 180.0;
    if (minutes >= 60.0) Fail(i, name, "minutes >= 60");
    const double result = degrees + minutes / 60.0;
    if (result > max) Fail(i, name, "beyond " + std::to_string(static_cast<int>(max)) + " deg");
    return h[0] == negative ? -result : result;
  }

 private:
  std::string type_;
  std::vector<std::string_view> f_;
};

Gga ParseGga(const Fields& f) {
  // 14 fields after the address; older receivers send the last two empty, never absent.
  if (f.count() < 14) {
    throw Reject{"GGA has " + std::to_string(f.count()) + " fields, expected 14 (truncated?)"};
  }
  Gga g;
  g.time_ms = f.Time(1);
  g.latitude = f.Angle(2, true);
  g.longitude = f.Angle(4, false);
  if (g.latitude.has_value() != g.longitude.has_value()) {
    throw Reject{"GGA gives only one of latitude and longitude"};
  }
  g.quality = f.Integer(6, "fix quality", 0, 9).value_or(0);
  g.satellites = f.Integer(7, "satellites", 0, 255);
  g.hdop = f.Number(8, "HDOP");
  if (g.hdop && *g.hdop < 0) f.Fail(8, "HDOP", "negative");
  g.altitude_msl = f.Number(9, "altitude");
  g.geoid_separation = f.Number(11, "geoid separation");
  if (g.altitude_msl && std::abs(*g.altitude_msl) > 1e6) f.Fail(9, "altitude", "beyond 1000 km");
  if (g.geoid_separation && std::abs(*g.geoid_separation) > 1000) {
    f.Fail(11, "geoid separation", "beyond 1000 m");
  }
  return g;
}

Rmc ParseRmc(const Fields& f) {
  if (f.count() < 11) {
    throw Reject{"RMC has " + std::to_string(f.count()) +
                 " fields, expected 11 or more (truncated?)"};
  }
  Rmc r;
  r.time_ms = f.Time(1);
  const std::string_view status = f[2];
  if (status != "A" && status != "V") f.Fail(2, "status", "expected A or V");
  r.active = status == "A";
  r.latitude = f.Angle(3, true);
  r.longitude = f.Angle(5, false);
  if (r.latitude.has_value() != r.longitude.has_value()) {
    throw Reject{"RMC gives only one of latitude and longitude"};
  }
  if (const auto knots = f.Number(7, "speed")) {
    if (*knots < 0) f.Fail(7, "speed", "negative");
    r.speed_mps = *knots * kKnotToMps;
  }
  r.course_deg = f.Number(8, "course");
  if (r.course_deg && (*r.course_deg < 0 || *r.course_deg > 360)) {
    f.Fail(8, "course", "not in 0..360 deg");
  }
  r.date_days = f.Date(9);
  if (f.count() >= 12 && !f[12].empty()) r.mode = f[12][0];
  return r;
}

}  // namespace

uint8_t Checksum(std::string_view body) { return stream::XorChecksum(body); }

int32_t DaysFromCivil(int year, unsigned month, unsigned day) {
  year -= month <= 2;
  const int era = (year >= 0 ? year : year - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(year - era * 400);
  const unsigned doy = (153 * (month > 2 ? month - 3 : month + 9) + 2) / 5 + day - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<int>(doe) - 719468;
}

ParseOutcome ParseSentence(std::string_view line, const ParserConfig& config) {
  ParseOutcome out;
  try {
    const stream::Unwrapped framed =
        stream::UnwrapChecked(line, config.require_checksum, "an NMEA sentence", "sentence");
    if (!framed.ok()) throw Reject{framed.error};
    const std::string_view body = framed.body;
    std::vector<std::string_view> fields = stream::SplitFields(body);
    const std::string_view address = fields[0];
    Sentence s;
    if (address.size() >= 2 && address[0] == 'P') {
      s.talker = "P";  // proprietary: $P + manufacturer code + type
      s.type = std::string(address.substr(1));
    } else if (address.size() == 5) {
      s.talker = std::string(address.substr(0, 2));
      s.type = std::string(address.substr(2));
    } else {
      throw Reject{"address field " + Quote(address) + " is not talker + 3-letter type"};
    }
    for (char c : address) {
      if (!(c >= 'A' && c <= 'Z') && !(c >= '0' && c <= '9')) {
        throw Reject{"address field " + Quote(address) + " holds a character other than A-Z 0-9"};
      }
    }
    if (s.talker != "P" && s.type == "GGA") {
      s.kind = SentenceKind::kGga;
      s.gga = ParseGga(Fields("GGA", std::move(fields)));
    } else if (s.talker != "P" && s.type == "RMC") {
      s.kind = SentenceKind::kRmc;
      s.rmc = ParseRmc(Fields("RMC", std::move(fields)));
    }
    out.sentence = std::move(s);
  } catch (const Reject& r) {
    out.error = r.message;
  }
  return out;
}

}  // namespace navgraph::nmea
