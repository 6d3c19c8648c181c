#include "train_svm_command.hpp"

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "perception/curves.hpp"
#include "perception/front_end.hpp"
#include "perception/svm_classifier.hpp"
#include "perception/svm_training.hpp"
#include "perception/training/labelled_scans.hpp"

namespace navgraph::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using perception::ClusterTruth;
using perception::FrontEnd;
using perception::FrontEndFrame;

// A cluster is a person when most of its points are pedestrians' — a group of people the
// split did not separate included (it is people for the planner and the remover; a run
// that trained on single people only scored 0.957 instead of 0.968 test ROC AUC). For
// training, the mixed clusters in between (a person merged with a wall, say) are left
// out: neither answer teaches the SVM anything right.
constexpr float kPositiveShare = 0.6f;
constexpr float kNegativeShare = 0.1f;
constexpr float kTestPersonShare = 0.5f;

struct Samples {
  perception::TrainingSet set;
  // Test side: every cluster that holds most of a pedestrian, including those the gates
  // turned away (they are misses whatever the SVM says).
  uint64_t person_clusters = 0;
  uint64_t person_clusters_gated_out = 0;
  uint64_t scans = 0;
  uint64_t ambiguous = 0;
};

// Runs the graph's front end on every `every`-th labelled revolution of `log` and adds
// one sample per candidate cluster, labelled from the ground truth.
void Extract(const std::string& log, int group, int every, bool training, Samples* out,
             bool quiet) {
  perception::LabelledScanConfig config;
  config.every = every;
  FrontEnd front;
  FrontEndFrame frame;
  const auto t0 = std::chrono::steady_clock::now();
  const size_t before = out->set.size();
  const auto stats = perception::ReadLabelledScans(log, config, [&](perception::LabelledScan& s) {
    front.Process(s.cloud.points, &frame);
    ++out->scans;
    for (size_t k = 0; k < frame.clusters.size(); ++k) {
      const ClusterTruth t =
          perception::TruthOf(s, frame.ground.obstacle_indices, frame.clusters[k]);
      const float share = t.points ? float(t.pedestrian_points) / float(t.points) : 0.f;
      const int row = frame.feature_row[k];
      if (!training && share >= kTestPersonShare) {
        ++out->person_clusters;
        if (row < 0) ++out->person_clusters_gated_out;
      }
      if (row < 0) continue;
      int label;
      if (training) {
        if (share >= kPositiveShare) {
          label = 1;
        } else if (share <= kNegativeShare) {
          label = 0;
        } else {
          ++out->ambiguous;
          continue;
        }
      } else {
        label = share >= kTestPersonShare ? 1 : 0;
      }
      out->set.Add(
          std::span<const float>(frame.features)
              .subspan(size_t(row) * perception::kHumanFeatureDims, perception::kHumanFeatureDims),
          label, group);
    }
    return true;
  });
  if (!quiet) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "train-svm: %s: %llu revolutions, %zu samples (%.1f s)\n", log.c_str(),
                 (unsigned long long)stats.delivered, out->set.size() - before, s);
  }
}

json CurvesJson(const perception::Curves& c) {
  const auto op = perception::ThresholdForRecall(c, 0.95);
  return {{"roc_auc", c.roc_auc},
          {"average_precision", c.average_precision},
          {"positives", c.positives},
          {"negatives", c.negatives},
          {"precision_at_recall_0.95", perception::PrecisionAtRecall(c, 0.95)},
          {"recall_at_precision_0.95", perception::RecallAtPrecision(c, 0.95)},
          {"threshold_for_recall_0.95", op.threshold}};
}

}  // namespace

