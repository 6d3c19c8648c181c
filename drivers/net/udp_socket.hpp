#pragma once

// UDP sockets for live sensors: a receiver bound to ADDR:PORT and a small sender (the
// loopback test sender, the simulator). IPv4 only, POSIX sockets.

#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace navgraph::net {

struct UdpEndpoint {
  std::string host;   // dotted IPv4 ("0.0.0.0" = any interface)
  uint16_t port = 0;  // 0 (receiver only) = let the kernel pick
  std::string ToString() const { return host + ":" + std::to_string(port); }
};

// Parses "udp://ADDR:PORT" (ADDR a dotted IPv4 address). Throws std::invalid_argument
// with a message quoting the URL and saying what is wrong.
UdpEndpoint ParseUdpUrl(const std::string& url);

struct UdpReceiverConfig {
  UdpEndpoint bind{"0.0.0.0", 2368};
  // SO_RCVBUF request [bytes]. A revolution of the HDL-32E is ≈180 packets ≈ 220 kB;
  // 8 MiB hold ≈ 3.5 s of data while the consumer is busy. The kernel caps it at
  // net.core.rmem_max (see actual_receive_buffer()).
  int receive_buffer_bytes = 8 << 20;
  // Largest datagram accepted [bytes]; a longer one is reported truncated. 2048 holds
  // the HDL-32E's 1206-byte data and 512-byte position packets.
  size_t max_datagram_bytes = 2048;
};

struct ReceivedDatagram {
  std::vector<uint8_t> payload;  // at most max_datagram_bytes
  size_t size = 0;               // the datagram's real size (> payload.size() if truncated)
  bool truncated = false;        // longer than max_datagram_bytes (MSG_TRUNC)
  uint32_t source_address = 0;   // IPv4, host byte order
  uint16_t source_port = 0;
  int64_t receive_time_ns = 0;  // host CLOCK_REALTIME when it was read [ns]
};

// Thread-compatible. Throws std::runtime_error naming the endpoint when the socket
// cannot be made or bound.
class UdpReceiver {
 public:
  explicit UdpReceiver(const UdpReceiverConfig& config);
  ~UdpReceiver();
  UdpReceiver(const UdpReceiver&) = delete;
  UdpReceiver& operator=(const UdpReceiver&) = delete;

  // Waits up to `timeout` for one datagram. false on timeout (or EINTR); throws
  // std::runtime_error on a socket error.
  bool Receive(std::chrono::milliseconds timeout, ReceivedDatagram* out);

  uint16_t port() const { return port_; }  // the bound port (useful after binding port 0)
  int actual_receive_buffer() const { return actual_buffer_; }  // as granted by the kernel

 private:
  UdpReceiverConfig config_;
  int fd_ = -1;
  uint16_t port_ = 0;
  int actual_buffer_ = 0;
};

// Sends datagrams to one destination. Thread-compatible.
class UdpSender {
 public:
  explicit UdpSender(const UdpEndpoint& destination);
  ~UdpSender();
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;

  // Throws std::runtime_error on a send error.
  void Send(std::span<const uint8_t> payload);

 private:
  UdpEndpoint destination_;
  int fd_ = -1;
};

}  // namespace navgraph::net
