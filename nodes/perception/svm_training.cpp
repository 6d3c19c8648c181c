#include "perception/svm_training.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "navgraph/base/random.hpp"
#include "navgraph/base/violation.hpp"
#include "perception/curves.hpp"
#include "perception/svm_model.hpp"

namespace navgraph::perception {
namespace {

using internal::RbfDecision;
using internal::Scaling;
using internal::SvmModel;

// A seed must give the same subsample and folds everywhere: SplitMix64, not <random>'s
// distributions (navgraph/base/random.hpp).
using base::Shuffle;

// The standardisation of the given rows: their mean and 1 / standard deviation; a constant
// dimension gets scale 1 (it is 0 after the offset, on training data).
Scaling FitScaling(const TrainingSet& set, std::span<const std::size_t> rows) {
  const auto dims = static_cast<std::size_t>(set.dims);
  std::vector<double> mean(dims, 0.0);
  std::vector<double> var(dims, 0.0);
  for (std::size_t r : rows) {
    const float* x = set.features.data() + r * dims;
    for (std::size_t d = 0; d < dims; ++d) mean[d] += x[d];
  }
  for (double& m : mean) m /= static_cast<double>(rows.size());
  for (std::size_t r : rows) {
    const float* x = set.features.data() + r * dims;
    for (std::size_t d = 0; d < dims; ++d) {
      const double e = x[d] - mean[d];
      var[d] += e * e;
    }
  }
  Scaling scaling;
  scaling.offset.resize(dims);
  scaling.scale.resize(dims);
  for (std::size_t d = 0; d < dims; ++d) {
    const double sd = std::sqrt(var[d] / static_cast<double>(rows.size()));
    scaling.offset[d] = static_cast<float>(mean[d]);
    const bool constant = !(sd > 1e-12 * std::max(1.0, std::abs(mean[d])));
    scaling.scale[d] = constant ? 1.0f : static_cast<float>(1.0 / sd);
  }
  return scaling;
}

// Scaled rows of the training set as one n x dims CV_32F matrix.
cv::Mat ScaledRows(const TrainingSet& set, std::span<const std::size_t> rows,
                   const Scaling& scaling) {
  cv::Mat out(static_cast<int>(rows.size()), set.dims, CV_32F);
  const auto dims = static_cast<std::size_t>(set.dims);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    scaling.Apply(set.features.data() + rows[i] * dims, out.ptr<float>(static_cast<int>(i)));
  }
  return out;
}

cv::Mat Responses(const TrainingSet& set, std::span<const std::size_t> rows) {
  cv::Mat out(static_cast<int>(rows.size()), 1, CV_32S);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    out.at<int>(static_cast<int>(i)) = set.labels[rows[i]];
  }
  return out;
}

// One C-SVC with an RBF kernel on scaled samples and 0/1 responses.
cv::Ptr<cv::ml::SVM> TrainSvm(const cv::Mat& samples, const cv::Mat& responses, double c,
                              double gamma, const SvmTrainConfig& config) {
  cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
  svm->setType(cv::ml::SVM::C_SVC);
  svm->setKernel(cv::ml::SVM::RBF);
  svm->setC(c);
  svm->setGamma(gamma);
  svm->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS,
                                        config.max_iterations, config.epsilon));
  if (config.balance_classes) {
    const int n = responses.rows;
    const int positives = cv::countNonZero(responses);
    const int negatives = n - positives;
    // OpenCV's class i (labels in ascending order: 0 other, 1 person) gets C · weight[i].
    cv::Mat weights = (cv::Mat_<double>(2, 1) << n / (2.0 * negatives), n / (2.0 * positives));
    svm->setClassWeights(weights);
  }
  try {
    svm->train(cv::ml::TrainData::create(samples, cv::ml::ROW_SAMPLE, responses));
  } catch (const cv::Exception& e) {
    throw std::runtime_error("TrainHumanClassifier: OpenCV: " + e.err);
  }
  if (!svm->isTrained()) throw std::runtime_error("TrainHumanClassifier: OpenCV SVM not trained");
  return svm;
}

struct Platt {
  double a = 0;
  double b = 0;
};

