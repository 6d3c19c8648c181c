#pragma once

// The trained model behind a HumanClassifier (perception/svm_classifier.hpp), shared by its
// two sides: svm_classifier.cpp loads, saves and scores it, svm_training.cpp makes it and
// scores its cross-validation folds with the same RbfDecision. Not API: it includes OpenCV,
// which only those two .cpp files see (their libraries link it privately).

#include <Eigen/Core>
#include <cstddef>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "perception/svm_classifier.hpp"

namespace navgraph::perception::internal {

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Per-dimension standardisation x' = (x − offset) · scale, applied in float exactly as stored.
// The training fits it (mean and 1 / standard deviation); the model file stores it.
struct Scaling {
  std::vector<float> offset;
  std::vector<float> scale;

  void Apply(const float* in, float* out) const {
    for (std::size_t d = 0; d < offset.size(); ++d) out[d] = (in[d] - offset[d]) * scale[d];
  }
};

// A model that does not hold together (a corrupt file): Load reports it with the file name.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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
  static RbfDecision FromSvm(const cv::ml::SVM& svm);

  // rows: n scaled samples, row-major; writes n decision values.
  void Evaluate(const float* rows, int n, double* out) const;
};

// Everything a model file holds, and the scoring form of its SVM.
struct SvmModel {
  std::string layout;
  int dims = 0;
  Scaling scaling;
  ClassifierInfo info;
  cv::Ptr<cv::ml::SVM> svm;
  RbfDecision rbf;  // RbfDecision::FromSvm(*svm)

  // n scaled samples, row-major; throws std::invalid_argument naming a non-finite input.
  std::vector<float> ScaleChecked(std::span<const float> features, int n, const char* caller) const;
};

}  // namespace navgraph::perception::internal
