#include "perception/svm_classifier.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "navgraph/base/random.hpp"
#include "navgraph/base/violation.hpp"
#include "perception/curves.hpp"

namespace navgraph::perception {
namespace {

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

constexpr const char* kScalingMethod = "standardize";
// Samples scored per matrix product: bounds the scratch (kBlock x support vectors floats).
constexpr int kBlock = 256;

// A seed must give the same subsample and folds everywhere: SplitMix64, not <random>'s
// distributions (navgraph/base/random.hpp).
using base::Shuffle;

// Per-dimension standardisation x' = (x − offset) · scale, applied in float exactly as stored.
struct Scaling {
  std::vector<float> offset;
  std::vector<float> scale;

  // Mean and 1 / standard deviation over the given rows; a constant dimension gets scale 1
  // (it is 0 after the offset, on training data).
  static Scaling Fit(const TrainingSet& set, std::span<const std::size_t> rows) {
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

  void Apply(const float* in, float* out) const {
    for (std::size_t d = 0; d < offset.size(); ++d) out[d] = (in[d] - offset[d]) * scale[d];
  }
};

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

// A model that does not hold together (a corrupt file): Load reports it with the file name.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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
    throw std::runtime_error("HumanClassifier::Train: OpenCV: " + e.err);
  }
  if (!svm->isTrained()) throw std::runtime_error("HumanClassifier::Train: OpenCV SVM not trained");
  return svm;
}

// The decision function of a trained two-class RBF cv::ml::SVM,
// f(x) = Σ_k coef_k exp(−gamma ||x − s_k||²) + bias, oriented so that f > 0 means label 1
// (person), for many samples at once.
struct RbfDecision {
  RowMatrixXf support;            // support vectors x dims, scaled space
  Eigen::VectorXf support_norms;  // ||s_k||²
  Eigen::VectorXd coef;
  double bias = 0;
  float gamma = 0;

  // Throws ModelError when svm is not a consistent two-class model (a corrupt file).
  static RbfDecision FromSvm(const cv::ml::SVM& svm) {
    const cv::Mat sv = svm.getSupportVectors();
    if (sv.empty() || sv.type() != CV_32F) throw ModelError("the SVM has no support vectors");
    cv::Mat alpha;
    cv::Mat index;
    const double rho = svm.getDecisionFunction(0, alpha, index);
    if (alpha.total() != index.total() || alpha.type() != CV_64F || index.type() != CV_32S) {
      throw ModelError("the SVM's decision function is inconsistent");
    }
    RbfDecision d;
    d.support.resize(sv.rows, sv.cols);
    for (int r = 0; r < sv.rows; ++r) {
      std::copy_n(sv.ptr<float>(r), sv.cols, d.support.row(r).data());
    }
    // OpenCV's raw output, Σ alpha_k K(x, s_index[k]) − rho, is positive for its first class,
    // the lower label (0, other): flip it.
    d.coef = Eigen::VectorXd::Zero(sv.rows);
    for (std::size_t k = 0; k < alpha.total(); ++k) {
      const int i = index.ptr<int>()[k];
      if (i < 0 || i >= sv.rows) throw ModelError("the SVM's support vector index is out of range");
      d.coef[i] -= alpha.ptr<double>()[k];
    }
    d.bias = rho;
    d.gamma = static_cast<float>(svm.getGamma());
    d.support_norms = d.support.rowwise().squaredNorm();
    return d;
  }

  // rows: n scaled samples, row-major; writes n decision values.
  void Evaluate(const float* rows, int n, double* out) const {
    const auto dims = support.cols();
    RowMatrixXf kernel;
    for (int start = 0; start < n; start += kBlock) {
      const int m = std::min(kBlock, n - start);
      const Eigen::Map<const RowMatrixXf> x(rows + static_cast<std::ptrdiff_t>(start) * dims, m,
                                            dims);
      kernel.noalias() = x * support.transpose();
      const Eigen::VectorXf x_norms = x.rowwise().squaredNorm();
      // −||x − s||² = 2 x·s − ||x||² − ||s||², clamped at 0 against rounding.
      kernel.array() = (((2.0f * kernel.array()).colwise() - x_norms.array()).rowwise() -
                        support_norms.transpose().array())
                           .min(0.0f);
      kernel.array() = (gamma * kernel.array()).exp();
      Eigen::Map<Eigen::VectorXd> result(out + start, m);
      result.noalias() = kernel.cast<double>() * coef;
      result.array() += bias;
    }
  }
};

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

std::string Quoted(std::string_view s) { return "'" + std::string(s) + "'"; }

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

// ---- HumanClassifier ---------------------------------------------------------------------

struct HumanClassifier::Impl {
  std::string layout;
  int dims = 0;
  Scaling scaling;
  ClassifierInfo info;
  cv::Ptr<cv::ml::SVM> svm;
  RbfDecision rbf;