// Platt (1999) with his smoothed targets, by the Newton method with backtracking line search
// of Lin, Lin, Weng (2007): minimises the cross-entropy of P = 1 / (1 + exp(a f + b)).
Platt FitPlatt(std::span<const double> f, std::span<const int> labels) {
  double prior1 = 0;
  for (int y : labels) prior1 += y;
  const double prior0 = static_cast<double>(labels.size()) - prior1;
  const double hi = (prior1 + 1.0) / (prior1 + 2.0);
  const double lo = 1.0 / (prior0 + 2.0);
  const auto objective = [&](double a, double b) {
    double value = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const double t = labels[i] == 1 ? hi : lo;
      const double z = f[i] * a + b;
      value += z >= 0 ? t * z + std::log1p(std::exp(-z)) : (t - 1.0) * z + std::log1p(std::exp(z));
    }
    return value;
  };
  constexpr int kMaxIterations = 100;
  constexpr double kMinStep = 1e-10;
  constexpr double kSigma = 1e-12;  // keeps the Hessian positive definite
  constexpr double kGradientTolerance = 1e-5;
  Platt p{0.0, std::log((prior0 + 1.0) / (prior1 + 1.0))};
  double value = objective(p.a, p.b);
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    double h11 = kSigma, h22 = kSigma, h21 = 0, g1 = 0, g2 = 0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const double t = labels[i] == 1 ? hi : lo;
      const double z = f[i] * p.a + p.b;
      // P and 1 − P without overflow.
      const double e = std::exp(-std::abs(z));
      const double prob = z >= 0 ? e / (1.0 + e) : 1.0 / (1.0 + e);
      const double d2 = prob * (1.0 - prob);
      h11 += f[i] * f[i] * d2;
      h22 += d2;
      h21 += f[i] * d2;
      const double d1 = t - prob;
      g1 += f[i] * d1;
      g2 += d1;
    }
    if (std::abs(g1) < kGradientTolerance && std::abs(g2) < kGradientTolerance) break;
    const double det = h11 * h22 - h21 * h21;
    const double da = -(h22 * g1 - h21 * g2) / det;
    const double db = -(-h21 * g1 + h11 * g2) / det;
    const double descent = g1 * da + g2 * db;
    double step = 1.0;
    for (; step >= kMinStep; step /= 2.0) {
      const double a = p.a + step * da;
      const double b = p.b + step * db;
      const double candidate = objective(a, b);
      if (candidate < value + 1e-4 * step * descent) {
        p = {a, b};
        value = candidate;
        break;
      }
    }
    if (step < kMinStep) break;  // no descent left: at the minimum within rounding
  }
  return p;
}

// Stratified subsample of at most max samples, ascending indices.
std::vector<std::size_t> Subsample(const TrainingSet& set, std::size_t max,
                                   base::SplitMix64Sequence& rng) {
  std::vector<std::size_t> by_class[2];
  for (std::size_t i = 0; i < set.size(); ++i) by_class[set.labels[i]].push_back(i);
  std::vector<std::size_t> used;
  if (set.size() <= max) {
    used.resize(set.size());
    for (std::size_t i = 0; i < used.size(); ++i) used[i] = i;
    return used;
  }
  const double share = static_cast<double>(by_class[1].size()) / static_cast<double>(set.size());
  std::size_t keep[2];
  keep[1] = std::clamp<std::size_t>(static_cast<std::size_t>(std::llround(share * max)), 2,
                                    std::min(by_class[1].size(), max - 2));
  keep[0] = std::min(by_class[0].size(), max - keep[1]);
  for (int c = 0; c < 2; ++c) {
    Shuffle(by_class[c], rng);
    used.insert(used.end(), by_class[c].begin(), by_class[c].begin() + keep[c]);
  }
  std::sort(used.begin(), used.end());
  return used;
}

