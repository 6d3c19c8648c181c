#pragma once

// The training of the human classifier of paper Sec. 4.1 (perception/svm_classifier.hpp),
// run offline by `navgraph train-svm`; the robot only loads and scores the model it writes.
//
// TrainHumanClassifier:
//  1. an optional stratified subsample (SvmTrainConfig::max_training_samples);
//  2. per-dimension standardisation, x' = (x − mean) / std, stored in the model;
//  3. a C-SVC with an RBF kernel exp(−gamma ||x' − s||²) (Cortes, Vapnik, "Support-vector
//     networks", Machine Learning 20, 1995), OpenCV's cv::ml::SVM; classes weighted by
//     n / (2 n_class) when balanced;
//  4. C and gamma chosen on a grid by k-fold cross-validation on the ROC AUC of the pooled
//     out-of-fold decision values (the sparsest model within SvmTrainConfig::auc_tolerance of
//     the best); with scene groups, a scene never straddles folds;
//  5. Platt scaling P(person | f) = 1 / (1 + exp(A f + B)) fitted on those out-of-fold
//     decision values with Platt's smoothed targets (Platt, "Probabilistic outputs for support
//     vector machines", 1999; the Newton method with backtracking of Lin, Lin, Weng, "A note
//     on Platt's probabilistic outputs for support vector machines", Machine Learning 68,
//     2007);
//  6. the final SVM trained on all (subsampled) samples with the chosen C and gamma.
// Everything is deterministic for a given seed: the same inputs give a byte-identical model
// file.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "perception/svm_classifier.hpp"

namespace navgraph::perception {

// Labelled feature vectors for training.
struct TrainingSet {
  int dims = 0;                 // features per sample, >= 1
  std::vector<float> features;  // size() x dims, row-major; every value finite
  std::vector<int> labels;      // one per sample: 1 = person, 0 = other
  // Scene (recording, sequence) of each sample, so that cross-validation never trains and
  // validates on clusters of the same scene (the same person seen in consecutive
  // revolutions is nearly the same sample). Empty: samples are independent.
  std::vector<int> groups;

  std::size_t size() const { return labels.size(); }
  // Appends one sample (sample.size() must be dims), with its group when given: either every
  // sample has a group or none has (std::invalid_argument otherwise).
  void Add(std::span<const float> sample, int label, std::optional<int> group = std::nullopt);
};

// "" when set is usable for training, else one message per violated constraint (separated by
// "\n"), naming the field, the value and the constraint; the first non-finite feature is
// named by sample and dimension ("features[sample 12, dim 5] = nan. Violated constraint: ...").
// Needs dims >= 1, features.size() == size() * dims, labels 0 or 1, groups empty or one per
// sample, and at least 2 samples of each class.
std::string Validate(const TrainingSet& set);

struct SvmTrainConfig {
  // Candidate soft-margin costs C (> 0), log-spaced: from a wide margin that tolerates
  // mislabelled clusters (0.1) to a nearly hard margin (100).
  std::vector<double> c_grid = {0.1, 1.0, 10.0, 100.0};
  // Candidate RBF widths, in units of 1 / dims (> 0): the kernel is exp(−(g / dims) ||x' − s||²)
  // on standardised features, whose squared distances grow with dims, so g = 1 is the usual
  // default (libsvm's 1/dims, scikit-learn's gamma = "scale") whatever the feature set.
  // Log-spaced a decade on either side.
  std::vector<double> gamma_grid = {0.03, 0.1, 0.3, 1.0, 3.0};
  // The grid cell chosen is the one with the fewest support vectors among those whose CV AUC
  // is within auc_tolerance of the best (in [0, 1)). Scoring time grows with the support
  // vectors, and on a few thousand clusters the AUC of neighbouring cells differs in the
  // third decimal, below what the folds can resolve; 0 takes the best AUC outright.
  double auc_tolerance = 0.001;
  // Cross-validation folds (>= 2). With groups, min(folds, number of distinct groups) folds
  // are used.
  int folds = 5;
  // Seeds the subsample and the fold assignment; the same seed and inputs give the same model.
  uint64_t seed = 1;
  // Weight each class's C by n / (2 n_class), so that the rarer class (usually persons)
  // is not traded away for accuracy on the common one.
  bool balance_classes = true;
  // SMO iterations per training (>= 1). OpenCV's default of 1000 stops well short of
  // convergence on a few thousand samples; libsvm allows 10^7.
  int max_iterations = 100000;
  // SMO stopping tolerance on the KKT gap (> 0); libsvm's default.
  double epsilon = 1e-3;
  // Samples used for cross-validation and the final model (>= 2 * folds): a stratified
  // random subsample when the set is larger. SVM training time grows about quadratically
  // with it and scoring time linearly with the support vectors, which grow with it.
  std::size_t max_training_samples = 4000;
};

// "" when config is usable, else one message per violated constraint, e.g.
// "folds = 1. Violated constraint: folds >= 2".
std::string Validate(const SvmTrainConfig& config);

// One (C, gamma) of the grid.
struct GridCell {
  double c = 0;
  double gamma = 0;         // the kernel's gamma (already divided by dims)
  double cv_auc = 0;        // ROC AUC of the pooled out-of-fold decision values
  int support_vectors = 0;  // mean over the fold models, rounded

  bool operator==(const GridCell&) const = default;
};

struct TrainReport {
  double c = 0;                // chosen
  double gamma = 0;            // chosen, the kernel's gamma
  double cv_auc = 0;           // of the chosen cell
  std::vector<GridCell> grid;  // c_grid x gamma_grid, C-major
  int support_vectors = 0;     // of the final model
  double platt_a = 0;
  double platt_b = 0;
  int folds = 0;  // used
  std::size_t samples_used = 0;
  std::size_t positives_used = 0;
  std::size_t negatives_used = 0;
  // The chosen cell's out-of-fold decision values, for ROC/PR curves of the cross-validation
  // (ComputeCurves(cv_decisions, cv_labels)): sample cv_indices[i] of the training set
  // (ascending) has label cv_labels[i], was in fold cv_folds[i] and got decision
  // cv_decisions[i] from the model trained on the other folds.
  std::vector<std::size_t> cv_indices;
  std::vector<int> cv_labels;
  std::vector<int> cv_folds;
  std::vector<double> cv_decisions;
  double seconds = 0;  // wall time of TrainHumanClassifier
};

// Trains on set (see the file comment). layout names the features (non-empty; stored and
// checked by HumanClassifier::Load). Throws std::invalid_argument for an invalid config,
// training set or layout, or when a cross-validation fold's training part lacks a class (too
// few scenes).
HumanClassifier TrainHumanClassifier(const TrainingSet& set, std::string layout,
                                     const SvmTrainConfig& config = {},
                                     TrainReport* report = nullptr);

}  // namespace navgraph::perception
