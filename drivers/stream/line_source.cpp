#include "stream/line_source.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <stdexcept>
#include <utility>

#include "navgraph/base/violation.hpp"
#include "stream/line_splitter.hpp"

namespace navgraph::stream {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr size_t kReadChunk = 64 * 1024;
constexpr size_t kMaxUdpDatagram = 65536;
constexpr size_t kKeptOverlong = 8;
constexpr int kMaxDatagramsPerWake = 64;  // bounds the queue a burst can build

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string Errno(int err) { return std::strerror(err); }

// Owns a file descriptor.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(Fd&& o) noexcept : fd_(std::exchange(o.fd_, -1)) {}
  Fd& operator=(Fd&& o) noexcept {
    if (this != &o) {
      Reset();
      fd_ = std::exchange(o.fd_, -1);
    }
    return *this;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { Reset(); }
  void Reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  int get() const { return fd_; }
  explicit operator bool() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

void SetNonBlocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL, 0) | O_NONBLOCK); }

// Waits for `events` on fd at most `timeout`; returns the revents (0 on timeout).
short WaitFor(int fd, short events, milliseconds timeout) {
  pollfd p{fd, events, 0};
  const int n = ::poll(&p, 1, static_cast<int>(std::max<int64_t>(0, timeout.count())));
  return n > 0 ? p.revents : 0;
}

milliseconds Remaining(Clock::time_point deadline) {
  return std::max(milliseconds(0),
                  std::chrono::duration_cast<milliseconds>(deadline - Clock::now()));
}

// Resolves host:port for `socktype`; throws naming the endpoint.
struct AddrInfo {
  addrinfo* list = nullptr;
  ~AddrInfo() {
    if (list) ::freeaddrinfo(list);
  }
};

void Resolve(const Endpoint& e, int socktype, bool passive, AddrInfo& out) {
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = socktype;
  hints.ai_flags = passive ? AI_PASSIVE : 0;
  const std::string port = std::to_string(e.port);
  const int rc = ::getaddrinfo(e.host.c_str(), port.c_str(), &hints, &out.list);
  if (rc != 0) {
    throw std::runtime_error(ToString(e) + ": cannot resolve '" + e.host +
                             "': " + ::gai_strerror(rc));
  }
}

uint16_t BoundPort(int fd) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) return 0;
  if (addr.ss_family == AF_INET) return ntohs(reinterpret_cast<sockaddr_in*>(&addr)->sin_port);
  if (addr.ss_family == AF_INET6) return ntohs(reinterpret_cast<sockaddr_in6*>(&addr)->sin6_port);
  return 0;
}

// Binds a socket of `socktype` on the endpoint (listening for TCP). Throws naming it.
Fd Bind(const Endpoint& e, int socktype) {
  AddrInfo ai;
  Resolve(e, socktype, true, ai);
  std::string error = "no address";
  for (addrinfo* a = ai.list; a; a = a->ai_next) {
    Fd fd(::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol));
    if (!fd) {
      error = Errno(errno);
      continue;
    }
    const int one = 1;
    ::setsockopt(fd.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (::bind(fd.get(), a->ai_addr, a->ai_addrlen) != 0) {
      error = "bind: " + Errno(errno);
      continue;
    }
    if (socktype == SOCK_STREAM && ::listen(fd.get(), 4) != 0) {
      error = "listen: " + Errno(errno);
      continue;
    }
    SetNonBlocking(fd.get());
    return fd;
  }
  throw std::runtime_error(ToString(e) + ": " + error);
}

// The part every source shares: the splitter, the queue of complete lines, the stats.
class BufferedSource : public LineSource {
 public:
  BufferedSource(std::string name, const LineSourceConfig& config)
      : name_(std::move(name)), config_(config), splitter_(config.max_line_bytes) {}

  const std::string& name() const override { return name_; }
  const LineSourceStats& stats() const override { return stats_; }
  bool AtEnd() const override { return false; }