// Fold of each used sample (by position in used). Without groups, each class is dealt round
// the folds in a shuffled order; with groups, whole groups go, largest first, to the fold
// that is emptiest relative to both class totals.
std::vector<int> AssignFolds(const TrainingSet& set, std::span<const std::size_t> used, int folds,
                             base::SplitMix64Sequence& rng, int* folds_used) {
  std::vector<int> fold(used.size(), 0);
  if (set.groups.empty()) {
    std::vector<std::size_t> by_class[2];
    for (std::size_t i = 0; i < used.size(); ++i) by_class[set.labels[used[i]]].push_back(i);
    std::size_t next = 0;
    for (int c = 1; c >= 0; --c) {
      Shuffle(by_class[c], rng);
      for (std::size_t i : by_class[c]) fold[i] = static_cast<int>(next++ % folds);
    }
    *folds_used = folds;
    return fold;
  }

  struct Group {
    std::vector<std::size_t> members;  // positions in used
    double positives = 0;
    double negatives = 0;
  };
  std::map<int, Group> by_id;  // ordered: the shuffle below starts from the same order
  double positives = 0;
  for (std::size_t i = 0; i < used.size(); ++i) {
    Group& g = by_id[set.groups[used[i]]];
    g.members.push_back(i);
    (set.labels[used[i]] == 1 ? g.positives : g.negatives) += 1;
    positives += set.labels[used[i]];
  }
  const double negatives = static_cast<double>(used.size()) - positives;
  std::vector<const Group*> groups;
  for (const auto& entry : by_id) groups.push_back(&entry.second);
  Shuffle(groups, rng);
  std::stable_sort(groups.begin(), groups.end(), [](const Group* a, const Group* b) {
    return a->members.size() > b->members.size();
  });
  *folds_used = std::min<int>(folds, static_cast<int>(groups.size()));
  std::vector<double> load_pos(*folds_used, 0.0);
  std::vector<double> load_neg(*folds_used, 0.0);
  for (const Group* g : groups) {
    int best = 0;
    double best_load = std::numeric_limits<double>::infinity();
    for (int f = 0; f < *folds_used; ++f) {
      const double load = (load_pos[f] + g->positives) / std::max(1.0, positives) +
                          (load_neg[f] + g->negatives) / std::max(1.0, negatives);
      if (load < best_load) {
        best_load = load;
        best = f;
      }
    }
    load_pos[best] += g->positives;
    load_neg[best] += g->negatives;
    for (std::size_t i : g->members) fold[i] = best;
  }
  return fold;
}

}  // namespace

// ---- TrainingSet and configs -------------------------------------------------------------

void TrainingSet::Add(std::span<const float> sample, int label, std::optional<int> group) {
  if (dims < 1 || sample.size() != static_cast<std::size_t>(dims)) {
    std::ostringstream out;
    out << "TrainingSet::Add: sample of " << sample.size() << " features, dims = " << dims;
    throw std::invalid_argument(out.str());
  }
  if (!labels.empty() && group.has_value() == groups.empty()) {
    throw std::invalid_argument("TrainingSet::Add: either every sample has a group or none has");
  }
  if (group) groups.push_back(*group);
  features.insert(features.end(), sample.begin(), sample.end());
  labels.push_back(label);
}

std::string Validate(const TrainingSet& set) {
  std::ostringstream out;
  const std::size_t n = set.size();
  if (set.dims < 1) base::AddViolation(out, "dims", set.dims, "dims >= 1");
  const bool sized = set.dims >= 1 && set.features.size() == n * static_cast<std::size_t>(set.dims);
  if (set.dims >= 1 && !sized) {
    base::AddViolation(out, "features.size()", set.features.size(),
                       "features.size() == labels.size() * dims = " +
                           std::to_string(n * static_cast<std::size_t>(set.dims)));
  }
  std::size_t counts[2] = {0, 0};
  for (std::size_t i = 0; i < n; ++i) {
    if (set.labels[i] != 0 && set.labels[i] != 1) {
      base::AddViolation(out, "labels[" + std::to_string(i) + "]", set.labels[i],
                         "labels are 0 (other) or 1 (person)");
      break;
    }
    ++counts[set.labels[i]];
  }
  if (!set.groups.empty() && set.groups.size() != n) {
    base::AddViolation(out, "groups.size()", set.groups.size(),
                       "groups is empty or groups.size() == labels.size() = " + std::to_string(n));
  }
  if (counts[1] < 2) base::AddViolation(out, "persons", counts[1], "at least 2 samples labelled 1");
  if (counts[0] < 2) base::AddViolation(out, "others", counts[0], "at least 2 samples labelled 0");
  if (sized) {
    const auto dims = static_cast<std::size_t>(set.dims);
    for (std::size_t i = 0; i < set.features.size(); ++i) {
      if (!std::isfinite(set.features[i])) {
        base::AddViolation(out,
                           "features[sample " + std::to_string(i / dims) + ", dim " +
                               std::to_string(i % dims) + "]",
                           set.features[i], "features are finite");
        break;
      }
    }
  }
  return out.str();
}