  // n scaled samples, row-major; throws std::invalid_argument naming a non-finite input.
  std::vector<float> ScaleChecked(std::span<const float> features, int n,
                                  const char* caller) const {
    const auto d = static_cast<std::size_t>(dims);
    std::vector<float> scaled(features.size());
    for (std::size_t i = 0; i < features.size(); ++i) {
      if (!std::isfinite(features[i])) {
        std::ostringstream out;
        out << caller << ": features[sample " << i / d << ", dim " << i % d
            << "] = " << (std::isnan(features[i]) ? "nan" : std::to_string(features[i]))
            << " is not finite";
        throw std::invalid_argument(out.str());
      }
    }
    for (int s = 0; s < n; ++s) {
      scaling.Apply(features.data() + static_cast<std::size_t>(s) * d,
                    scaled.data() + static_cast<std::size_t>(s) * d);
    }
    return scaled;
  }
};

HumanClassifier::HumanClassifier() = default;
HumanClassifier::HumanClassifier(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

const HumanClassifier::Impl& HumanClassifier::impl() const {
  if (!impl_)
    throw std::logic_error("HumanClassifier: the classifier is empty (not trained or loaded)");
  return *impl_;
}

int HumanClassifier::dims() const { return impl_ ? impl_->dims : 0; }

const std::string& HumanClassifier::layout() const {
  static const std::string kNone;
  return impl_ ? impl_->layout : kNone;
}

const ClassifierInfo& HumanClassifier::info() const { return impl().info; }

HumanClassifier HumanClassifier::Train(const TrainingSet& set, std::string layout,
                                       const SvmTrainConfig& config, TrainReport* report) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string error = Validate(config); !error.empty()) {
    throw std::invalid_argument("SvmTrainConfig: " + error);
  }
  if (const std::string error = Validate(set); !error.empty()) {
    throw std::invalid_argument("TrainingSet: " + error);
  }
  if (layout.empty()) throw std::invalid_argument("HumanClassifier::Train: the layout is empty");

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
      out << "HumanClassifier::Train: cross-validation fold " << f << " of " << folds
          << " leaves only " << (train_positives == 0 ? "others" : "persons")
          << " to train on; give more scenes (groups) with both classes, or fewer folds";
      throw std::invalid_argument(out.str());
    }
    const Scaling scaling = Scaling::Fit(set, train_rows);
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

  auto impl = std::make_shared<Impl>();
  impl->layout = std::move(layout);
  impl->dims = set.dims;
  impl->scaling = Scaling::Fit(set, used);
  impl->svm = TrainSvm(ScaledRows(set, used, impl->scaling), Responses(set, used), grid[best].c,
                       grid[best].gamma, config);
  impl->rbf = RbfDecision::FromSvm(*impl->svm);

  ClassifierInfo& info = impl->info;
  info.c = grid[best].c;
  info.gamma = impl->svm->getGamma();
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
  info.support_vectors = static_cast<int>(impl->rbf.support.rows());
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
  return HumanClassifier(std::move(impl));
}

// ---- file --------------------------------------------------------------------------------

