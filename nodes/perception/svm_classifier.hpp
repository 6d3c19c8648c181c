#pragma once

// The human classifier of paper Sec. 4.1 ("Integrated Autonomous Navigation System and
// Automatic Large Scale 3D Map Construction"): an SVM trained on the shape features of LIDAR
// clusters (Table 1, after Navarro-Serment et al. 2010 and Kidono et al. 2011) that tells
// persons from everything else, evaluated with ROC and precision–recall curves
// (perception/curves.hpp).
//
// This header is the side a node needs: the model file (Load, Save) and scoring. The
// training, run offline by `navgraph train-svm`, is TrainHumanClassifier in
// perception/svm_training.hpp (library navgraph::perception_training).
//
// The classifier knows nothing about which features it is given: it takes feature vectors
// of a fixed dimension plus a layout string naming them (e.g.
// "navgraph.human_features.v1:f1=1,...,f9=143"), stores both in the model file and refuses a
// model whose layout or dimension differ from what the caller computes.
//
// The model is a C-SVC with an RBF kernel on per-dimension standardised features
// x' = (x − mean) / std, with Platt-calibrated probabilities. Scoring evaluates the decision
// function f(x) = Σ_k a_k exp(−gamma ||x' − s_k||²) + b with Eigen over the support vectors,
// ||x' − s||² = ||x'||² + ||s||² − 2 x'·s, all samples of a batch against all support vectors
// in one matrix product; it equals OpenCV's SVM::predict(RAW_OUTPUT) up to sign (f > 0 means
// person) and float rounding.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace navgraph::perception {

namespace internal {
struct SvmModel;  // the trained model (perception/svm_model.hpp)
}

// What a model file records about its training.
struct ClassifierInfo {
  double c = 0;
  double gamma = 0;  // the kernel's gamma
  double cv_auc = 0;
  int folds = 0;
  uint64_t seed = 0;
  bool balance_classes = false;
  std::size_t samples = 0;  // in the training set given to TrainHumanClassifier
  std::size_t positives = 0;
  std::size_t negatives = 0;
  std::size_t samples_used = 0;  // after subsampling
  std::size_t positives_used = 0;
  std::size_t negatives_used = 0;
  int support_vectors = 0;
  double platt_a = 0;
  double platt_b = 0;
};

// A trained person/other classifier of feature vectors.
// Immutable once made: every const method may be called concurrently (each call allocates
// its own scratch), and copies share the model.
class HumanClassifier {
 public:
  static constexpr std::string_view kFormat = "navgraph.human_classifier";
  static constexpr int kVersion = 1;

  // An empty classifier (dims() == 0); scoring it throws std::logic_error.
  HumanClassifier();

  // The classifier of a model built in memory, for TrainHumanClassifier (svm_training.cpp).
  // SvmModel is defined in the internal header perception/svm_model.hpp, so only code that
  // includes it can make one. model must be complete and consistent (rbf made from svm), as
  // Load checks for a file; a null model gives an empty classifier.
  static HumanClassifier FromModel(std::shared_ptr<const internal::SvmModel> model);

  // Reads a model written by Save and checks that it is one (format and version), that it
  // is complete and consistent, and that its layout and dims are expected_layout and
  // expected_dims. Throws std::runtime_error naming the file and what is wrong.
  static HumanClassifier Load(const std::string& path, std::string_view expected_layout,
                              int expected_dims);
  // As above without the layout and dims check: for tools that inspect a model. A consumer
  // of features must use the checked form.
  static HumanClassifier Load(const std::string& path);

  // Writes the model as one YAML file (cv::FileStorage), gzip-compressed when path ends in
  // ".gz". Throws std::runtime_error naming the file when it cannot be written.
  void Save(const std::string& path) const;

  bool empty() const { return impl_ == nullptr; }
  int dims() const;
  const std::string& layout() const;
  const ClassifierInfo& info() const;

  // Signed decision value of one sample (features.size() == dims()); > 0 means person.
  double Decision(std::span<const float> features) const;
  // Platt-calibrated P(person) of one sample, in [0, 1].
  double Probability(std::span<const float> features) const;
  // P(person) of a decision value.
  double ProbabilityOfDecision(double decision) const;

  // The batch form, used per revolution: features holds n samples (n x dims row-major);
  // writes n decision values and/or n probabilities (either span may be empty to skip it,
  // else its size must be n). Throws std::invalid_argument for wrong sizes or a non-finite
  // feature (naming sample and dimension).
  void Score(std::span<const float> features, int n, std::span<double> decisions,
             std::span<double> probabilities) const;

  // The reference for Score's decisions: OpenCV's cv::ml::SVM::predict(RAW_OUTPUT), sign
  // flipped to the same convention, on the same standardised inputs — one call per row, or
  // one call for the whole batch (which OpenCV spreads over its own threads). For tests and
  // the benchmark; slow.
  enum class OpenCvPredict { kPerRow, kBatch };
  void DecisionsOpenCv(std::span<const float> features, int n, std::span<double> decisions,
                       OpenCvPredict mode = OpenCvPredict::kPerRow) const;

 private:
  explicit HumanClassifier(std::shared_ptr<const internal::SvmModel> impl);
  const internal::SvmModel& impl() const;

  std::shared_ptr<const internal::SvmModel> impl_;
};

}  // namespace navgraph::perception
