// The whole perception of one HDL-32E revolution on one core (issue: median <= 10 ms):
// ground removal, clustering, stacked merge and split, candidate gates and features, SVM,
// tracking, human removal and the obstacle grid — the library calls the nodes of
// graphs/perception.yaml make, in sequence, without the engine. Each stage is also timed
// alone. Revolutions come from a simulated log (default: the main job's), loaded first.
//   build/bench/perception_pipeline_bench [--log FILE] [--scans N] [benchmark flags]
// The same graph with the engine, per node: bench/perception_pipeline.sh.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "perception/front_end.hpp"
#include "perception/human_remover.hpp"
#include "perception/obstacle_grid.hpp"
#include "perception/people_tracker.hpp"
#include "perception/svm_classifier.hpp"
#include "perception/training/labelled_scans.hpp"

namespace {

namespace perception = navgraph::perception;

std::string g_log = NAVGRAPH_SOURCE_DIR "/out/default/sim/sensors.mcap";
std::string g_model = NAVGRAPH_SOURCE_DIR "/graphs/models/human_svm.yml.gz";
int g_scans = 300;
std::vector<perception::LabelledScan> g_data;

const std::vector<perception::LabelledScan>& Data() {
  if (g_data.empty()) {
    perception::LabelledScanConfig c;
    c.skip = 100;  // past the start, where the robot stands still
    c.max_scans = g_scans;
    perception::ReadLabelledScans(g_log, c, [](perception::LabelledScan& s) {
      g_data.push_back(std::move(s));
      return true;
    });
  }
  return g_data;
}

struct Pipeline {
  perception::FrontEnd front;
  perception::FrontEndFrame frame;
  perception::HumanClassifier model;
  perception::PeopleTracker tracker;
  perception::HumanRemoverConfig remover;
  perception::RemovalResult removal;
  perception::ObstacleGridBuilder grid;
  perception::ObstacleGridResult grid_result;
  std::vector<perception::Observation> observations;
  perception::Clusters candidates;
  std::vector<double> probabilities;

  Pipeline()
      : model(perception::HumanClassifier::Load(
            g_model, perception::ModelLayout(perception::FrontEndConfig().features),
            perception::kHumanFeatureDims)) {
    perception::ObstacleGridConfig g;
    g.ground_z_fallback = -1.5f;
    grid = perception::ObstacleGridBuilder(g);
  }

  void Recognise(const perception::LabelledScan& s) {
    const int n = frame.candidates();
    probabilities.assign(n, 0.0);
    if (n > 0) model.Score(frame.features, n, {}, probabilities);
    perception::CandidateObservations(frame, probabilities, &observations, &candidates);
    const auto tracks = tracker.Update(s.cloud.header.stamp_ns, s.sensor_to_world, observations);
    const auto regions =
        perception::RegionsFromTracks(tracks, observations, frame.obstacles, candidates, remover);
    perception::RemoveHumans(s.cloud.points, regions, remover, &removal);
  }
};

void BM_WholeRevolution(benchmark::State& state) {
  const auto& data = Data();
  Pipeline p;
  size_t i = 0;
  for (auto _ : state) {
    const auto& s = data[i++ % data.size()];
    if (i % data.size() == 1) p.tracker.Reset();
    p.front.Process(s.cloud.points, &p.frame);
    p.Recognise(s);
    p.grid.Build(s.cloud.points, &p.grid_result);
    benchmark::DoNotOptimize(p.removal.kept.data());
  }
  state.counters["points"] = double(data[0].cloud.points.size());
}
BENCHMARK(BM_WholeRevolution)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FrontEnd(benchmark::State& state) {  // ground, clusters, merge, split, features
  const auto& data = Data();
  Pipeline p;
  size_t i = 0;
  for (auto _ : state) p.front.Process(data[i++ % data.size()].cloud.points, &p.frame);
}
BENCHMARK(BM_FrontEnd)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ObstacleGrid(benchmark::State& state) {
  const auto& data = Data();
  Pipeline p;
  size_t i = 0;
  for (auto _ : state) p.grid.Build(data[i++ % data.size()].cloud.points, &p.grid_result);
}
BENCHMARK(BM_ObstacleGrid)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--log") == 0 && i + 1 < argc) {
      g_log = argv[++i];
    } else if (std::strcmp(argv[i], "--scans") == 0 && i + 1 < argc) {
      g_scans = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--model") == 0 && i + 1 < argc) {
      g_model = argv[++i];
    } else {
      rest.push_back(argv[i]);
    }
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (Data().empty()) {
    std::fprintf(stderr, "%s: no labelled revolutions (run scripts/run_default.sh first)\n",
                 g_log.c_str());
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