void HumanClassifier::Save(const std::string& path) const {
  const Impl& m = impl();
  const auto fail = [&](const std::string& what) {
    return std::runtime_error("HumanClassifier::Save: '" + path + "': " + what);
  };
  const auto count = [&](std::size_t n) {
    if (n > static_cast<std::size_t>(INT_MAX)) throw fail("a sample count exceeds INT_MAX");
    return static_cast<int>(n);
  };
  // Checked here because OpenCV would also log the failure to stderr.
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code error;
  if (!parent.empty() && !std::filesystem::is_directory(parent, error)) {
    throw fail("no such directory " + Quoted(parent.string()));
  }
  try {
    cv::FileStorage fs;
    if (!fs.open(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML)) {
      throw fail("cannot open for writing");
    }
    const ClassifierInfo& info = m.info;
    fs << "format" << std::string(kFormat) << "version" << kVersion;
    fs << "layout" << m.layout << "dims" << m.dims;
    fs << "scaling"
       << "{"
       << "method" << kScalingMethod << "offset" << m.scaling.offset << "scale" << m.scaling.scale
       << "}";
    fs << "platt"
       << "{"
       << "a" << info.platt_a << "b" << info.platt_b << "}";
    fs << "training"
       << "{"
       << "c" << info.c << "gamma" << info.gamma << "cv_auc" << info.cv_auc << "folds" << info.folds
       << "seed" << std::to_string(info.seed) << "balance_classes"
       << static_cast<int>(info.balance_classes) << "samples" << count(info.samples) << "positives"
       << count(info.positives) << "negatives" << count(info.negatives) << "samples_used"
       << count(info.samples_used) << "positives_used" << count(info.positives_used)
       << "negatives_used" << count(info.negatives_used) << "support_vectors"
       << info.support_vectors << "}";
    fs << "svm"
       << "{";
    m.svm->write(fs);
    fs << "}";
    // Last, so that a truncated file is told from a complete one.
    fs << "end" << std::string(kFormat);
    fs.release();
  } catch (const cv::Exception& e) {
    throw fail("OpenCV: " + e.err);
  }
}

namespace {

// Load's checks: every failure names the file.
class ModelReader {
 public:
  explicit ModelReader(const std::string& path) : path_(path) {}

  std::runtime_error Fail(const std::string& what) const {
    return std::runtime_error("HumanClassifier::Load: '" + path_ + "': " + what);
  }

  cv::FileNode Node(const cv::FileNode& parent, const char* key, const std::string& where) const {
    cv::FileNode node = parent[key];
    if (node.empty() || node.isNone()) throw Fail("missing '" + where + key + "'");
    return node;
  }
  std::string String(const cv::FileNode& parent, const char* key,
                     const std::string& where = "") const {
    const cv::FileNode node = Node(parent, key, where);
    if (!node.isString()) throw Fail("'" + where + key + "' is not a string");
    return node.string();
  }
  int Int(const cv::FileNode& parent, const char* key, const std::string& where = "") const {
    const cv::FileNode node = Node(parent, key, where);
    if (!node.isInt()) throw Fail("'" + where + key + "' is not an integer");
    return static_cast<int>(node);
  }
  std::size_t Count(const cv::FileNode& parent, const char* key, const std::string& where) const {
    const int value = Int(parent, key, where);
    if (value < 0) throw Fail("'" + where + key + "' is negative");
    return static_cast<std::size_t>(value);
  }
  double Real(const cv::FileNode& parent, const char* key, const std::string& where = "") const {
    const cv::FileNode node = Node(parent, key, where);
    if (!node.isReal() && !node.isInt()) throw Fail("'" + where + key + "' is not a number");
    const double value = static_cast<double>(node);
    if (!std::isfinite(value)) throw Fail("'" + where + key + "' is not finite");
    return value;
  }
  std::vector<float> Floats(const cv::FileNode& parent, const char* key, const std::string& where,
                            int expected_size) const {
    const cv::FileNode node = Node(parent, key, where);
    if (!node.isSeq()) throw Fail("'" + where + key + "' is not a list");
    std::vector<float> values;
    node >> values;
    if (static_cast<int>(values.size()) != expected_size) {
      throw Fail("'" + where + key + "' has " + std::to_string(values.size()) +
                 " values, dims = " + std::to_string(expected_size));
    }
    for (float v : values) {
      if (!std::isfinite(v)) throw Fail("'" + where + key + "' holds a non-finite value");
    }
    return values;
  }

 private:
  std::string path_;
};

}  // namespace

