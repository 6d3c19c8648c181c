// The HDL-32E driver on the real capture (500 packets, 0.276 s of data), one core:
//
//   Velodyne/Assemble    packet bytes (preloaded) -> decoded, gated points -> assembled
//                        revolutions (partials kept, so every point is copied into a
//                        cloud): the work of the velodyne.decoder node
//   Velodyne/DecodeOnly  PacketDecoder alone, the output vector reused
//   Velodyne/PcapReader  the capture parsed from memory into UDP datagrams (libpcap)
//
// packets_per_second and points_per_second are rates over all iterations. The sensor
// sends ≈1808 packets/s; the target for Assemble is ≥ 300 × that (542k packets/s).
//
// Run: velodyne_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>
#include <vector>

#include "net/pcap_file.hpp"
#include "velodyne/hdl32e.hpp"

#ifndef NAVGRAPH_DATA_DIR
#error "NAVGRAPH_DATA_DIR must name the shared data directory (../shared/data from the repo root)"
#endif

namespace navgraph {
namespace {

constexpr char kCapture[] = NAVGRAPH_DATA_DIR "/hdl32e/sample_velodyne_hdl32.pcap";

const std::vector<net::UdpDatagram>& Packets() {
  static const std::vector<net::UdpDatagram> packets =
      net::ReadUdpDatagrams(kCapture, {.destination_port = 2368});
  return packets;
}

void SetRates(benchmark::State& state, uint64_t packets, uint64_t points) {
  state.counters["packets_per_second"] =
      benchmark::Counter(static_cast<double>(packets), benchmark::Counter::kIsRate);
  state.counters["points_per_second"] =
      benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate);
}

void BM_Assemble(benchmark::State& state) {
  const auto& packets = Packets();
  uint64_t n_packets = 0, n_points = 0;
  std::vector<velodyne::Revolution> done;
  for (auto _ : state) {
    // A fresh assembler per pass (cheap: the sin/cos table is shared), so that every
    // pass sees the capture's own time order.
    velodyne::RevolutionAssembler assembler({.emit_partial = true}, {});
    done.clear();
    for (const auto& p : packets) assembler.Add(p.payload, p.stamp_ns, &done);
    if (auto last = assembler.Flush()) done.push_back(std::move(*last));
    benchmark::DoNotOptimize(done.data());
    n_packets += packets.size();
    n_points += assembler.stats().points;
  }
  SetRates(state, n_packets, n_points);
}
BENCHMARK(BM_Assemble)->Name("Velodyne/Assemble")->Unit(benchmark::kMicrosecond);

void BM_DecodeOnly(benchmark::State& state) {
  const auto& packets = Packets();
  velodyne::PacketDecoder decoder;
  std::vector<msgs::Point> points;
  points.reserve(12 * 32);
  velodyne::DecodedPacket info;
  uint64_t n_packets = 0, n_points = 0;
  for (auto _ : state) {
    for (const auto& p : packets) {
      points.clear();
      decoder.Decode(p.payload, &points, &info);
      benchmark::DoNotOptimize(points.data());
      n_points += points.size();
    }
    n_packets += packets.size();
  }
  SetRates(state, n_packets, n_points);
}
BENCHMARK(BM_DecodeOnly)->Name("Velodyne/DecodeOnly")->Unit(benchmark::kMicrosecond);

void BM_PcapReader(benchmark::State& state) {
  std::ifstream in(kCapture, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  uint64_t n_packets = 0;
  net::UdpDatagram d;
  for (auto _ : state) {
    net::PcapReader reader(bytes, "capture");
    while (reader.Next(&d)) {
      benchmark::DoNotOptimize(d.payload.data());
      ++n_packets;
    }
  }
  state.counters["packets_per_second"] =
      benchmark::Counter(static_cast<double>(n_packets), benchmark::Counter::kIsRate);
  state.counters["bytes_per_second"] = benchmark::Counter(
      static_cast<double>(bytes.size() * state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PcapReader)->Name("Velodyne/PcapReader")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace navgraph

BENCHMARK_MAIN();
