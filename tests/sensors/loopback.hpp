#pragma once

// Loopback peers for the stream tests: a TCP server that a tcp:// source connects to,
// a TCP client for a tcp-listen:// source, and a UDP sender. 127.0.0.1 only. Every
// wait is bounded, so a broken source fails the test instead of hanging it.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>

namespace navgraph::testing {

inline sockaddr_in Loopback(uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  return a;
}

inline void SendAll(int fd, const std::string& bytes) {
  size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) throw std::runtime_error("send failed");
    sent += static_cast<size_t>(n);
  }
}

// Listens on 127.0.0.1 at a kernel-chosen port.
class TcpServer {
 public:
  TcpServer() : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in a = Loopback(0);
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 4) != 0) {
      throw std::runtime_error("cannot listen on loopback");
    }
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~TcpServer() { ::close(fd_); }
  uint16_t port() const { return port_; }

  // Accepts one connection (waiting at most `timeout`); returns its fd or -1.
  int Accept(std::chrono::milliseconds timeout = std::chrono::seconds(30)) const {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return -1;
    return ::accept(fd_, nullptr, nullptr);
  }

 private:
  int fd_;
  uint16_t port_ = 0;
};

// Connects to 127.0.0.1:port, retrying while nothing listens yet (bounded).
inline int ConnectTcp(uint16_t port, std::chrono::milliseconds timeout = std::chrono::seconds(30)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a = Loopback(port);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0) return fd;
    ::close(fd);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

// A UDP socket connected to 127.0.0.1:port.
class UdpSender {
 public:
  explicit UdpSender(uint16_t port) : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    sockaddr_in a = Loopback(port);
    ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
  }
  ~UdpSender() { ::close(fd_); }
  void Send(const std::string& datagram) const { ::send(fd_, datagram.data(), datagram.size(), 0); }

  // Sends empty-line probes until no ICMP "port unreachable" comes back, i.e. until a
  // socket is bound to the port. A source skips empty lines, so probes change nothing.
  bool WaitForReceiver(std::chrono::milliseconds timeout = std::chrono::seconds(30)) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      Send("\n");
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      int err = 0;
      socklen_t len = sizeof err;
      ::getsockopt(fd_, SOL_SOCKET, SO_ERROR, &err, &len);  // reads and clears the error
      if (err == 0) return true;
    }
    return false;
  }

 private:
  int fd_;
};

// A free UDP port on 127.0.0.1 (bound and released; the kernel does not hand it out
// again at once).
inline uint16_t FreeUdpPort() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a = Loopback(0);
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  ::close(fd);
  return ntohs(a.sin_port);
}

}  // namespace navgraph::testing
