// Scoring the SVM human classifier (Sec. 4.1) per revolution: our Eigen batch decision
// function head to head with OpenCV's cv::ml::SVM::predict on the same model and inputs.
//
//   Classifier/EigenBatch/<n>       HumanClassifier::Score: all n samples against all support
//                                   vectors as one float matrix product (one thread)
//   Classifier/OpenCvPerRow/<n>     SVM::predict(RAW_OUTPUT) one row at a time, as a node
//                                   scoring cluster by cluster would call it (one thread)
//   Classifier/OpenCvBatch/<n>      SVM::predict(RAW_OUTPUT) on the n x dims matrix, which
//                                   OpenCV spreads over its own thread pool
//   Classifier/OpenCvBatch1T/<n>    the same with cv::setNumThreads(1)
//
// Every variant standardises the raw features first (the same code). The model: 342
// dimensions (the paper's Table 1), an RBF C-SVC trained on two overlapping Gaussian blobs so
// that about 500 samples are support vectors; `support_vectors` reports the count.
// n = 20 is a quiet street scene's clusters per revolution, 200 a crowded one.
// items_per_second is samples scored per second.
//
//   Classifier/Train/<n>            TrainHumanClassifier with the default config on n
//                                   samples (one run per repetition)
//
// Run: perception_classifier_bench --benchmark_filter='Classifier/(Eigen|OpenCv)'
//        --benchmark_min_time=0.2 --benchmark_repetitions=5
//        --benchmark_report_aggregates_only=true
//      perception_classifier_bench --benchmark_filter=Classifier/Train

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

#include "perception/svm_classifier.hpp"
#include "perception/svm_training.hpp"

namespace navgraph {
namespace {

using perception::HumanClassifier;

constexpr int kDims = 342;

// Two unit-spread Gaussian blobs `separation` apart; every fourth sample is a person.
perception::TrainingSet Blobs(int n, double separation, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  perception::TrainingSet set;
  set.dims = kDims;
  const auto offset = static_cast<float>(separation / (2.0 * std::sqrt(kDims)));
  for (int i = 0; i < n; ++i) {
    const int label = i % 4 == 0;
    for (int d = 0; d < kDims; ++d) set.features.push_back(noise(rng) + (label ? offset : -offset));
    set.labels.push_back(label);
  }
  return set;
}

struct Fixture {
  HumanClassifier model;
  perception::TrainingSet inputs;
};

const Fixture& GetFixture() {
  static const Fixture fixture = [] {
    perception::SvmTrainConfig config;
    config.c_grid = {10.0};
    config.gamma_grid = {1.0};
    config.folds = 2;
    Fixture f;
    f.model = perception::TrainHumanClassifier(Blobs(560, 2.0, 21), "bench.blobs.v1:x=342", config);
    f.inputs = Blobs(200, 2.0, 22);
    return f;
  }();
  return fixture;
}

std::span<const float> Inputs(int n) {
  return {GetFixture().inputs.features.data(), static_cast<std::size_t>(n) * kDims};
}

void SetCounters(benchmark::State& state, int n) {
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["support_vectors"] = GetFixture().model.info().support_vectors;
}

void BM_EigenBatch(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const HumanClassifier& model = GetFixture().model;
  std::vector<double> decisions(n);
  for (auto _ : state) {
    model.Score(Inputs(n), n, decisions, {});
    benchmark::DoNotOptimize(decisions.data());
    benchmark::ClobberMemory();
  }
  SetCounters(state, n);
}

void RunOpenCv(benchmark::State& state, HumanClassifier::OpenCvPredict mode, int threads) {
  const int n = static_cast<int>(state.range(0));
  const HumanClassifier& model = GetFixture().model;
  std::vector<double> decisions(n);
  const int previous = cv::getNumThreads();
  if (threads > 0) cv::setNumThreads(threads);
  for (auto _ : state) {
    model.DecisionsOpenCv(Inputs(n), n, decisions, mode);
    benchmark::DoNotOptimize(decisions.data());
    benchmark::ClobberMemory();
  }
  cv::setNumThreads(previous);
  SetCounters(state, n);
  state.counters["cv_threads"] = threads > 0 ? threads : previous;
}

void BM_OpenCvPerRow(benchmark::State& state) {
  RunOpenCv(state, HumanClassifier::OpenCvPredict::kPerRow, 0);
}
void BM_OpenCvBatch(benchmark::State& state) {
  RunOpenCv(state, HumanClassifier::OpenCvPredict::kBatch, 0);
}
void BM_OpenCvBatch1T(benchmark::State& state) {
  RunOpenCv(state, HumanClassifier::OpenCvPredict::kBatch, 1);
}

// Train with the default SvmTrainConfig (4 C x 5 gamma, 5 folds: 101 SVM fits) on n
// samples of 342 dims, blobs 4 standard deviations apart. Once per repetition: seconds.
void BM_Train(benchmark::State& state) {
  const perception::TrainingSet set = Blobs(static_cast<int>(state.range(0)), 4.0, 31);
  perception::TrainReport report;
  for (auto _ : state) {
    HumanClassifier model =
        perception::TrainHumanClassifier(set, "bench.blobs.v1:x=342", {}, &report);
    benchmark::DoNotOptimize(model);
  }
  state.counters["support_vectors"] = report.support_vectors;
  state.counters["cv_auc"] = report.cv_auc;
}

BENCHMARK(BM_EigenBatch)
    ->Name("Classifier/EigenBatch")
    ->Arg(1)
    ->Arg(20)
    ->Arg(200)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCvPerRow)
    ->Name("Classifier/OpenCvPerRow")
    ->Arg(1)
    ->Arg(20)
    ->Arg(200)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCvBatch)
    ->Name("Classifier/OpenCvBatch")
    ->Arg(1)
    ->Arg(20)
    ->Arg(200)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_OpenCvBatch1T)
    ->Name("Classifier/OpenCvBatch1T")
    ->Arg(1)
    ->Arg(20)
    ->Arg(200)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Train)
    ->Name("Classifier/Train")
    ->Arg(500)
    ->Arg(1000)
    ->Iterations(1)
    ->Unit(benchmark::kSecond);

}  // namespace
}  // namespace navgraph

BENCHMARK_MAIN();
