// The simulator's speed as a real-time factor, one core (docs/performance.md):
//
//   Sim/Lidar          the HDL-32E alone (packets ray-cast and encoded) in the default
//                      scenario's city, the crowd frozen out (static world): the issue's
//                      figure, target ≥ 10× real time
//   Sim/LidarCrowd     the same with the 40 pedestrians and 4 cars moving (their geometry
//                      rebuilt every 5 ms)
//   Sim/AllMessages    the whole simulation (LIDAR, crowd, wheels, gyro, GNSS, truth)
//                      turned into the engine's messages (the real decoders on the lines,
//                      the labels through the twin assemblers), as drivers.sim emits them
// real_time_factor = simulated seconds per wall second (the sensor: 1.0); rays_per_second
// counts the LIDAR's firings (1808 × 384 per simulated second).
//
//   sim_bench --benchmark_min_time=1 --benchmark_repetitions=5
//             --benchmark_report_aggregates_only=true
// The world is built once per benchmark (not timed); each iteration simulates one
// second, continuing along the route.

#include <benchmark/benchmark.h>

#include <memory>

#include "sim/core/messages.hpp"
#include "sim/core/scenario.hpp"
#include "sim/core/simulator.hpp"

#ifndef NAVGRAPH_SOURCE_DIR
#error "NAVGRAPH_SOURCE_DIR must name the repository"
#endif

namespace navgraph::sim {
namespace {

class NullSink final : public SimSink {
 public:
  void OnLidar(const LidarPacket& p, int64_t) override { returns += p.returns; }
  void OnWheel(std::string_view, int64_t) override {}
  void OnGyro(std::string_view, int64_t) override {}
  void OnGnss(std::span<const std::string>, int64_t) override {}
  void OnTruth(const RobotState&, const Eigen::Isometry3d&, int64_t) override {}
  void OnActors(std::span<const ActorState>, int64_t) override {}
  uint64_t returns = 0;
};

Scenario Default(bool crowd) {
  Scenario s = LoadScenario(NAVGRAPH_SOURCE_DIR "/graphs/scenarios/default.yaml");
  s.crowd_enabled = crowd;
  s.duration = 0.0;
  return s;
}

void Run(benchmark::State& state, Simulator& sim, SimSink& sink) {
  const double t0 = sim.time();
  for (auto _ : state) sim.RunUntil(sim.time() + 1.0, sink);
  const double simulated = sim.time() - t0;
  state.counters["real_time_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
  state.counters["rays_per_second"] =
      benchmark::Counter(simulated * 1808.4 * 384, benchmark::Counter::kIsRate);
}

void BM_Lidar(benchmark::State& state) {
  Simulator sim(Default(false));
  NullSink sink;
  Run(state, sim, sink);
  state.counters["triangles"] = static_cast<double>(sim.mesh().size());
}

void BM_LidarCrowd(benchmark::State& state) {
  Simulator sim(Default(true));
  NullSink sink;
  Run(state, sim, sink);
}

void BM_AllMessages(benchmark::State& state) {
  Simulator sim(Default(true));
  uint64_t messages = 0;
  MessageOutputs o;
  o.packet = [&](auto) { ++messages; };
  o.odometry = [&](auto) { ++messages; };
  o.imu = [&](auto) { ++messages; };
  o.fix = [&](auto) { ++messages; };
  o.pose = [&](auto) { ++messages; };
  o.labels = [&](auto) { ++messages; };
  o.actors = [&](auto) { ++messages; };
  MessageSink sink(sim, std::move(o));
  Run(state, sim, sink);
  benchmark::DoNotOptimize(messages);
}

BENCHMARK(BM_Lidar)->Name("Sim/Lidar")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LidarCrowd)->Name("Sim/LidarCrowd")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_AllMessages)->Name("Sim/AllMessages")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace navgraph::sim

BENCHMARK_MAIN();
