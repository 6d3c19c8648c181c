// navgraph::stream: URL parsing, line framing with its limit, and every source kind
// (file, tcp client with reconnect, tcp-listen, udp) over loopback.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "loopback.hpp"
#include "stream/line_source.hpp"
#include "stream/line_splitter.hpp"
#include "stream/url.hpp"

namespace navgraph::stream {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using namespace std::chrono_literals;

TEST(UrlTest, ParsesEveryScheme) {
  Endpoint e = ParseUrl("tcp://192.168.1.201:4001");
  EXPECT_EQ(e.scheme, Scheme::kTcpClient);
  EXPECT_EQ(e.host, "192.168.1.201");
  EXPECT_EQ(e.port, 4001);
  e = ParseUrl("tcp-listen://0.0.0.0:0");
  EXPECT_EQ(e.scheme, Scheme::kTcpListen);
  EXPECT_EQ(e.port, 0);
  e = ParseUrl("udp://[::1]:10110");
  EXPECT_EQ(e.scheme, Scheme::kUdp);
  EXPECT_EQ(e.host, "::1");
  EXPECT_EQ(ToString(e), "udp://[::1]:10110");
  e = ParseUrl("file:logs/gnss.nmea");
  EXPECT_EQ(e.scheme, Scheme::kFile);
  EXPECT_EQ(e.path, "logs/gnss.nmea");
  EXPECT_EQ(ParseUrl("file:///tmp/a.nmea").path, "/tmp/a.nmea");
  EXPECT_EQ(ParseUrl("run1/odom.log").path, "run1/odom.log");
}

TEST(UrlTest, RejectsBadUrlsNamingTheProblem) {
  const auto error = [](const std::string& url) {
    try {
      ParseUrl(url);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error("tcp://host"), HasSubstr("missing ':PORT'"));
  EXPECT_THAT(error("tcp://:4000"), HasSubstr("missing host"));
  EXPECT_THAT(error("tcp://h:70000"), HasSubstr("not a number in 0..65535"));
  EXPECT_THAT(error("tcp://h:12x"), HasSubstr("'12x'"));
  EXPECT_THAT(error("tcp://h:0"), HasSubstr("only valid for a listening socket"));
  EXPECT_THAT(error("serial:///dev/ttyUSB0"), HasSubstr("unknown scheme 'serial'"));
  EXPECT_THAT(error("udp://::1:5"), HasSubstr("brackets"));
  EXPECT_THAT(error(""), HasSubstr("empty"));
  EXPECT_THAT(error("tcp://h:1"), HasSubstr("no error"));
}

struct Collected {
  std::vector<std::string> lines;
  std::vector<uint64_t> numbers;
  std::vector<uint64_t> offsets;
  std::vector<uint64_t> overlong;
};

TEST(LineSplitterTest, SplitsAcrossChunksStripsCrAndSkipsEmptyLines) {
  LineSplitter s(16);
  Collected c;
  const auto on_line = [&](const LineSplitter::Piece& p) {
    c.lines.emplace_back(p.text);
    c.numbers.push_back(p.line_number);
    c.offsets.push_back(p.byte_offset);
  };
  const auto on_over = [&](uint64_t n, uint64_t) { c.overlong.push_back(n); };
  s.Feed("$A,1\r\n$B", on_line, on_over);
  s.Feed(",2\n\n\r\n$C", on_line, on_over);
  EXPECT_TRUE(s.Finish(on_line, on_over));
  EXPECT_THAT(c.lines, ElementsAre("$A,1", "$B,2", "$C"));
  EXPECT_THAT(c.numbers, ElementsAre(1u, 2u, 5u));
  EXPECT_THAT(c.offsets, ElementsAre(0u, 6u, 14u));
  EXPECT_TRUE(c.overlong.empty());
}

TEST(LineSplitterTest, DropsOverlongLinesWithoutBufferingThem) {
  LineSplitter s(8);
  Collected c;
  const auto on_line = [&](const LineSplitter::Piece& p) { c.lines.emplace_back(p.text); };
  const auto on_over = [&](uint64_t n, uint64_t) { c.overlong.push_back(n); };
  s.Feed("12345678\n", on_line, on_over);  // exactly the limit: kept
  s.Feed("123456789", on_line, on_over);   // over it, in pieces
  for (int i = 0; i < 1000; ++i) s.Feed(std::string(1000, 'x'), on_line, on_over);
  s.Feed("\nok\n", on_line, on_over);
  s.Feed("123456789\r\n", on_line, on_over);  // 9 bytes of text + CRLF: over
  EXPECT_THAT(c.lines, ElementsAre("12345678", "ok"));
  EXPECT_THAT(c.overlong, ElementsAre(2u, 4u));
}

class TempFile {
 public:
  explicit TempFile(const std::string& content) {
    path_ = std::filesystem::temp_directory_path() /
            ("navgraph_stream_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    std::ofstream(path_, std::ios::binary) << content;
  }
  ~TempFile() { std::filesystem::remove(path_); }
  std::string path() const { return path_.string(); }

 private:
  static inline int counter_ = 0;
  std::filesystem::path path_;
};

std::vector<Line> ReadAll(LineSource& source, size_t expected, std::chrono::seconds limit = 30s) {
  std::vector<Line> lines;
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (lines.size() < expected && !source.AtEnd() &&
         std::chrono::steady_clock::now() < deadline) {
    if (auto l = source.ReadLine(100ms)) lines.push_back(std::move(*l));
  }
  return lines;
}

TEST(FileSourceTest, ReadsEveryLineWithNumbersAndOffsetsThenEnds) {
  const std::string overlong(5000, 'x');
  TempFile f("first\r\n" + overlong + "\nthird\nlast without newline");
  auto source = OpenLineSource(f.path());
  const std::vector<Line> lines = ReadAll(*source, 100);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].text, "first");
  EXPECT_EQ(lines[1].text, "third");
  EXPECT_EQ(lines[1].line_number, 3u);
  EXPECT_EQ(lines[1].byte_offset, 7u + 5001u);
  EXPECT_EQ(lines[2].text, "last without newline");
  EXPECT_EQ(lines[2].line_number, 4u);
  EXPECT_TRUE(source->AtEnd());
  EXPECT_EQ(source->stats().overlong, 1u);
  EXPECT_THAT(source->stats().first_overlong, ElementsAre(2u));
  EXPECT_FALSE(source->ReadLine(10ms));
}

TEST(FileSourceTest, AFifoIsWaitedOnWithTheTimeoutAndEndsWithItsWriter) {
  const auto fifo =
      std::filesystem::temp_directory_path() / ("navgraph_fifo_" + std::to_string(::getpid()));
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] {
    std::ofstream out(fifo);  // blocks until the source opens the read end
    out << "$F,1\n" << std::flush;
    std::this_thread::sleep_for(200ms);  // the source times out meanwhile
    out << "$F,2\n";
  });
  auto source = OpenLineSource(fifo.string());
  const std::vector<Line> lines = ReadAll(*source, 100);
  writer.join();
  std::filesystem::remove(fifo);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[1].text, "$F,2");
  EXPECT_TRUE(source->AtEnd());
}