 protected:
  void Feed(std::string_view bytes) {
    stats_.bytes += bytes.size();
    const int64_t now = NowNs();
    splitter_.Feed(bytes, OnLine(now), OnOverlong());
  }
  void FinishLine() { splitter_.Finish(OnLine(NowNs()), OnOverlong()); }
  void CutLine() {
    if (splitter_.Discard() > 0) ++stats_.cut_lines;
  }
  std::optional<Line> Pop() {
    if (queue_.empty()) return std::nullopt;
    Line line = std::move(queue_.front());
    queue_.pop_front();
    ++stats_.lines;
    return line;
  }
  bool HasLine() const { return !queue_.empty(); }
  void Event(const std::string& what) const {
    if (config_.on_event) config_.on_event(name_ + ": " + what);
  }

  const std::string name_;
  const LineSourceConfig config_;
  LineSourceStats stats_;

 private:
  LineSplitter::OnLine OnLine(int64_t now) {
    return [this, now](const LineSplitter::Piece& p) {
      queue_.push_back(Line{std::string(p.text), now, p.line_number, p.byte_offset});
    };
  }
  LineSplitter::OnOverlong OnOverlong() {
    return [this](uint64_t line_number, uint64_t) {
      ++stats_.overlong;
      if (stats_.first_overlong.size() < kKeptOverlong) {
        stats_.first_overlong.push_back(line_number);
      }
    };
  }

  LineSplitter splitter_;
  std::deque<Line> queue_;
};

// ---- file --------------------------------------------------------------------------

class FileSource : public BufferedSource {
 public:
  FileSource(const std::string& path, const LineSourceConfig& config)
      : BufferedSource(path, config), fd_(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK)) {
    if (!fd_) throw std::runtime_error("cannot open '" + path + "': " + Errno(errno));
    buffer_.resize(kReadChunk);
  }

  std::optional<Line> ReadLine(milliseconds timeout) override {
    // A regular file is always readable: this reads until a line is complete or the
    // file ends. A FIFO (e.g. `socat ... PIPE:/tmp/gnss`) may block, so it is waited on
    // with the timeout like a socket.
    const Clock::time_point deadline = Clock::now() + timeout;
    while (!HasLine() && !eof_) {
      if (WaitFor(fd_.get(), POLLIN, Remaining(deadline)) == 0) break;
      const ssize_t n = ::read(fd_.get(), buffer_.data(), buffer_.size());
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n < 0) throw std::runtime_error("read '" + name_ + "': " + Errno(errno));
      if (n == 0) {
        eof_ = true;
        FinishLine();
      } else {
        Feed(std::string_view(buffer_.data(), static_cast<size_t>(n)));
      }
    }
    return Pop();
  }
  bool AtEnd() const override { return eof_ && !HasLine(); }

 private:
  Fd fd_;
  std::vector<char> buffer_;
  bool eof_ = false;
};

// ---- tcp client --------------------------------------------------------------------

class TcpClientSource : public BufferedSource {
 public:
  TcpClientSource(const Endpoint& e, const LineSourceConfig& config)
      : BufferedSource(ToString(e), config), endpoint_(e), delay_s_(config.reconnect_min_s) {
    buffer_.resize(kReadChunk);
  }

  std::optional<Line> ReadLine(milliseconds timeout) override {
    const Clock::time_point deadline = Clock::now() + timeout;
    while (!HasLine()) {
      if (state_ == State::kConnected) {
        if (!Receive(Remaining(deadline))) {
          if (Clock::now() >= deadline) break;
        }
      } else if (state_ == State::kConnecting) {
        FinishConnect(Remaining(deadline));
      } else if (Clock::now() >= next_attempt_) {
        StartConnect();
      } else {
        // Backing off: sleep until the next attempt or the deadline, whichever is first.
        const auto wake = std::min(next_attempt_, deadline);
        ::poll(nullptr, 0, static_cast<int>(Remaining(wake).count()));
      }
      if (Clock::now() >= deadline && !HasLine()) break;
    }
    return Pop();
  }

