#pragma once

// NMEA 0183 sentences, one at a time: framing and checksum, and the two that carry a
// position fix, GGA (Global Positioning System Fix Data) and RMC (Recommended Minimum
// Specific GNSS Data), from any talker (GP, GL, GA, GB, GN, ...). Other well-formed
// sentences (GSA, GSV, VTG, GLL, ZDA, TXT, proprietary $P...) are recognised and
// reported as kOther so that a caller can skip and count them.
//
// Framing (NMEA 0183 v4.11 sec. 5.3): "$" address "," fields "*" hh, where hh is the
// XOR of every byte between "$" and "*" in two hex digits; the line terminator is
// already removed. Field layouts follow NMEA 0183 and gpsd's "NMEA Revealed":
//
//   GGA: time, lat, N|S, lon, E|W, quality, satellites, hdop, altitude, M,
//        geoid separation, M, age of differential data, reference station id
//   RMC: time, status A|V, lat, N|S, lon, E|W, speed [knots], course [deg true], date
//        ddmmyy, magnetic variation, E|W [, mode indicator (2.3+) [, nav status (4.1+)]]
//
// Empty fields are valid NMEA ("no data") and come back as empty optionals; a field that
// is present but malformed or out of range is an error that rejects the sentence.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace navgraph::nmea {

struct ParserConfig {
  bool require_checksum = true;  // a sentence without "*hh" is an error; false accepts it
};

struct Gga {
  std::optional<int32_t> time_ms;      // UTC time of day [ms since 00:00]
  std::optional<double> latitude;      // [deg], north positive
  std::optional<double> longitude;     // [deg], east positive
  int quality = 0;                     // 0 invalid, 1 GPS, 2 DGPS, 3 PPS, 4 RTK fixed, 5 RTK float,
                                       // 6 estimated (dead reckoning), 7 manual, 8 simulation
  std::optional<int> satellites;       // in use
  std::optional<double> hdop;          // horizontal dilution of precision
  std::optional<double> altitude_msl;  // antenna altitude above mean sea level [m]
  std::optional<double> geoid_separation;  // ellipsoid height of the geoid (N) [m]
};

struct Rmc {
  std::optional<int32_t> time_ms;  // UTC time of day [ms since 00:00]
  bool active = false;             // status A (valid) rather than V (void)
  std::optional<double> latitude;
  std::optional<double> longitude;
  std::optional<double> speed_mps;   // over ground, converted from knots [m/s]
  std::optional<double> course_deg;  // over ground, true, clockwise from north [deg]
  std::optional<int32_t> date_days;  // UTC date as days since 1970-01-01
  char mode = 0;                     // NMEA 2.3+ mode indicator (A D E F M N P R S), 0 if absent
};

enum class SentenceKind { kGga, kRmc, kOther };

struct Sentence {
  std::string talker;  // "GP", "GN", ...; "P" for proprietary sentences
  std::string type;    // "GGA", "RMC", "GSV", ...
  SentenceKind kind = SentenceKind::kOther;
  Gga gga;  // kGga
  Rmc rmc;  // kRmc
};

// Either a sentence or an error message (without a line number: the caller knows it).
struct ParseOutcome {
  std::optional<Sentence> sentence;
  std::string error;
};

ParseOutcome ParseSentence(std::string_view line, const ParserConfig& config = {});

// XOR of the bytes of `body` (the text between "$" and "*").
uint8_t Checksum(std::string_view body);

// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
int32_t DaysFromCivil(int year, unsigned month, unsigned day);

inline constexpr double kKnotToMps = 1852.0 / 3600.0;  // 1 knot = 1 nautical mile per hour

}  // namespace navgraph::nmea