std::string Validate(const SvmTrainConfig& config) {
  std::ostringstream out;
  const auto check_grid = [&](const char* name, const std::vector<double>& grid) {
    if (grid.empty()) base::AddViolation(out, std::string(name) + ".size()", 0, "not empty");
    for (std::size_t i = 0; i < grid.size(); ++i) {
      if (!(grid[i] > 0.0) || std::isinf(grid[i])) {
        base::AddViolation(out, std::string(name) + "[" + std::to_string(i) + "]", grid[i],
                           "finite and > 0");
      }
    }
  };
  check_grid("c_grid", config.c_grid);
  check_grid("gamma_grid", config.gamma_grid);
  if (config.folds < 2) base::AddViolation(out, "folds", config.folds, "folds >= 2");
  if (config.max_iterations < 1) {
    base::AddViolation(out, "max_iterations", config.max_iterations, "max_iterations >= 1");
  }
  if (!(config.epsilon > 0.0) || std::isinf(config.epsilon)) {
    base::AddViolation(out, "epsilon", config.epsilon, "finite and > 0");
  }
  if (!(config.auc_tolerance >= 0.0 && config.auc_tolerance < 1.0)) {
    base::AddViolation(out, "auc_tolerance", config.auc_tolerance, "0 <= auc_tolerance < 1");
  }
  if (config.folds >= 2 &&
      config.max_training_samples < 2 * static_cast<std::size_t>(config.folds)) {
    base::AddViolation(out, "max_training_samples", config.max_training_samples,
                       "max_training_samples >= 2 * folds");
  }
  return out.str();
}

// ---- training ----------------------------------------------------------------------------

