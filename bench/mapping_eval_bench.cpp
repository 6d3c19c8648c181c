// Speed of navgraph eval's map metrics (docs/mapping-eval.md): closest-triangle queries of
// map points against the small scenario's world mesh (Embree rtcPointQuery, oneTBB over the
// points), by point count and query radius; and the pedestrian-box test.
//   build/bench/mapping_eval_bench --benchmark_min_time=1
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "mapping/eval/dynamic_points.hpp"
#include "mapping/eval/surface_distance.hpp"
#include "sim/core/scenario.hpp"
#include "sim/core/simulator.hpp"

namespace {

using namespace navgraph;

struct World {
  std::unique_ptr<sim::Simulator> sim;
  std::unique_ptr<mapping::SurfaceDistance> index;
  std::vector<Eigen::Vector3f> points;  // on random triangles, ±0.3 m off them
};

World& TheWorld() {
  static World w = [] {
    World x;
    x.sim = std::make_unique<sim::Simulator>(
        sim::LoadScenario(NAVGRAPH_SOURCE_DIR "/graphs/scenarios/small.yaml"));
    const auto& m = x.sim->mesh();
    x.index = std::make_unique<mapping::SurfaceDistance>(m.vertices, m.triangles);
    std::mt19937 rng(1);
    std::uniform_int_distribution<size_t> tri(0, m.size() - 1);
    std::uniform_real_distribution<float> u(0.f, 1.f), off(-0.3f, 0.3f);
    x.points.resize(4'000'000);
    for (auto& p : x.points) {
      const auto& t = m.triangles[tri(rng)];
      float a = u(rng), b = u(rng);
      if (a + b > 1) a = 1 - a, b = 1 - b;
      p = m.vertices[t[0]] + a * (m.vertices[t[1]] - m.vertices[t[0]]) +
          b * (m.vertices[t[2]] - m.vertices[t[0]]) + Eigen::Vector3f(off(rng), off(rng), off(rng));
    }
    return x;
  }();
  return w;
}

void BM_SurfaceDistance(benchmark::State& state) {
  World& w = TheWorld();
  const size_t n = static_cast<size_t>(state.range(0));
  const float radius = static_cast<float>(state.range(1)) / 10.f;
  std::vector<mapping::ClosestTriangle> out(n);
  const std::span<const Eigen::Vector3f> pts(w.points.data(), n);
  for (auto _ : state) {
    w.index->Query(pts, radius, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
  state.counters["triangles"] = static_cast<double>(w.index->triangles());
}
BENCHMARK(BM_SurfaceDistance)
    ->Args({1'000'000, 10})
    ->Args({4'000'000, 10})
    ->Args({1'000'000, 3})
    ->Args({1'000'000, 50})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_BuildIndex(benchmark::State& state) {
  World& w = TheWorld();
  const auto& m = w.sim->mesh();
  for (auto _ : state) {
    mapping::SurfaceDistance index(m.vertices, m.triangles);
    benchmark::DoNotOptimize(&index);
  }
  state.counters["triangles"] = static_cast<double>(m.size());
}
BENCHMARK(BM_BuildIndex)->Unit(benchmark::kMillisecond)->UseRealTime();

// 40 pedestrians walking for 30 min at 10 Hz (720 k samples) over the points' area, all
// points candidates (the worst case: every point farther than 0.15 m from the world).
void BM_DynamicPoints(benchmark::State& state) {
  World& w = TheWorld();
  const size_t n = 1'000'000;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> x(-150, 150), h(-M_PI, M_PI);
  std::vector<mapping::ActorSample> actors;
  for (uint32_t id = 0; id < 40; ++id) {
    Eigen::Vector3d p(x(rng), x(rng), 0);
    const double heading = h(rng);
    for (int k = 0; k < 18000; ++k) {
      mapping::ActorSample a;
      a.stamp_ns = k * 100'000'000LL;
      a.id = id;
      a.position = p;
      a.heading = heading;
      actors.push_back(a);
      p += 0.14 * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
      if (std::abs(p.x()) > 150 || std::abs(p.y()) > 150) p = Eigen::Vector3d(x(rng), x(rng), 0);
    }
  }
  const std::vector<float> far(n, 1e9f);
  const std::span<const Eigen::Vector3f> pts(w.points.data(), n);
  size_t found = 0;
  for (auto _ : state) {
    const auto r = mapping::FindDynamicPoints(pts, far, actors);
    found = r.pedestrian_points;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
  state.counters["actor_samples"] = static_cast<double>(actors.size());
  state.counters["found"] = static_cast<double>(found);
}
BENCHMARK(BM_DynamicPoints)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
