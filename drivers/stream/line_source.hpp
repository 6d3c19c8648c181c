#pragma once

// Line-oriented byte streams behind one interface, so that a sensor driver reads its
// ASCII protocol (NMEA 0183, the odometry and IMU lines) the same way from a log file,
// a TCP connection or UDP datagrams. POSIX sockets; no other library.
//
// Behaviour common to every source:
//  - Lines end at "\n" or "\r\n"; empty lines are skipped (but counted in line numbers).
//  - A line longer than LineSourceConfig::max_line_bytes is dropped whole and counted
//    (LineSourceStats::overlong); memory per source is bounded by that limit plus one
//    read buffer.
//  - ReadLine waits at most `timeout`, so a caller can check a stop request in between.
//
// Per scheme (see url.hpp):
//  - file: read to the end; an unterminated last line is still a line. AtEnd() after it.
//  - tcp (client): connects (giving up a pending connect after connect_timeout_s), and
//    after a refused or timed-out connect or a closed connection retries
//    with exponential backoff from reconnect_min_s, doubling up to reconnect_max_s,
//    reset after a connection that delivered data. A partial line cut by a disconnect is
//    dropped (LineSourceStats::cut_lines). Never AtEnd().
//  - tcp-listen: binds at construction, serves one client at a time; others wait in the
//    listen backlog until the current one closes. Never AtEnd().
//  - udp: binds at construction; every datagram holds one or several lines, and its end
//    ends a line. A datagram larger than the receive buffer is dropped and counted.
//
// Thread-compatible: one thread reads a source.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stream/url.hpp"

namespace navgraph::stream {

struct Line {
  std::string text;          // without the line terminator
  int64_t receive_ns = 0;    // host clock (UTC, CLOCK_REALTIME) when the bytes were read [ns]
  uint64_t line_number = 0;  // 1-based, over the whole life of the source (all connections)
  uint64_t byte_offset = 0;  // of the line's first byte, over the whole life of the source
};

struct LineSourceConfig {
  size_t max_line_bytes = 4096;      // longer lines are dropped and counted [bytes]
  double reconnect_min_s = 0.1;      // tcp client: first retry delay [s]
  double reconnect_max_s = 5.0;      // tcp client: retry delay cap [s]
  double connect_timeout_s = 3.0;    // tcp client: a connect still pending is abandoned [s]
  int udp_receive_buffer = 1 << 20;  // SO_RCVBUF asked for udp sockets [bytes]; 0 = default
  // Connection events (connected, closed, refused, retry delay) for the operator's log;
  // called from ReadLine. May be empty.
  std::function<void(const std::string&)> on_event;
};

// A non-empty message names the field, its value and the violated constraint.
std::string Validate(const LineSourceConfig& config);

struct LineSourceStats {
  uint64_t lines = 0;                    // lines delivered by ReadLine
  uint64_t bytes = 0;                    // bytes read
  uint64_t overlong = 0;                 // lines dropped for exceeding max_line_bytes
  uint64_t cut_lines = 0;                // partial lines dropped because a connection closed
  uint64_t connections = 0;              // tcp: connections made or accepted
  uint64_t disconnects = 0;              // tcp: connections lost
  uint64_t datagrams = 0;                // udp: datagrams received
  uint64_t dropped_datagrams = 0;        // udp: datagrams too large for the buffer
  std::vector<uint64_t> first_overlong;  // line numbers of the first few overlong lines
};

class LineSource {
 public:
  virtual ~LineSource() = default;
  // The next line, or nullopt if none arrived within `timeout` or the source ended.
  virtual std::optional<Line> ReadLine(std::chrono::milliseconds timeout) = 0;
  // True once a finite source (a file) has delivered its last line.
  virtual bool AtEnd() const = 0;
  // For messages: the file path or the URL.
  virtual const std::string& name() const = 0;
  virtual const LineSourceStats& stats() const = 0;
  // The bound port of a tcp-listen or udp source (useful with port 0); 0 otherwise.
  virtual uint16_t local_port() const { return 0; }
};

// Opens the source; throws std::runtime_error naming the endpoint if a file cannot be
// opened or a socket cannot be bound (a tcp client does not connect here: it connects,
// and reconnects, from ReadLine).
std::unique_ptr<LineSource> OpenLineSource(const Endpoint& endpoint,
                                           const LineSourceConfig& config = {});
inline std::unique_ptr<LineSource> OpenLineSource(const std::string& url,
                                                  const LineSourceConfig& config = {}) {
  return OpenLineSource(ParseUrl(url), config);
}

}  // namespace navgraph::stream