HumanClassifier HumanClassifier::Load(const std::string& path) {
  const ModelReader reader(path);
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw reader.Fail(std::filesystem::exists(path, error) ? "not a regular file" : "no such file");
  }
  if (std::filesystem::file_size(path, error) == 0) throw reader.Fail("empty file");
  auto impl = std::make_shared<Impl>();
  try {
    cv::FileStorage fs;
    if (!fs.open(path, cv::FileStorage::READ)) throw reader.Fail("cannot be opened");
    const cv::FileNode root = fs.root();
    const cv::FileNode format = root["format"];
    if (format.empty() || !format.isString() || format.string() != kFormat) {
      throw reader.Fail(
          "not a navgraph human classifier model (no 'format: " + std::string(kFormat) + "')");
    }
    const int version = reader.Int(root, "version");
    if (version != kVersion) {
      throw reader.Fail("format version " + std::to_string(version) +
                        " is not supported (this build reads version " + std::to_string(kVersion) +
                        ")");
    }
    const cv::FileNode end = root["end"];
    if (end.empty() || !end.isString() || end.string() != kFormat) {
      throw reader.Fail("incomplete model: the file is truncated (no end marker)");
    }
    impl->layout = reader.String(root, "layout");
    impl->dims = reader.Int(root, "dims");
    if (impl->dims < 1) throw reader.Fail("dims = " + std::to_string(impl->dims) + " is not >= 1");

    const cv::FileNode scaling = reader.Node(root, "scaling", "");
    if (const std::string method = reader.String(scaling, "method", "scaling.");
        method != kScalingMethod) {
      throw reader.Fail("scaling.method is " + Quoted(method) + ", not " + Quoted(kScalingMethod));
    }
    impl->scaling.offset = reader.Floats(scaling, "offset", "scaling.", impl->dims);
    impl->scaling.scale = reader.Floats(scaling, "scale", "scaling.", impl->dims);

    ClassifierInfo& info = impl->info;
    const cv::FileNode platt = reader.Node(root, "platt", "");
    info.platt_a = reader.Real(platt, "a", "platt.");
    info.platt_b = reader.Real(platt, "b", "platt.");
    const cv::FileNode training = reader.Node(root, "training", "");
    const std::string t = "training.";
    info.c = reader.Real(training, "c", t);
    info.gamma = reader.Real(training, "gamma", t);
    info.cv_auc = reader.Real(training, "cv_auc", t);
    info.folds = reader.Int(training, "folds", t);
    const std::string seed = reader.String(training, "seed", t);
    try {
      std::size_t parsed = 0;
      info.seed = std::stoull(seed, &parsed);
      if (parsed != seed.size()) throw std::invalid_argument(seed);
    } catch (const std::logic_error&) {
      throw reader.Fail("training.seed = " + Quoted(seed) + " is not an unsigned integer");
    }
    info.balance_classes = reader.Int(training, "balance_classes", t) != 0;
    info.samples = reader.Count(training, "samples", t);
    info.positives = reader.Count(training, "positives", t);
    info.negatives = reader.Count(training, "negatives", t);
    info.samples_used = reader.Count(training, "samples_used", t);
    info.positives_used = reader.Count(training, "positives_used", t);
    info.negatives_used = reader.Count(training, "negatives_used", t);

    const cv::FileNode svm_node = reader.Node(root, "svm", "");
    if (!svm_node.isMap()) throw reader.Fail("'svm' is not a map");
    cv::Mat class_labels;
    reader.Node(svm_node, "class_labels", "svm.") >> class_labels;
    class_labels.convertTo(class_labels, CV_32S);
    if (class_labels.total() != 2 || class_labels.ptr<int>()[0] != 0 ||
        class_labels.ptr<int>()[1] != 1) {
      throw reader.Fail("svm.class_labels is not [0, 1]");
    }
    impl->svm = cv::ml::SVM::create();
    impl->svm->read(svm_node);
    if (!impl->svm->isTrained()) throw reader.Fail("the SVM holds no trained model");
    if (impl->svm->getType() != cv::ml::SVM::C_SVC ||
        impl->svm->getKernelType() != cv::ml::SVM::RBF) {
      throw reader.Fail("the SVM is not a C-SVC with an RBF kernel");
    }
    if (impl->svm->getVarCount() != impl->dims) {
      throw reader.Fail("the SVM has " + std::to_string(impl->svm->getVarCount()) +
                        " inputs, dims = " + std::to_string(impl->dims));
    }
    impl->rbf = RbfDecision::FromSvm(*impl->svm);
    info.support_vectors = static_cast<int>(impl->rbf.support.rows());
    if (reader.Int(training, "support_vectors", t) != info.support_vectors) {
      throw reader.Fail("training.support_vectors differs from the SVM's");
    }
  } catch (const cv::Exception& e) {
    // A parse error names the place in func ("<file>(<line>): <reason>").
    const std::string detail = e.code == cv::Error::StsParseError ? e.func : e.err;
    throw reader.Fail("corrupt or not a model file (OpenCV: " + detail + ")");
  } catch (const ModelError& e) {
    throw reader.Fail("corrupt model: " + std::string(e.what()));
  }
  return HumanClassifier(std::move(impl));
}

