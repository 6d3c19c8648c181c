// The HDL-32E driver on the real capture (500 packets, 0.276 s of data), one core:
//
//   Velodyne/Assemble    packet bytes (preloaded) -> decoded, gated points -> assembled
//                        revolutions (partials kept, so every point is copied into a
//                        cloud): the work of the velodyne.decoder node
//   Velodyne/DecodeOnly  PacketDecoder alone, the output vector reused
//   Velodyne/PcapReader  the capture parsed from memory into UDP datagrams (libpcap)
//   Velodyne/PlainDecode the anchor: a plain decoder of the same packets, written here
//                        the obvious way (flag check, one sin/cos lookup per block,
//                        elevation table, 1 m gate, push_back into a reused vector; no
//                        per-laser azimuth interpolation, no point times, no revolutions)
//
// packets_per_second and points_per_second are rates over all iterations. The sensor
// sends ≈1808 packets/s; the target for Assemble is ≥ 300 × that (542k packets/s).
//
// The machine is shared: compare Assemble with PlainDecode in the same run, e.g.
//   velodyne_bench --benchmark_min_time=1 --benchmark_repetitions=5
//                  --benchmark_enable_random_interleaving=true
//                  --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstring>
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

// The anchor. Elevations of the HDL-32E in firing order (laser k: -30.67 + 1.33 * j,
// interleaved as the User's Manual lists them).
void BM_PlainDecode(benchmark::State& state) {
  const auto& packets = Packets();
  std::array<float, 32> cos_el{}, sin_el{};
  for (int k = 0; k < 32; ++k) {
    const int j = k % 2 == 0 ? k / 2 : 16 + k / 2;  // -30.67, -9.33, -29.33, -8.00, ...
    const double el = (-30.67 + 1.3333 * j) * M_PI / 180.0;
    cos_el[k] = static_cast<float>(std::cos(el));
    sin_el[k] = static_cast<float>(std::sin(el));
  }
  static std::vector<float> cos_az(36000), sin_az(36000);
  for (int a = 0; a < 36000; ++a) {
    cos_az[a] = static_cast<float>(std::cos(a * M_PI / 18000.0));
    sin_az[a] = static_cast<float>(std::sin(a * M_PI / 18000.0));
  }
  std::vector<msgs::Point> points;
  points.reserve(packets.size() * 384);
  uint64_t n_packets = 0, n_points = 0;
  for (auto _ : state) {
    points.clear();
    for (const auto& p : packets) {
      const uint8_t* b = p.payload.data();
      for (int blk = 0; blk < 12; ++blk, b += 100) {
        if (b[0] != 0xFF || b[1] != 0xEE) continue;
        uint16_t az;
        std::memcpy(&az, b + 2, 2);
        if (az >= 36000) continue;
        for (int k = 0; k < 32; ++k) {
          uint16_t raw;
          std::memcpy(&raw, b + 4 + 3 * k, 2);
          const float r = raw * 0.002f;
          if (r < 1.0f) continue;
          msgs::Point pt;
          pt.x = r * cos_el[k] * cos_az[az];
          pt.y = -r * cos_el[k] * sin_az[az];
          pt.z = r * sin_el[k];
          pt.intensity = b[4 + 3 * k + 2];
          pt.ring = static_cast<uint16_t>(k);
          points.push_back(pt);
        }
      }
    }
    benchmark::DoNotOptimize(points.data());
    n_packets += packets.size();
    n_points += points.size();
  }
  SetRates(state, n_packets, n_points);
}
BENCHMARK(BM_PlainDecode)->Name("Velodyne/PlainDecode")->Unit(benchmark::kMicrosecond);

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