TEST(FileSourceTest, MissingFileIsAnErrorNamingIt) {
  try {
    OpenLineSource("/nonexistent/gnss.nmea");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/gnss.nmea"));
  }
}

TEST(TcpClientSourceTest, ReceivesLinesAndReconnectsAfterThePeerCloses) {
  testing::TcpServer server;
  std::vector<std::string> events;
  LineSourceConfig config;
  config.reconnect_min_s = 0.05;
  config.on_event = [&](const std::string& e) { events.push_back(e); };
  auto source = OpenLineSource("tcp://127.0.0.1:" + std::to_string(server.port()), config);
  std::thread peer([&] {
    int fd = server.Accept();
    ASSERT_GE(fd, 0);
    testing::SendAll(fd, "$L,1\r\n$L,2\r\n$L,cut-by-the-close");
    ::close(fd);
    fd = server.Accept();  // the source comes back
    ASSERT_GE(fd, 0);
    testing::SendAll(fd, "$L,3\r\n");
    ::close(fd);
  });
  const std::vector<Line> lines = ReadAll(*source, 3);
  peer.join();
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].text, "$L,1");
  EXPECT_EQ(lines[1].text, "$L,2");
  EXPECT_EQ(lines[2].text, "$L,3");
  EXPECT_GT(lines[2].line_number, lines[1].line_number);
  EXPECT_GE(source->stats().connections, 2u);
  EXPECT_EQ(source->stats().cut_lines, 1u);
  EXPECT_THAT(events, ::testing::Contains(HasSubstr("connected")));
  EXPECT_FALSE(source->AtEnd());
}

