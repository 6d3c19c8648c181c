#include "sim/tools/live_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <vector>

#include "net/udp_socket.hpp"
#include "sim/robot/command.hpp"

namespace navgraph::sim {
namespace {

using Clock = std::chrono::steady_clock;

// A TCP server that sends every line to every connected client (a GNSS receiver's
// NMEA port). Non-blocking: a client that cannot keep up is dropped.
class LineServer {
 public:
  explicit LineServer(const std::string& url) {
    const std::string prefix = "tcp-listen://";
    if (url.rfind(prefix, 0) != 0)
      throw std::invalid_argument(url + ": expected tcp-listen://ADDR:PORT");
    const std::string rest = url.substr(prefix.size());
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos) throw std::invalid_argument(url + ": no port");
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(std::stoi(rest.substr(colon + 1))));
    if (inet_pton(AF_INET, rest.substr(0, colon).c_str(), &a.sin_addr) != 1)
      throw std::invalid_argument(url + ": not a dotted IPv4 address");
    fd_ = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    const int one = 1;
    setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    if (fd_ < 0 || bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        listen(fd_, 4) != 0) {
      const std::string e = std::strerror(errno);
      if (fd_ >= 0) close(fd_);
      throw std::runtime_error(url + ": cannot listen: " + e);
    }
  }
  ~LineServer() {
    for (int c : clients_) close(c);
    close(fd_);
  }
  void Send(std::string_view line, LiveStats& stats) {
    for (int c; (c = accept4(fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC)) >= 0;) {
      clients_.push_back(c);
      ++stats.gnss_clients;
    }
    for (size_t i = 0; i < clients_.size();) {
      const ssize_t n = send(clients_[i], line.data(), line.size(), MSG_NOSIGNAL);
      if (n != static_cast<ssize_t>(line.size())) {
        close(clients_[i]);
        clients_.erase(clients_.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
  }

 private:
  int fd_ = -1;
  std::vector<int> clients_;
};

std::unique_ptr<net::UdpSender> Sender(const std::string& url) {
  if (url.empty()) return nullptr;
  return std::make_unique<net::UdpSender>(net::ParseUdpUrl(url));
}

}  // namespace

struct LiveServer::Impl {
  Simulator& sim;
  LiveOptions options;
  std::unique_ptr<net::UdpSender> lidar, wheel, gyro;
  std::unique_ptr<LineServer> gnss;
  std::unique_ptr<net::UdpReceiver> commands;
  LiveStats stats;
  Clock::time_point start;
  double t0 = 0;

  Impl(Simulator& s, const LiveOptions& o) : sim(s), options(o) {}

  // Waits until the event at simulation time t is due.
  void Pace(int64_t stamp_ns) {
    const double t = static_cast<double>(stamp_ns - sim.scenario().start_time_ns) * 1e-9;
    const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>((t - t0) / options.rate));
    const auto now = Clock::now();
    if (due > now) {
      std::this_thread::sleep_until(due);
    } else {
      stats.max_lag_s = std::max(stats.max_lag_s, std::chrono::duration<double>(now - due).count());
    }
  }

  void PollCommands() {
    if (!commands) return;
    net::ReceivedDatagram d;
    while (commands->Receive(std::chrono::milliseconds(0), &d)) {
      std::string text(d.payload.begin(), d.payload.end());
      while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
      std::string error;
      if (auto c = ParseCommand(text, &error)) {
        sim.SetCommand(c->command);
        ++stats.commands;
      } else {
        std::fprintf(stderr, "sim: command rejected: %s\n", error.c_str());
      }
    }
  }
};

LiveServer::LiveServer(Simulator& simulator, const LiveOptions& options)
    : impl_(std::make_unique<Impl>(simulator, options)) {
  Impl& m = *impl_;
  if (!(options.rate > 0.0)) throw std::invalid_argument("rate: must be > 0");
  m.lidar = Sender(options.lidar_url);
  m.wheel = Sender(options.wheel_url);
  m.gyro = Sender(options.gyro_url);
  if (!options.gnss_listen.empty()) m.gnss = std::make_unique<LineServer>(options.gnss_listen);
  if (!options.command_url.empty()) {
    net::UdpReceiverConfig rc;
    rc.bind = net::ParseUdpUrl(options.command_url);
    m.commands = std::make_unique<net::UdpReceiver>(rc);
  }
}

LiveServer::~LiveServer() = default;

const LiveStats& LiveServer::stats() const { return impl_->stats; }

void LiveServer::Run(const std::atomic<bool>* stop) {
  Impl& m = *impl_;
  m.start = Clock::now();
  m.t0 = m.sim.time();
  // Simulate in slices of 10 ms; each event waits for its own time inside the sink.
  while (!(stop && stop->load())) {
    m.PollCommands();
    if (!m.sim.RunUntil(m.sim.time() + 0.01, *this)) break;
  }
}

void LiveServer::OnLidar(const LidarPacket& packet, int64_t stamp_ns) {
  impl_->Pace(stamp_ns);
  if (impl_->lidar) impl_->lidar->Send(packet.data);
  ++impl_->stats.packets;
}

void LiveServer::OnWheel(std::string_view line, int64_t stamp_ns) {
  impl_->Pace(stamp_ns);
  if (impl_->wheel)
    impl_->wheel->Send({reinterpret_cast<const uint8_t*>(line.data()), line.size()});
  ++impl_->stats.wheel_lines;
}

void LiveServer::OnGyro(std::string_view line, int64_t stamp_ns) {
  impl_->Pace(stamp_ns);
  if (impl_->gyro) impl_->gyro->Send({reinterpret_cast<const uint8_t*>(line.data()), line.size()});
  ++impl_->stats.gyro_lines;
}

void LiveServer::OnGnss(std::span<const std::string> lines, int64_t stamp_ns) {
  impl_->Pace(stamp_ns);
  for (const std::string& l : lines) {
    if (impl_->gnss) impl_->gnss->Send(l, impl_->stats);
    ++impl_->stats.gnss_lines;
  }
}

void LiveServer::OnTruth(const RobotState&, const Eigen::Isometry3d&, int64_t) {}
void LiveServer::OnActors(std::span<const ActorState>, int64_t) {}

}  // namespace navgraph::sim
