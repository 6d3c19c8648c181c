#pragma once

// Where a line stream comes from, parsed from a URL-like string:
//
//   tcp://HOST:PORT          connect to a sensor or a bridge that serves lines (reconnects)
//   tcp-listen://ADDR:PORT   accept one client at a time on ADDR:PORT
//   udp://ADDR:PORT          bind ADDR:PORT; each datagram holds one or more lines
//   file:PATH  or  PATH      a log file, read to its end
//
// HOST/ADDR is an IPv4 address or a name resolved with getaddrinfo; IPv6 literals go in
// brackets ("tcp://[::1]:4000"). PORT is 1..65535 (0 is accepted for listening sockets:
// the kernel picks one).

#include <cstdint>
#include <string>

namespace navgraph::stream {

enum class Scheme { kFile, kTcpClient, kTcpListen, kUdp };

struct Endpoint {
  Scheme scheme = Scheme::kFile;
  std::string host;  // network schemes
  uint16_t port = 0;
  std::string path;  // kFile
};

// Throws std::invalid_argument with a message quoting the URL and what is wrong with it.
Endpoint ParseUrl(const std::string& url);

// The canonical text of an endpoint ("tcp://127.0.0.1:4000", "file:log.nmea").
std::string ToString(const Endpoint& endpoint);

inline bool IsNetwork(const Endpoint& e) { return e.scheme != Scheme::kFile; }

}  // namespace navgraph::stream