HumanClassifier TrainHumanClassifier(const TrainingSet& set, std::string layout,
                                     const SvmTrainConfig& config, TrainReport* report) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string error = Validate(config); !error.empty()) {
    throw std::invalid_argument("SvmTrainConfig: " + error);
  }
  if (const std::string error = Validate(set); !error.empty()) {
    throw std::invalid_argument("TrainingSet: " + error);
  }
  if (layout.empty()) throw std::invalid_argument("TrainHumanClassifier: the layout is empty");

  base::SplitMix64Sequence rng(config.seed);
  const std::vector<std::size_t> used = Subsample(set, config.max_training_samples, rng);
  int folds = 0;
  const std::vector<int> fold = AssignFolds(set, used, config.folds, rng, &folds);
  std::vector<int> labels(used.size());
  for (std::size_t i = 0; i < used.size(); ++i) labels[i] = set.labels[used[i]];

  // Cross-validation, fold-major so that each fold's matrices are built once.
  const std::size_t cells = config.c_grid.size() * config.gamma_grid.size();
  const double dim_count = static_cast<double>(set.dims);
  std::vector<std::vector<double>> out_of_fold(cells, std::vector<double>(used.size(), 0.0));
  std::vector<double> support_sum(cells, 0.0);
  int trained_folds = 0;
  for (int f = 0; f < folds; ++f) {
    std::vector<std::size_t> train_rows;
    std::vector<std::size_t> test_rows;
    std::vector<std::size_t> test_positions;
    int train_positives = 0;
    for (std::size_t i = 0; i < used.size(); ++i) {
      if (fold[i] == f) {
        test_rows.push_back(used[i]);
        test_positions.push_back(i);
      } else {
        train_rows.push_back(used[i]);
        train_positives += labels[i];
      }
    }
    if (test_rows.empty()) continue;
    if (train_positives == 0 || train_positives == static_cast<int>(train_rows.size())) {
      std::ostringstream out;
      out << "TrainHumanClassifier: cross-validation fold " << f << " of " << folds
          << " leaves only " << (train_positives == 0 ? "others" : "persons")
          << " to train on; give more scenes (groups) with both classes, or fewer folds";
      throw std::invalid_argument(out.str());
    }
    const Scaling scaling = FitScaling(set, train_rows);
    const cv::Mat train_x = ScaledRows(set, train_rows, scaling);
    const cv::Mat train_y = Responses(set, train_rows);
    const cv::Mat test_x = ScaledRows(set, test_rows, scaling);
    std::vector<double> decisions(test_rows.size());
    for (std::size_t ci = 0; ci < config.c_grid.size(); ++ci) {
      for (std::size_t gi = 0; gi < config.gamma_grid.size(); ++gi) {
        const std::size_t cell = ci * config.gamma_grid.size() + gi;
        const cv::Ptr<cv::ml::SVM> svm = TrainSvm(train_x, train_y, config.c_grid[ci],
                                                  config.gamma_grid[gi] / dim_count, config);
        const RbfDecision rbf = RbfDecision::FromSvm(*svm);
        rbf.Evaluate(test_x.ptr<float>(), test_x.rows, decisions.data());
        for (std::size_t k = 0; k < test_positions.size(); ++k) {
          out_of_fold[cell][test_positions[k]] = decisions[k];
        }
        support_sum[cell] += static_cast<double>(rbf.support.rows());
      }
    }
    ++trained_folds;
  }

  std::vector<GridCell> grid(cells);
  double best_auc = 0;
  for (std::size_t cell = 0; cell < cells; ++cell) {
    GridCell& g = grid[cell];
    g.c = config.c_grid[cell / config.gamma_grid.size()];
    g.gamma = config.gamma_grid[cell % config.gamma_grid.size()] / dim_count;
    g.cv_auc = ComputeCurves(out_of_fold[cell], labels).roc_auc;
    g.support_vectors = static_cast<int>(std::lround(support_sum[cell] / trained_folds));
    best_auc = std::max(best_auc, g.cv_auc);
  }
  // Among the cells within auc_tolerance of the best AUC, the fewest support vectors (faster
  // scoring, a simpler boundary), then the higher AUC, then the earlier cell.
  std::size_t best = cells;
  for (std::size_t cell = 0; cell < cells; ++cell) {
    const GridCell& g = grid[cell];
    if (g.cv_auc < best_auc - config.auc_tolerance - 1e-12) continue;
    if (best == cells || g.support_vectors < grid[best].support_vectors ||
        (g.support_vectors == grid[best].support_vectors && g.cv_auc > grid[best].cv_auc)) {
      best = cell;
    }
  }
  const Platt platt = FitPlatt(out_of_fold[best], labels);

  auto model = std::make_shared<SvmModel>();
  model->layout = std::move(layout);
  model->dims = set.dims;
  model->scaling = FitScaling(set, used);
  model->svm = TrainSvm(ScaledRows(set, used, model->scaling), Responses(set, used), grid[best].c,
                        grid[best].gamma, config);
  model->rbf = RbfDecision::FromSvm(*model->svm);

  ClassifierInfo& info = model->info;
  info.c = grid[best].c;
  info.gamma = model->svm->getGamma();
  info.cv_auc = grid[best].cv_auc;
  info.folds = folds;
  info.seed = config.seed;
  info.balance_classes = config.balance_classes;
  info.samples = set.size();
  info.positives = static_cast<std::size_t>(std::count(set.labels.begin(), set.labels.end(), 1));
  info.negatives = info.samples - info.positives;
  info.samples_used = used.size();
  info.positives_used = static_cast<std::size_t>(std::count(labels.begin(), labels.end(), 1));
  info.negatives_used = info.samples_used - info.positives_used;
  info.support_vectors = static_cast<int>(model->rbf.support.rows());
  info.platt_a = platt.a;
  info.platt_b = platt.b;

  if (report != nullptr) {
    report->c = info.c;
    report->gamma = info.gamma;
    report->cv_auc = info.cv_auc;
    report->grid = std::move(grid);
    report->support_vectors = info.support_vectors;
    report->platt_a = platt.a;
    report->platt_b = platt.b;
    report->folds = folds;
    report->samples_used = info.samples_used;
    report->positives_used = info.positives_used;
    report->negatives_used = info.negatives_used;
    report->cv_indices = used;
    report->cv_decisions = std::move(out_of_fold[best]);
    report->cv_labels = std::move(labels);
    report->cv_folds = fold;
    report->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return HumanClassifier::FromModel(std::move(model));
}

}  // namespace navgraph::perception