 private:
  enum class State { kIdle, kConnecting, kConnected };

  void StartConnect() {
    AddrInfo ai;
    try {
      Resolve(endpoint_, SOCK_STREAM, false, ai);
    } catch (const std::runtime_error& err) {
      Fail(err.what());
      return;
    }
    const addrinfo* a = ai.list;
    fd_ = Fd(::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol));
    if (!fd_) {
      Fail("socket: " + Errno(errno));
      return;
    }
    SetNonBlocking(fd_.get());
    if (::connect(fd_.get(), a->ai_addr, a->ai_addrlen) == 0) {
      Connected();
    } else if (errno == EINPROGRESS) {
      state_ = State::kConnecting;
      connect_deadline_ =
          Clock::now() + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(config_.connect_timeout_s));
    } else {
      Fail("connect: " + Errno(errno));
    }
  }

  void FinishConnect(milliseconds timeout) {
    const short ev = WaitFor(fd_.get(), POLLOUT, timeout);
    if (ev == 0) {
      // A host that drops SYNs would keep the kernel trying for minutes.
      if (Clock::now() >= connect_deadline_) Fail("connect: no answer, timed out");
      return;
    }
    int err = 0;
    socklen_t len = sizeof err;
    ::getsockopt(fd_.get(), SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) {
      Fail("connect: " + Errno(err));
    } else {
      Connected();
    }
  }

  void Connected() {
    state_ = State::kConnected;
    got_data_ = false;
    ++stats_.connections;
    Event("connected");
  }

  // Reads what is there; false if nothing arrived within timeout.
  bool Receive(milliseconds timeout) {
    const short ev = WaitFor(fd_.get(), POLLIN, timeout);
    if (ev == 0) return false;
    const ssize_t n = ::recv(fd_.get(), buffer_.data(), buffer_.size(), 0);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return false;
    if (n <= 0) {
      ++stats_.disconnects;
      CutLine();
      Fail(n == 0 ? "connection closed by the peer" : "recv: " + Errno(errno));
      return false;
    }
    got_data_ = true;
    Feed(std::string_view(buffer_.data(), static_cast<size_t>(n)));
    return true;
  }

  // Closes and schedules the next attempt: min delay after a connection that delivered
  // data, else the delay doubles up to the cap.
  void Fail(const std::string& why) {
    fd_.Reset();
    if (got_data_) delay_s_ = config_.reconnect_min_s;
    got_data_ = false;
    state_ = State::kIdle;
    next_attempt_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(delay_s_));
    char retry[64];
    std::snprintf(retry, sizeof retry, "; retrying in %.1f s", delay_s_);
    Event(why + retry);
    delay_s_ = std::min(config_.reconnect_max_s, delay_s_ * 2);
  }

  Endpoint endpoint_;
  Fd fd_;
  State state_ = State::kIdle;
  Clock::time_point next_attempt_{};
  Clock::time_point connect_deadline_{};
  double delay_s_;
  bool got_data_ = false;
  std::vector<char> buffer_;
};

// ---- tcp server --------------------------------------------------------------------

class TcpListenSource : public BufferedSource {
 public:
  TcpListenSource(const Endpoint& e, const LineSourceConfig& config)
      : BufferedSource(ToString(e), config), listener_(Bind(e, SOCK_STREAM)) {
    buffer_.resize(kReadChunk);
    port_ = BoundPort(listener_.get());
  }

