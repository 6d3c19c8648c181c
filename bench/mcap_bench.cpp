// MCAP write and read throughput of navgraph::log, per chunk compression, on real
// payloads:
//
//   BM_Write/payload:0/compression:C   the 500 HDL-32E data packets (1206 B each) of
//   BM_Read/payload:0/compression:C    hdl32e/sample_velodyne_hdl32.pcap, one message each
//   BM_Write/payload:1/compression:C   6 KITTI 00 scans cut to 100000 points x 16 B
//   BM_Read/payload:1/compression:C    (1.6 MB blobs of float x y z reflectance)
//   C: 0 = none, 1 = zstd, 2 = lz4 (the values of navgraph::log::Compression)
//
// MB/s counts payload bytes (message data, uncompressed). `ratio` = payload bytes /
// file bytes. Files go to /dev/shm when it exists, so that the disk is not measured.
// Default WriterOptions (4 MiB chunks, library-default levels); reads open the file
// with the default OpenOptions (data section CRC checked) and visit every message.
//
// Run: mcap_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "navgraph/log/mcap.hpp"

namespace nl = navgraph::log;

namespace {

using Payloads = std::vector<std::vector<uint8_t>>;

std::vector<uint8_t> ReadFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + file.string());
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
}

// The UDP payloads of a classic libpcap file: a 24-byte global header, then per packet
// a 16-byte record header (incl_len at bytes 8-11) and the frame, whose first 42 bytes
// are Ethernet (14), IPv4 (20) and UDP (8) headers. Only 1206-byte payloads (HDL-32E
// data packets) are kept.
Payloads HdlPackets() {
  const auto pcap =
      ReadFile(std::filesystem::path(NAVGRAPH_DATA_DIR) / "hdl32e/sample_velodyne_hdl32.pcap");
  Payloads out;
  size_t at = 24;
  while (at + 16 <= pcap.size()) {
    const uint32_t incl = pcap[at + 8] | pcap[at + 9] << 8 | pcap[at + 10] << 16 |
                          static_cast<uint32_t>(pcap[at + 11]) << 24;
    at += 16;
    if (at + incl > pcap.size()) break;
    if (incl == 42 + 1206) {
      out.emplace_back(pcap.begin() + at + 42, pcap.begin() + at + incl);
    }
    at += incl;
  }
  if (out.size() != 500) throw std::runtime_error("expected 500 HDL-32E packets in the pcap");
  return out;
}

Payloads KittiClouds() {
  Payloads out;
  for (int i = 0; i < 6; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "scans/kitti00/%06d.bin", i);
    auto scan = ReadFile(std::filesystem::path(NAVGRAPH_DATA_DIR) / name);
    scan.resize(100000 * 16);  // 1.6 MB: a full HDL-32E revolution is about this size
    out.push_back(std::move(scan));
  }
  return out;
}

const Payloads& Data(int which) {
  static const Payloads packets = HdlPackets();
  static const Payloads clouds = KittiClouds();
  return which == 0 ? packets : clouds;
}

std::filesystem::path BenchFile(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
  return dir / ("navgraph_mcap_bench_" + std::to_string(::getpid()) + "_" + name + ".mcap");
}

uint64_t PayloadBytes(const Payloads& p) {
  uint64_t n = 0;
  for (const auto& m : p) n += m.size();
  return n;
}

void WriteLog(const std::filesystem::path& file, const Payloads& payloads, nl::Compression c) {
  nl::WriterOptions options;
  options.compression = c;
  nl::McapWriter w(file, options);
  const uint16_t channel = w.AddChannel("/data", "binary", 0);
  uint64_t t = 1'000'000'000;
  uint32_t seq = 0;
  for (const auto& m : payloads) {
    w.Write(channel, seq++, t, t, m);
    t += 552'000;  // HDL-32E packet period, 552 us
  }
  w.Close();
}

void Configure(benchmark::State& state, const Payloads& payloads, const std::filesystem::path& f) {
  const double payload = static_cast<double>(PayloadBytes(payloads));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * payload));
  state.counters["ratio"] = payload / static_cast<double>(std::filesystem::file_size(f));
}

void BM_Write(benchmark::State& state) {
  const Payloads& payloads = Data(static_cast<int>(state.range(0)));
  const auto c = static_cast<nl::Compression>(state.range(1));
  const auto file = BenchFile("write");
  for (auto _ : state) WriteLog(file, payloads, c);
  Configure(state, payloads, file);
  std::filesystem::remove(file);
}

void BM_Read(benchmark::State& state) {
  const Payloads& payloads = Data(static_cast<int>(state.range(0)));
  const auto file = BenchFile("read");
  WriteLog(file, payloads, static_cast<nl::Compression>(state.range(1)));
  for (auto _ : state) {
    nl::McapReader reader(file);
    uint64_t sum = 0;
    reader.ReadMessages({}, [&](const nl::MessageView& m) {
      sum += m.data.size() + m.data[m.data.size() / 2];
      return true;
    });
    benchmark::DoNotOptimize(sum);
    if (!reader.complete()) state.SkipWithError("the file did not read back complete");
  }
  Configure(state, payloads, file);
  std::filesystem::remove(file);
}

void Grid(benchmark::internal::Benchmark* b) {
  b->ArgNames({"payload", "compression"});
  for (int payload : {0, 1}) {
    for (int c : {0, 1, 2}) b->Args({payload, c});
  }
  b->Unit(benchmark::kMillisecond)->UseRealTime();  // MB/s per wall second, I/O included
}

}  // namespace

BENCHMARK(BM_Write)->Apply(Grid);
BENCHMARK(BM_Read)->Apply(Grid);
BENCHMARK_MAIN();
