#include "net/udp_socket.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace navgraph::net {
namespace {

std::string Errno() { return std::strerror(errno); }

sockaddr_in ToSockaddr(const UdpEndpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(e.port);
  if (inet_pton(AF_INET, e.host.c_str(), &a.sin_addr) != 1) {
    throw std::invalid_argument("'" + e.host + "' is not a dotted IPv4 address");
  }
  return a;
}

}  // namespace

UdpEndpoint ParseUdpUrl(const std::string& url) {
  const std::string scheme = "udp://";
  auto fail = [&](const std::string& why) {
    return std::invalid_argument("bad UDP URL '" + url + "': " + why +
                                 " (expected udp://ADDR:PORT, e.g. udp://0.0.0.0:2368)");
  };
  if (url.rfind(scheme, 0) != 0) throw fail("it does not start with udp://");
  const std::string rest = url.substr(scheme.size());
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos) throw fail("no :PORT");
  UdpEndpoint e;
  e.host = rest.substr(0, colon);
  const std::string port = rest.substr(colon + 1);
  if (e.host.empty()) throw fail("no address");
  in_addr probe{};
  if (inet_pton(AF_INET, e.host.c_str(), &probe) != 1) {
    throw fail("'" + e.host + "' is not a dotted IPv4 address");
  }
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), value);
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || value > 65535) {
    throw fail("port '" + port + "' is not a number in 0..65535");
  }
  e.port = static_cast<uint16_t>(value);
  return e;
}

UdpReceiver::UdpReceiver(const UdpReceiverConfig& config) : config_(config) {
  const sockaddr_in addr = ToSockaddr(config.bind);
  const std::string where = "udp://" + config.bind.ToString();
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(where + ": socket: " + Errno());
  auto fail = [&](const char* what) {
    const std::string message = where + ": " + what + ": " + Errno();
    ::close(fd_);
    fd_ = -1;
    return std::runtime_error(message);
  };
  // SO_REUSEADDR lets a second reader (tcpdump aside, a restarted driver) bind the same
  // sensor port without waiting.
  const int one = 1;
  if (::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) {
    throw fail("SO_REUSEADDR");
  }
  const int buffer = config.receive_buffer_bytes;
  if (buffer > 0 && ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer) != 0) {
    throw fail("SO_RCVBUF");
  }
  socklen_t len = sizeof actual_buffer_;
  ::getsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &actual_buffer_, &len);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    throw fail("bind");
  }
  sockaddr_in bound{};
  socklen_t bound_len = sizeof bound;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &bound_len);
  port_ = ntohs(bound.sin_port);
}

UdpReceiver::~UdpReceiver() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpReceiver::Receive(std::chrono::milliseconds timeout, ReceivedDatagram* out) {
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (ready < 0 && errno == EINTR) return false;
  if (ready < 0)
    throw std::runtime_error("udp://" + config_.bind.ToString() + ": poll: " + Errno());
  if (ready == 0) return false;
  out->payload.resize(config_.max_datagram_bytes);
  sockaddr_in from{};
  socklen_t from_len = sizeof from;
  // MSG_TRUNC makes recvfrom return the datagram's real length, so an oversized one is
  // detected instead of silently cut.
  const ssize_t n = ::recvfrom(fd_, out->payload.data(), out->payload.size(), MSG_TRUNC,
                               reinterpret_cast<sockaddr*>(&from), &from_len);
  if (n < 0) {
    if (errno == EINTR || errno == EAGAIN) return false;
    throw std::runtime_error("udp://" + config_.bind.ToString() + ": recvfrom: " + Errno());
  }
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  out->receive_time_ns = static_cast<int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
  out->size = static_cast<size_t>(n);
  out->truncated = out->size > out->payload.size();
  out->payload.resize(std::min(out->size, out->payload.size()));
  out->source_address = ntohl(from.sin_addr.s_addr);
  out->source_port = ntohs(from.sin_port);
  return true;
}

UdpSender::UdpSender(const UdpEndpoint& destination) : destination_(destination) {
  ToSockaddr(destination);  // validates the address
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error("udp://" + destination.ToString() + ": socket: " + Errno());
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_BROADCAST, &one, sizeof one);
}

UdpSender::~UdpSender() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpSender::Send(std::span<const uint8_t> payload) {
  const sockaddr_in to = ToSockaddr(destination_);
  const ssize_t n = ::sendto(fd_, payload.data(), payload.size(), 0,
                             reinterpret_cast<const sockaddr*>(&to), sizeof to);
  if (n < 0 || static_cast<size_t>(n) != payload.size()) {
    throw std::runtime_error("udp://" + destination_.ToString() + ": sendto: " + Errno());
  }
}

}  // namespace navgraph::net