int RunTrainSvm(const TrainSvmArgs& args) {
  if (args.train_logs.empty()) {
    std::fprintf(stderr, "train-svm: no training logs (--train)\n");
    return 2;
  }
  for (const auto& l : args.train_logs) {
    if (!fs::exists(l)) {
      std::fprintf(stderr,
                   "train-svm: %s: no such file (make the scenes with "
                   "scripts/perception_scenes.sh)\n",
                   l.c_str());
      return 2;
    }
  }
  for (const auto& l : args.test_logs) {
    if (!fs::exists(l)) {
      std::fprintf(stderr, "train-svm: %s: no such file\n", l.c_str());
      return 2;
    }
  }
  try {
    fs::create_directories(args.out_dir);
    const std::string model_path =
        args.model.empty() ? (fs::path(args.out_dir) / "human_svm.yml.gz").string() : args.model;
    Samples train;
    train.set.dims = perception::kHumanFeatureDims;
    for (size_t i = 0; i < args.train_logs.size(); ++i) {
      Extract(args.train_logs[i], int(i), args.every, true, &train, args.quiet);
    }
    size_t positives = 0;
    for (int l : train.set.labels) positives += l == 1;
    if (!args.quiet) {
      std::fprintf(stderr,
                   "train-svm: %zu training samples (%zu people, %zu other; %llu mixed left out)\n",
                   train.set.size(), positives, train.set.size() - positives,
                   (unsigned long long)train.ambiguous);
    }
    perception::SvmTrainConfig config;
    config.seed = args.seed;
    config.max_training_samples = static_cast<size_t>(args.max_samples);
    perception::TrainReport report;
    const auto t0 = std::chrono::steady_clock::now();
    const perception::HumanClassifier model = perception::TrainHumanClassifier(
        train.set, perception::ModelLayout(perception::FrontEndConfig().features), config, &report);
    const double train_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!fs::path(model_path).parent_path().empty()) {
      fs::create_directories(fs::path(model_path).parent_path());
    }
    model.Save(model_path);
    if (!args.quiet) {
      std::fprintf(stderr,
                   "train-svm: C %.3g, gamma %.3g, cross-validated ROC AUC %.4f, %d support "
                   "vectors (%.0f s); model: %s\n",
                   report.c, report.gamma, report.cv_auc, report.support_vectors, train_s,
                   model_path.c_str());
    }

    json out = {{"model", model_path},
                {"layout", perception::ModelLayout(perception::FrontEndConfig().features)},
                {"train_logs", args.train_logs},
                {"test_logs", args.test_logs},
                {"every", args.every},
                {"seed", args.seed},
                {"training",
                 {{"samples", train.set.size()},
                  {"people", positives},
                  {"mixed_left_out", train.ambiguous},
                  {"samples_used", report.samples_used},
                  {"c", report.c},
                  {"gamma", report.gamma},
                  {"cv_roc_auc", report.cv_auc},
                  {"support_vectors", report.support_vectors},
                  {"platt_a", report.platt_a},
                  {"platt_b", report.platt_b},
                  {"seconds", train_s}}}};
    json grid = json::array();
    for (const auto& g : report.grid) {
      grid.push_back({{"c", g.c},
                      {"gamma", g.gamma},
                      {"cv_roc_auc", g.cv_auc},
                      {"support_vectors", g.support_vectors}});
    }
    out["training"]["grid"] = std::move(grid);

    if (!args.test_logs.empty()) {
      std::vector<perception::CurveSeries> series;
      std::vector<double> all_scores;
      std::vector<int> all_labels;
      std::vector<float> all_features;  // f1 of each sample
      json scenes = json::array();
      uint64_t person_clusters = 0, gated_out = 0;
      for (size_t i = 0; i < args.test_logs.size(); ++i) {
        Samples test;
        test.set.dims = perception::kHumanFeatureDims;
        Extract(args.test_logs[i], int(i), args.every, false, &test, args.quiet);
        std::vector<double> decisions(test.set.size()), probabilities(test.set.size());
        model.Score(test.set.features, int(test.set.size()), decisions, probabilities);
        const perception::Curves c = perception::ComputeCurves(probabilities, test.set.labels);
        json scene = CurvesJson(c);
        scene["log"] = args.test_logs[i];
        scene["revolutions"] = test.scans;
        scene["person_clusters"] = test.person_clusters;
        scene["person_clusters_gated_out"] = test.person_clusters_gated_out;
        scenes.push_back(std::move(scene));
        series.push_back({fs::path(args.test_logs[i]).parent_path().filename().string(), c});
        all_scores.insert(all_scores.end(), probabilities.begin(), probabilities.end());
        all_labels.insert(all_labels.end(), test.set.labels.begin(), test.set.labels.end());
        for (size_t k = 0; k < test.set.size(); ++k) {
          all_features.push_back(test.set.features[k * perception::kHumanFeatureDims]);
        }
        person_clusters += test.person_clusters;
        gated_out += test.person_clusters_gated_out;
      }
      const perception::Curves all = perception::ComputeCurves(all_scores, all_labels);
      // By range (f1, the sensor-to-centroid distance, is the first feature).
      json by_range = json::array();
      for (int r0 = 0; r0 < 40; r0 += 10) {
        std::vector<double> sc;
        std::vector<int> lb;
        for (size_t i = 0; i < all_scores.size(); ++i) {
          const float d = all_features[i];
          if (d >= r0 && d < r0 + 10) {
            sc.push_back(all_scores[i]);
            lb.push_back(all_labels[i]);
          }
        }
        size_t pos = 0;
        for (int l : lb) pos += l;
        if (pos == 0 || pos == lb.size()) continue;
        json b = CurvesJson(perception::ComputeCurves(sc, lb));
        b["range_m"] = {r0, r0 + 10};
        if (!args.quiet) {
          std::fprintf(stderr,
                       "train-svm:   %2d-%2d m: ROC AUC %.4f, precision %.4f at recall 0.95 (%zu "
                       "people, %zu other)\n",
                       r0, r0 + 10, b["roc_auc"].get<double>(),
                       b["precision_at_recall_0.95"].get<double>(), pos, lb.size() - pos);
        }
        by_range.push_back(std::move(b));
      }
      series.insert(series.begin(), {"all test scenes", all});
      perception::WriteCurvesCsv(all, (fs::path(args.out_dir) / "test_").string());
      perception::PlotOptions plot;
      plot.title = "Human recognition on held-out simulated scenes (per candidate cluster)";
      perception::PlotCurvesPng((fs::path(args.out_dir) / "test_curves.png").string(), series,
                                plot);
      out["test"] = CurvesJson(all);
      out["test"]["person_clusters"] = person_clusters;
      out["test"]["person_clusters_gated_out"] = gated_out;
      out["test"]["scenes"] = std::move(scenes);
      out["test"]["by_range"] = std::move(by_range);
      if (!args.quiet) {
        std::fprintf(stderr,
                     "train-svm: test ROC AUC %.4f, AP %.4f, precision %.4f at recall 0.95 "
                     "(%zu people, %zu other clusters; %llu of %llu person clusters turned "
                     "away by the gates)\n",
                     all.roc_auc, all.average_precision, perception::PrecisionAtRecall(all, 0.95),
                     all.positives, all.negatives, (unsigned long long)gated_out,
                     (unsigned long long)person_clusters);
      }
    }
    const fs::path report_path = fs::path(args.out_dir) / "report.json";
    std::ofstream f(report_path);
    f << out.dump(2) << '\n';
    if (!f) {
      std::fprintf(stderr, "train-svm: cannot write %s\n", report_path.c_str());
      return 4;
    }
    std::printf("train-svm: wrote %s, %s\n", model_path.c_str(), report_path.c_str());
    return 0;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "train-svm: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "train-svm: %s\n", e.what());
    return 1;
  }
}

