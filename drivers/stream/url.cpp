#include "stream/url.hpp"

#include <charconv>
#include <stdexcept>
#include <string_view>

namespace navgraph::stream {
namespace {

[[noreturn]] void Fail(const std::string& url, const std::string& why) {
  throw std::invalid_argument("bad stream URL '" + url + "': " + why +
                              " (expected tcp://HOST:PORT, tcp-listen://ADDR:PORT, "
                              "udp://ADDR:PORT, file:PATH or a file path)");
}

// Splits "HOST:PORT" or "[V6]:PORT".
void ParseHostPort(const std::string& url, std::string_view rest, bool allow_port_zero,
                   Endpoint& e) {
  std::string_view host;
  std::string_view port;
  if (!rest.empty() && rest.front() == '[') {
    const size_t close = rest.find(']');
    if (close == std::string_view::npos) Fail(url, "unclosed '[' in the address");
    host = rest.substr(1, close - 1);
    rest.remove_prefix(close + 1);
    if (rest.empty() || rest.front() != ':') Fail(url, "missing ':PORT' after the address");
    port = rest.substr(1);
  } else {
    const size_t colon = rest.rfind(':');
    if (colon == std::string_view::npos) Fail(url, "missing ':PORT'");
    host = rest.substr(0, colon);
    port = rest.substr(colon + 1);
    if (host.find(':') != std::string_view::npos) Fail(url, "IPv6 addresses go in brackets");
  }
  if (host.empty()) Fail(url, "missing host");
  if (port.empty()) Fail(url, "missing port number");
  if (rest.find('/') != std::string_view::npos) Fail(url, "a path is not allowed after the port");
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (ec != std::errc() || end != port.data() + port.size() || value > 65535) {
    Fail(url, "port '" + std::string(port) + "' is not a number in 0..65535");
  }
  if (value == 0 && !allow_port_zero) Fail(url, "port 0 is only valid for a listening socket");
  e.host = std::string(host);
  e.port = static_cast<uint16_t>(value);
}

}  // namespace

Endpoint ParseUrl(const std::string& url) {
  if (url.empty()) Fail(url, "empty");
  Endpoint e;
  const std::string_view u = url;
  const size_t sep = u.find("://");
  if (sep == std::string_view::npos) {
    e.scheme = Scheme::kFile;
    e.path = u.starts_with("file:") ? url.substr(5) : url;
    if (e.path.empty()) Fail(url, "empty file path");
    return e;
  }
  const std::string_view scheme = u.substr(0, sep);
  const std::string_view rest = u.substr(sep + 3);
  if (scheme == "tcp") {
    e.scheme = Scheme::kTcpClient;
    ParseHostPort(url, rest, false, e);
  } else if (scheme == "tcp-listen") {
    e.scheme = Scheme::kTcpListen;
    ParseHostPort(url, rest, true, e);
  } else if (scheme == "udp") {
    e.scheme = Scheme::kUdp;
    ParseHostPort(url, rest, true, e);
  } else if (scheme == "file") {
    // file:///abs/path
    e.scheme = Scheme::kFile;
    e.path = std::string(rest);
    if (e.path.empty()) Fail(url, "empty file path");
  } else {
    Fail(url, "unknown scheme '" + std::string(scheme) + "'");
  }
  return e;
}

std::string ToString(const Endpoint& e) {
  const std::string host = e.host.find(':') != std::string::npos ? "[" + e.host + "]" : e.host;
  switch (e.scheme) {
    case Scheme::kFile:
      return "file:" + e.path;
    case Scheme::kTcpClient:
      return "tcp://" + host + ":" + std::to_string(e.port);
    case Scheme::kTcpListen:
      return "tcp-listen://" + host + ":" + std::to_string(e.port);
    case Scheme::kUdp:
      return "udp://" + host + ":" + std::to_string(e.port);
  }
  return "";
}

}  // namespace navgraph::stream