  std::optional<Line> ReadLine(milliseconds timeout) override {
    const Clock::time_point deadline = Clock::now() + timeout;
    while (!HasLine()) {
      if (!client_) {
        if (WaitFor(listener_.get(), POLLIN, Remaining(deadline)) != 0) {
          client_ = Fd(::accept4(listener_.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
          if (client_) {
            ++stats_.connections;
            Event("client connected");
          }
        }
      } else if (WaitFor(client_.get(), POLLIN, Remaining(deadline)) != 0) {
        const ssize_t n = ::recv(client_.get(), buffer_.data(), buffer_.size(), 0);
        if (n > 0) {
          Feed(std::string_view(buffer_.data(), static_cast<size_t>(n)));
        } else if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
          ++stats_.disconnects;
          CutLine();
          client_.Reset();
          Event(n == 0 ? "client closed the connection" : "recv: " + Errno(errno));
        }
      }
      if (Clock::now() >= deadline) break;
    }
    return Pop();
  }
  uint16_t local_port() const override { return port_; }

 private:
  Fd listener_;
  Fd client_;
  uint16_t port_ = 0;
  std::vector<char> buffer_;
};

// ---- udp ---------------------------------------------------------------------------

class UdpSource : public BufferedSource {
 public:
  UdpSource(const Endpoint& e, const LineSourceConfig& config)
      : BufferedSource(ToString(e), config), fd_(Bind(e, SOCK_DGRAM)) {
    if (config.udp_receive_buffer > 0) {
      ::setsockopt(fd_.get(), SOL_SOCKET, SO_RCVBUF, &config.udp_receive_buffer,
                   sizeof config.udp_receive_buffer);
    }
    buffer_.resize(kMaxUdpDatagram);
    port_ = BoundPort(fd_.get());
  }

  std::optional<Line> ReadLine(milliseconds timeout) override {
    const Clock::time_point deadline = Clock::now() + timeout;
    while (!HasLine()) {
      if (WaitFor(fd_.get(), POLLIN, Remaining(deadline)) != 0) {
        for (int i = 0; i < kMaxDatagramsPerWake; ++i) {
          // MSG_TRUNC makes recv return the datagram's real length.
          const ssize_t n = ::recv(fd_.get(), buffer_.data(), buffer_.size(), MSG_TRUNC);
          if (n < 0) break;  // EAGAIN: drained
          ++stats_.datagrams;
          if (static_cast<size_t>(n) > buffer_.size()) {
            ++stats_.dropped_datagrams;
            continue;
          }
          Feed(std::string_view(buffer_.data(), static_cast<size_t>(n)));
          FinishLine();  // a datagram's end ends its last line
        }
      }
      if (Clock::now() >= deadline) break;
    }
    return Pop();
  }
  uint16_t local_port() const override { return port_; }

 private:
  Fd fd_;
  uint16_t port_ = 0;
  std::vector<char> buffer_;
};

}  // namespace

std::string Validate(const LineSourceConfig& c) {
  if (c.max_line_bytes < 16) {
    return base::Violation("max_line_bytes", c.max_line_bytes, "max_line_bytes >= 16");
  }
  if (!(c.reconnect_min_s > 0)) {
    return base::Violation("reconnect_min_s", c.reconnect_min_s, "reconnect_min_s > 0");
  }
  if (!(c.connect_timeout_s > 0)) {
    return base::Violation("connect_timeout_s", c.connect_timeout_s, "connect_timeout_s > 0");
  }
  if (!(c.reconnect_max_s >= c.reconnect_min_s)) {
    return base::Violation("reconnect_max_s", c.reconnect_max_s,
                           "reconnect_max_s >= reconnect_min_s");
  }
  return "";
}

std::unique_ptr<LineSource> OpenLineSource(const Endpoint& endpoint,
                                           const LineSourceConfig& config) {
  if (const std::string error = Validate(config); !error.empty()) {
    throw std::invalid_argument(error);
  }
  switch (endpoint.scheme) {
    case Scheme::kFile:
      return std::make_unique<FileSource>(endpoint.path, config);
    case Scheme::kTcpClient:
      return std::make_unique<TcpClientSource>(endpoint, config);
    case Scheme::kTcpListen:
      return std::make_unique<TcpListenSource>(endpoint, config);
    case Scheme::kUdp:
      return std::make_unique<UdpSource>(endpoint, config);
  }
  throw std::logic_error("unknown scheme");
}

}  // namespace navgraph::stream