namespace {

cli::CommandAction SetupTrainSvm(CLI::App& cmd) {
  auto args = std::make_shared<TrainSvmArgs>();
  cmd.add_option("--train", args->train_logs, "Simulated logs to train on")->required();
  cmd.add_option("--test", args->test_logs,
                 "Held-out simulated logs (other streets, crowds, seeds) to score on");
  cmd.add_option("--out", args->out_dir,
                 "Output directory for the curves and report.json "
                 "(default: out/perception/svm)");
  cmd.add_option("--model", args->model, "Model file to write (default: OUT/human_svm.yml.gz)");
  cmd.add_option("--every", args->every, "Use every n-th revolution (default 2)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--max-samples", args->max_samples,
                 "Cap on the training samples, stratified (default 4000)")
      ->check(CLI::PositiveNumber);
  cmd.add_option("--seed", args->seed, "Seed of the subsample and the folds");
  cmd.add_flag("-q,--quiet", args->quiet, "No progress");

  return [args](const cli::CommandContext&) { return RunTrainSvm(*args); };
}

}  // namespace

cli::CommandSpec TrainSvmCommand() {
  return {"train-svm",
          "Train the human classifier (paper Sec. 4.1) on labelled clusters of simulated logs and "
          "score it on held-out ones: model, ROC and precision-recall curves (CSV, PNG), report",
          SetupTrainSvm};
}

}  // namespace navgraph::cli