TEST(TcpClientSourceTest, RefusedConnectionsAreRetriedWithinTheTimeout) {
  // Nothing listens on a port just released: every attempt is refused, ReadLine
  // still returns within its timeout, and the events say when it retries.
  const uint16_t port = [] {
    testing::TcpServer s;
    return s.port();
  }();
  std::vector<std::string> events;
  LineSourceConfig config;
  config.on_event = [&](const std::string& e) { events.push_back(e); };
  auto source = OpenLineSource("tcp://127.0.0.1:" + std::to_string(port), config);
  EXPECT_FALSE(source->ReadLine(300ms));
  ASSERT_FALSE(events.empty());
  EXPECT_THAT(events[0], HasSubstr("retrying in 0.1 s"));
}

TEST(TcpClientSourceTest, AnUnansweredConnectIsAbandonedAndRetried) {
  // A listener whose accept queue is full drops further SYNs (Linux), so a connect to
  // it stays pending: the source gives up after connect_timeout_s and retries.
  const int listener = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr = testing::Loopback(0);
  ASSERT_EQ(::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(listener, 0), 0);
  socklen_t len = sizeof addr;
  ::getsockname(listener, reinterpret_cast<sockaddr*>(&addr), &len);
  const uint16_t port = ntohs(addr.sin_port);
  const int filler = testing::ConnectTcp(port, 1s);  // fills a queue of backlog 0

  std::vector<std::string> events;
  LineSourceConfig config;
  config.connect_timeout_s = 0.2;
  config.on_event = [&](const std::string& e) { events.push_back(e); };
  auto source = OpenLineSource("tcp://127.0.0.1:" + std::to_string(port), config);
  for (int i = 0; i < 20 && events.empty(); ++i) EXPECT_FALSE(source->ReadLine(100ms));
  ::close(listener);
  ::close(filler);
  ASSERT_FALSE(events.empty());
  EXPECT_THAT(events[0], HasSubstr("timed out; retrying in 0.1 s"));
}

TEST(TcpListenSourceTest, ServesOneClientAfterAnother) {
  auto source = OpenLineSource("tcp-listen://127.0.0.1:0");
  const uint16_t port = source->local_port();
  ASSERT_NE(port, 0);
  std::thread clients([port] {
    for (const char* text : {"$A,1\n$A,2\n", "$B,1\n"}) {
      const int fd = testing::ConnectTcp(port);
      ASSERT_GE(fd, 0);
      testing::SendAll(fd, text);
      ::close(fd);
    }
  });
  const std::vector<Line> lines = ReadAll(*source, 3);
  clients.join();
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0].text, "$A,1");
  EXPECT_EQ(lines[2].text, "$B,1");
  EXPECT_EQ(source->stats().connections, 2u);
}

TEST(TcpListenSourceTest, PortInUseIsAnError) {
  auto first = OpenLineSource("tcp-listen://127.0.0.1:0");
  EXPECT_THROW(OpenLineSource("tcp-listen://127.0.0.1:" + std::to_string(first->local_port())),
               std::runtime_error);
}

TEST(UdpSourceTest, DatagramsHoldOneOrSeveralLines) {
  auto source = OpenLineSource("udp://127.0.0.1:0");
  testing::UdpSender sender(source->local_port());
  sender.Send("$U,1\r\n$U,2\r\n");
  sender.Send("$U,3");  // the datagram's end ends the line
  sender.Send("$U,4\n");
  const std::vector<Line> lines = ReadAll(*source, 4);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].text, "$U,1");
  EXPECT_EQ(lines[1].text, "$U,2");
  EXPECT_EQ(lines[2].text, "$U,3");
  EXPECT_EQ(lines[3].text, "$U,4");
  EXPECT_EQ(source->stats().datagrams, 3u);
  EXPECT_GT(lines[3].receive_ns, 0);
}

TEST(LineSourceConfigTest, ValidateNamesTheField) {
  LineSourceConfig c;
  EXPECT_EQ(Validate(c), "");
  c.max_line_bytes = 1;
  EXPECT_THAT(Validate(c), HasSubstr("max_line_bytes = 1"));
  c = {};
  c.reconnect_max_s = 0.01;
  EXPECT_THAT(Validate(c), HasSubstr("reconnect_max_s >= reconnect_min_s"));
}

}  // namespace
}  // namespace navgraph::stream