HumanClassifier HumanClassifier::Load(const std::string& path, std::string_view expected_layout,
                                      int expected_dims) {
  HumanClassifier model = Load(path);
  const ModelReader reader(path);
  if (model.layout() != expected_layout) {
    throw reader.Fail("the model's feature layout is " + Quoted(model.layout()) + " but " +
                      Quoted(expected_layout) + " was expected");
  }
  if (model.dims() != expected_dims) {
    throw reader.Fail("the model has dims = " + std::to_string(model.dims()) + " but " +
                      std::to_string(expected_dims) + " were expected");
  }
  return model;
}

// ---- scoring -----------------------------------------------------------------------------

double HumanClassifier::ProbabilityOfDecision(double decision) const {
  const ClassifierInfo& info = impl().info;
  const double z = info.platt_a * decision + info.platt_b;
  const double e = std::exp(-std::abs(z));
  return z >= 0 ? e / (1.0 + e) : 1.0 / (1.0 + e);
}

void HumanClassifier::Score(std::span<const float> features, int n, std::span<double> decisions,
                            std::span<double> probabilities) const {
  const Impl& m = impl();
  const auto count = static_cast<std::size_t>(std::max(n, 0));
  if (n < 0 || features.size() != count * static_cast<std::size_t>(m.dims) ||
      (!decisions.empty() && decisions.size() != count) ||
      (!probabilities.empty() && probabilities.size() != count)) {
    std::ostringstream out;
    out << "HumanClassifier::Score: n = " << n << ", dims = " << m.dims << ", but "
        << features.size() << " features, " << decisions.size() << " decisions, "
        << probabilities.size() << " probabilities";
    throw std::invalid_argument(out.str());
  }
  if (n == 0 || (decisions.empty() && probabilities.empty())) return;
  const std::vector<float> scaled = m.ScaleChecked(features, n, "HumanClassifier::Score");
  std::vector<double> own;
  if (decisions.empty()) {
    own.resize(count);
    decisions = own;
  }
  m.rbf.Evaluate(scaled.data(), n, decisions.data());
  for (std::size_t i = 0; i < probabilities.size(); ++i) {
    probabilities[i] = ProbabilityOfDecision(decisions[i]);
  }
}

double HumanClassifier::Decision(std::span<const float> features) const {
  double decision = 0;
  Score(features, 1, std::span<double>(&decision, 1), {});
  return decision;
}

double HumanClassifier::Probability(std::span<const float> features) const {
  return ProbabilityOfDecision(Decision(features));
}

void HumanClassifier::DecisionsOpenCv(std::span<const float> features, int n,
                                      std::span<double> decisions, OpenCvPredict mode) const {
  const Impl& m = impl();
  if (n < 0 || features.size() != static_cast<std::size_t>(n) * static_cast<std::size_t>(m.dims) ||
      decisions.size() != static_cast<std::size_t>(n)) {
    std::ostringstream out;
    out << "HumanClassifier::DecisionsOpenCv: n = " << n << ", dims = " << m.dims << ", but "
        << features.size() << " features and " << decisions.size() << " decisions";
    throw std::invalid_argument(out.str());
  }
  if (n == 0) return;
  std::vector<float> scaled = m.ScaleChecked(features, n, "HumanClassifier::DecisionsOpenCv");
  const cv::Mat samples(n, m.dims, CV_32F, scaled.data());
  if (mode == OpenCvPredict::kPerRow) {
    for (int i = 0; i < n; ++i) {
      decisions[i] = -m.svm->predict(samples.row(i), cv::noArray(), cv::ml::StatModel::RAW_OUTPUT);
    }
  } else {
    cv::Mat raw;
    m.svm->predict(samples, raw, cv::ml::StatModel::RAW_OUTPUT);
    for (int i = 0; i < n; ++i) decisions[i] = -raw.at<float>(i);
  }
}

}  // namespace navgraph::perception
