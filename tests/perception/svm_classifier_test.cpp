#include "perception/svm_classifier.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "perception/curves.hpp"
#include "perception/svm_training.hpp"

namespace navgraph::perception {
namespace {

constexpr const char* kLayout = "navgraph.test_features.v1:a=2,b=3";

// A fresh directory removed at destruction.
class TempDir {
 public:
  TempDir() {
    path_ = std::filesystem::temp_directory_path() /
            ("navgraph_svm_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  static inline int counter_ = 0;
  std::filesystem::path path_;
};

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

// Two isotropic Gaussian blobs of unit spread whose centres are `separation` apart along the
// diagonal; every fourth sample is a person.
TrainingSet Blobs(int n, int dims, double separation, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  TrainingSet set;
  set.dims = dims;
  const float offset = static_cast<float>(separation / (2.0 * std::sqrt(dims)));
  for (int i = 0; i < n; ++i) {
    const int label = i % 4 == 0;
    for (int d = 0; d < dims; ++d) set.features.push_back(noise(rng) + (label ? offset : -offset));
    set.labels.push_back(label);
  }
  return set;
}

// Persons inside the unit disc, others on an annulus of radius 2..3: no line separates them.
TrainingSet RingAndCentre(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  TrainingSet set;
  set.dims = 2;
  for (int i = 0; i < n; ++i) {
    const int label = i % 3 == 0;
    const float angle = 2.0f * std::numbers::pi_v<float> * unit(rng);
    const float radius = label ? std::sqrt(unit(rng)) : 2.0f + unit(rng);
    set.Add(std::vector<float>{radius * std::cos(angle), radius * std::sin(angle)}, label);
  }
  return set;
}

SvmTrainConfig SmallGrid() {
  SvmTrainConfig config;
  config.c_grid = {1.0, 10.0};
  config.gamma_grid = {0.3, 1.0};
  config.folds = 3;
  return config;
}

std::vector<double> Decisions(const HumanClassifier& model, const TrainingSet& set) {
  std::vector<double> decisions(set.size());
  model.Score(set.features, static_cast<int>(set.size()), decisions, {});
  return decisions;
}

double Accuracy(const HumanClassifier& model, const TrainingSet& set) {
  const std::vector<double> decisions = Decisions(model, set);
  int correct = 0;
  for (std::size_t i = 0; i < set.size(); ++i)
    correct += (decisions[i] > 0) == (set.labels[i] == 1);
  return static_cast<double>(correct) / static_cast<double>(set.size());
}

// The message of the exception fn throws, or "" (a failed expectation) when it does not.
template <typename Exception, typename Fn>
std::string MessageOf(Fn fn) {
  try {
    fn();
  } catch (const Exception& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception";
  return "";
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(SvmClassifierTest, DefaultConfigIsValid) { EXPECT_EQ(Validate(SvmTrainConfig{}), ""); }

TEST(SvmClassifierTest, InvalidConfigNamesEveryField) {
  SvmTrainConfig config;
  config.c_grid = {};
  config.gamma_grid = {1.0, -2.0};
  config.folds = 1;
  config.max_iterations = 0;
  config.epsilon = std::nan("");
  config.auc_tolerance = -0.5;
  const std::string error = Validate(config);
  EXPECT_TRUE(Contains(error, "c_grid.size() = 0")) << error;
  EXPECT_TRUE(Contains(error, "gamma_grid[1] = -2. Violated constraint")) << error;
  EXPECT_TRUE(Contains(error, "folds = 1. Violated constraint: folds >= 2")) << error;
  EXPECT_TRUE(Contains(error, "max_iterations = 0")) << error;
  EXPECT_TRUE(Contains(error, "epsilon = nan")) << error;
  EXPECT_TRUE(Contains(error, "auc_tolerance = -0.5")) << error;

  SvmTrainConfig few;
  few.max_training_samples = 9;
  EXPECT_TRUE(Contains(Validate(few), "max_training_samples = 9")) << Validate(few);
  EXPECT_THROW(TrainHumanClassifier(Blobs(40, 2, 4, 1), kLayout, config), std::invalid_argument);
}

TEST(SvmClassifierTest, TrainingSetValidationNamesSampleAndDimension) {
  TrainingSet set = Blobs(40, 3, 4, 1);
  EXPECT_EQ(Validate(set), "");
  set.features[5 * 3 + 2] = std::nanf("");
  const std::string error = Validate(set);
  EXPECT_TRUE(Contains(error, "features[sample 5, dim 2] = nan")) << error;
  const std::string thrown =
      MessageOf<std::invalid_argument>([&] { TrainHumanClassifier(set, kLayout, SmallGrid()); });
  EXPECT_TRUE(Contains(thrown, "features[sample 5, dim 2]")) << thrown;

  TrainingSet bad = Blobs(40, 3, 4, 1);
  bad.labels[7] = 2;
  bad.groups = {1, 2};
  bad.features.pop_back();
  const std::string errors = Validate(bad);
  EXPECT_TRUE(Contains(errors, "labels[7] = 2")) << errors;
  EXPECT_TRUE(Contains(errors, "groups.size() = 2")) << errors;
  EXPECT_TRUE(Contains(errors, "features.size() = 119")) << errors;

  TrainingSet one_person;
  one_person.dims = 1;
  for (int i = 0; i < 10; ++i) one_person.Add(std::vector<float>{float(i)}, i == 0);
  EXPECT_TRUE(Contains(Validate(one_person), "persons = 1")) << Validate(one_person);
  EXPECT_THROW(one_person.Add(std::vector<float>{1.0f, 2.0f}, 0), std::invalid_argument);
  EXPECT_THROW(one_person.Add(std::vector<float>{1.0f}, 0, 3), std::invalid_argument);
  EXPECT_THROW(TrainHumanClassifier(Blobs(40, 2, 4, 1), "", SmallGrid()), std::invalid_argument);
}

TEST(SvmClassifierTest, SeparableBlobsAreLearnt) {
  const TrainingSet train = Blobs(400, 8, 6.0, 1);
  TrainReport report;
  SvmTrainConfig config = SmallGrid();
  const HumanClassifier model = TrainHumanClassifier(train, kLayout, config, &report);
  EXPECT_GT(report.cv_auc, 0.99);
  EXPECT_EQ(report.grid.size(), 4u);
  EXPECT_EQ(report.folds, 3);
  EXPECT_EQ(report.samples_used, 400u);
  EXPECT_EQ(report.positives_used, 100u);
  EXPECT_LT(report.platt_a, 0.0);  // P(person) grows with the decision value
  EXPECT_GT(report.support_vectors, 0);
  EXPECT_EQ(report.support_vectors, model.info().support_vectors);
  const bool in_grid = std::any_of(report.grid.begin(), report.grid.end(), [&](const GridCell& g) {
    return g.c == report.c && g.gamma == report.gamma && g.cv_auc == report.cv_auc;
  });
  EXPECT_TRUE(in_grid);
  for (const GridCell& g : report.grid) EXPECT_LE(g.cv_auc, report.cv_auc + config.auc_tolerance);
  EXPECT_EQ(report.cv_decisions.size(), 400u);
  EXPECT_NEAR(ComputeCurves(report.cv_decisions, report.cv_labels).roc_auc, report.cv_auc, 1e-12);
  EXPECT_EQ(model.dims(), 8);
  EXPECT_EQ(model.layout(), kLayout);
  EXPECT_EQ(model.info().samples, 400u);
  EXPECT_NEAR(model.info().gamma * 8, report.gamma * 8, 1e-15);

  const TrainingSet held_out = Blobs(400, 8, 6.0, 2);
  EXPECT_GE(Accuracy(model, held_out), 0.99);
  std::vector<double> probabilities(held_out.size());
  model.Score(held_out.features, static_cast<int>(held_out.size()), {}, probabilities);
  int confident = 0;
  double mean_person = 0;
  double mean_other = 0;
  for (std::size_t i = 0; i < held_out.size(); ++i) {
    ASSERT_GE(probabilities[i], 0.0);
    ASSERT_LE(probabilities[i], 1.0);
    confident += (probabilities[i] > 0.5) == (held_out.labels[i] == 1);
    (held_out.labels[i] == 1 ? mean_person : mean_other) += probabilities[i];
  }
  EXPECT_GE(confident, 396);
  EXPECT_GT(mean_person / 100, 0.95);
  EXPECT_LT(mean_other / 300, 0.05);
  const std::span<const float> first(held_out.features.data(), 8);  // a person
  EXPECT_GT(model.Decision(first), 0.0);
  EXPECT_GT(model.Probability(first), 0.5);
}

// Overlapping blobs, where the cells differ in AUC and in support vectors.
TEST(SvmClassifierTest, GridPicksTheSparsestCellWithinTheAucTolerance) {
  const TrainingSet train = Blobs(300, 10, 2.5, 14);
  SvmTrainConfig config;
  config.c_grid = {0.1, 1.0, 10.0};
  config.gamma_grid = {0.1, 1.0, 3.0};
  config.folds = 3;
  config.auc_tolerance = 0.0;
  TrainReport best;
  TrainHumanClassifier(train, kLayout, config, &best);
  double max_auc = 0;
  for (const GridCell& g : best.grid) max_auc = std::max(max_auc, g.cv_auc);
  EXPECT_EQ(best.cv_auc, max_auc);

  config.auc_tolerance = 0.5;  // every cell qualifies
  TrainReport sparse;
  TrainHumanClassifier(train, kLayout, config, &sparse);
  int fewest = sparse.grid.front().support_vectors;
  for (const GridCell& g : sparse.grid) fewest = std::min(fewest, g.support_vectors);
  const bool chosen_is_sparsest =
      std::any_of(sparse.grid.begin(), sparse.grid.end(), [&](const GridCell& g) {
        return g.c == sparse.c && g.gamma == sparse.gamma && g.support_vectors == fewest;
      });
  EXPECT_TRUE(chosen_is_sparsest);
  EXPECT_EQ(sparse.grid, best.grid);  // the same cross-validation either way
}

TEST(SvmClassifierTest, RingAroundCentreNeedsAndGetsTheRbfKernel) {
  const TrainingSet train = RingAndCentre(450, 5);
  TrainReport report;
  const HumanClassifier model = TrainHumanClassifier(train, kLayout, SmallGrid(), &report);
  EXPECT_GT(report.cv_auc, 0.99);
  const TrainingSet held_out = RingAndCentre(600, 6);
  EXPECT_GE(Accuracy(model, held_out), 0.98);
  // Straight through the middle: others at both ends, a person at the centre — no linear
  // boundary does that.
  EXPECT_LT(model.Decision(std::vector<float>{-2.5f, 0.0f}), 0.0);
  EXPECT_GT(model.Decision(std::vector<float>{0.0f, 0.0f}), 0.0);
  EXPECT_LT(model.Decision(std::vector<float>{2.5f, 0.0f}), 0.0);
}

// Overlapping classes in 1D, x ~ N(±1, 1) with equal priors: the true posterior is
// 1 / (1 + exp(−2x)), and Platt scaling must come close to it.
TEST(SvmClassifierTest, PlattProbabilitiesAreCalibrated) {
  std::mt19937 rng(11);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  TrainingSet set;
  set.dims = 1;
  for (int i = 0; i < 1200; ++i) {
    const int label = i % 2;
    set.Add(std::vector<float>{noise(rng) + (label ? 1.0f : -1.0f)}, label);
  }
  SvmTrainConfig config = SmallGrid();
  config.c_grid = {1.0};
  const HumanClassifier model = TrainHumanClassifier(set, kLayout, config);
  for (float x = -1.5f; x <= 1.51f; x += 0.5f) {
    SCOPED_TRACE(x);
    EXPECT_NEAR(model.Probability(std::vector<float>{x}), 1.0 / (1.0 + std::exp(-2.0 * x)), 0.08);
  }
}

// 342 dimensions (the paper's feature count) and overlapping classes, so that there are
// hundreds of support vectors: the Eigen decision function is OpenCV's, sign flipped.
TEST(SvmClassifierTest, BatchDecisionsEqualOpenCvPredict) {
  const TrainingSet train = Blobs(600, 342, 2.0, 21);
  SvmTrainConfig config;
  config.c_grid = {10.0};
  config.gamma_grid = {1.0};
  config.folds = 2;
  const HumanClassifier model = TrainHumanClassifier(train, kLayout, config);
  EXPECT_GT(model.info().support_vectors, 200);
  const TrainingSet test = Blobs(300, 342, 2.0, 22);
  const int n = static_cast<int>(test.size());
  std::vector<double> fast(test.size());
  std::vector<double> per_row(test.size());
  std::vector<double> batch(test.size());
  model.Score(test.features, n, fast, {});
  model.DecisionsOpenCv(test.features, n, per_row, HumanClassifier::OpenCvPredict::kPerRow);
  model.DecisionsOpenCv(test.features, n, batch, HumanClassifier::OpenCvPredict::kBatch);
  double worst = 0;
  int persons_positive = 0;
  for (int i = 0; i < n; ++i) {
    worst = std::max(worst, std::abs(fast[i] - per_row[i]));
    EXPECT_EQ(per_row[i], batch[i]);
    persons_positive += (fast[i] > 0) == (test.labels[i] == 1);
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_GT(persons_positive, n * 3 / 4);  // the sign means person
}

TEST(SvmClassifierTest, BatchEqualsSingle) {
  const TrainingSet train = Blobs(300, 20, 3.0, 3);
  const HumanClassifier model = TrainHumanClassifier(train, kLayout, SmallGrid());
  // 600 samples span three scoring blocks.
  const TrainingSet test = Blobs(600, 20, 3.0, 4);
  const int n = static_cast<int>(test.size());
  std::vector<double> decisions(test.size());
  std::vector<double> probabilities(test.size());
  model.Score(test.features, n, decisions, probabilities);
  for (int i = 0; i < n; ++i) {
    const std::span<const float> row(test.features.data() + i * 20, 20);
    // Float matrix products of another shape round differently: equal to float precision.
    ASSERT_NEAR(model.Decision(row), decisions[i], 1e-5 * std::max(1.0, std::abs(decisions[i])));
    ASSERT_NEAR(model.Probability(row), probabilities[i], 1e-6);
    ASSERT_EQ(model.ProbabilityOfDecision(decisions[i]), probabilities[i]);
  }
}

TEST(SvmClassifierTest, ScoreRejectsBadInput) {
  const HumanClassifier model = TrainHumanClassifier(Blobs(60, 3, 4, 1), kLayout, SmallGrid());
  std::vector<float> features = {0, 0, 0, 1, 1, 1};
  std::vector<double> out(2);
  EXPECT_THROW(model.Score(features, 3, out, {}), std::invalid_argument);
  EXPECT_THROW(model.Score(features, 2, std::span<double>(out.data(), 1), {}),
               std::invalid_argument);
  EXPECT_THROW(model.Decision(std::vector<float>{1, 2}), std::invalid_argument);
  model.Score({}, 0, {}, {});  // nothing to do
  features[4] = std::numeric_limits<float>::infinity();
  const std::string error =
      MessageOf<std::invalid_argument>([&] { model.Score(features, 2, out, {}); });
  EXPECT_TRUE(Contains(error, "features[sample 1, dim 1] = inf")) << error;

  const HumanClassifier empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_EQ(empty.dims(), 0);
  EXPECT_THROW(empty.Decision(std::vector<float>{}), std::logic_error);
  EXPECT_THROW(empty.Save("unused.yml"), std::logic_error);
}

TEST(SvmClassifierTest, SaveLoadKeepsDecisionsAndMetadata) {
  const TempDir dir;
  const TrainingSet train = Blobs(300, 6, 4.0, 8);
  const std::string layout = "navgraph.human_features.v1:f1=1,f2=1,f3=3";
  const HumanClassifier model = TrainHumanClassifier(train, layout, SmallGrid());
  const TrainingSet test = Blobs(100, 6, 4.0, 9);
  const std::vector<double> expected = Decisions(model, test);
  for (const std::string name : {"model.yml", "model.yml.gz"}) {
    SCOPED_TRACE(name);
    model.Save(dir / name);
    const HumanClassifier loaded = HumanClassifier::Load(dir / name, layout, 6);
    EXPECT_EQ(loaded.layout(), layout);
    EXPECT_EQ(loaded.dims(), 6);
    EXPECT_EQ(Decisions(loaded, test), expected);  // bit for bit
    const ClassifierInfo& a = model.info();
    const ClassifierInfo& b = loaded.info();
    EXPECT_EQ(a.c, b.c);
    EXPECT_EQ(a.gamma, b.gamma);
    EXPECT_EQ(a.cv_auc, b.cv_auc);
    EXPECT_EQ(a.platt_a, b.platt_a);
    EXPECT_EQ(a.platt_b, b.platt_b);
    EXPECT_EQ(a.folds, b.folds);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.samples, b.samples);
    EXPECT_EQ(a.positives_used, b.positives_used);
    EXPECT_EQ(a.support_vectors, b.support_vectors);
    EXPECT_EQ(HumanClassifier::Load(dir / name).layout(), layout);
  }
  EXPECT_LT(std::filesystem::file_size(dir / "model.yml.gz"),
            std::filesystem::file_size(dir / "model.yml") / 2);
  EXPECT_THROW(model.Save(dir / "no/such/dir/model.yml"), std::runtime_error);
}

TEST(SvmClassifierTest, SameInputsGiveByteIdenticalModels) {
  const TempDir dir;
  const TrainingSet train = Blobs(300, 5, 3.0, 12);
  SvmTrainConfig config = SmallGrid();
  config.seed = 42;
  TrainHumanClassifier(train, kLayout, config).Save(dir / "a.yml");
  TrainHumanClassifier(train, kLayout, config).Save(dir / "b.yml");
  TrainHumanClassifier(train, kLayout, config).Save(dir / "a.yml.gz");
  TrainHumanClassifier(train, kLayout, config).Save(dir / "b.yml.gz");
  EXPECT_EQ(ReadBytes(dir / "a.yml"), ReadBytes(dir / "b.yml"));
  EXPECT_EQ(ReadBytes(dir / "a.yml.gz"), ReadBytes(dir / "b.yml.gz"));
  config.seed = 43;  // other folds, other out-of-fold decisions, another Platt fit
  TrainHumanClassifier(train, kLayout, config).Save(dir / "c.yml");
  EXPECT_NE(ReadBytes(dir / "a.yml"), ReadBytes(dir / "c.yml"));
}

TEST(SvmClassifierTest, LoadRejectsWrongOrBrokenFilesNamingThem) {
  const TempDir dir;
  const HumanClassifier model = TrainHumanClassifier(Blobs(120, 4, 4.0, 1), kLayout, SmallGrid());
  const std::string good = dir / "good.yml";
  model.Save(good);
  const std::string text = ReadBytes(good);

  const auto load_error = [](const std::string& path, std::string_view layout = kLayout,
                             int dims = 4) {
    return MessageOf<std::runtime_error>([&] { HumanClassifier::Load(path, layout, dims); });
  };
  std::string e = load_error(good, "navgraph.other.v1:x=4");
  EXPECT_TRUE(Contains(e, good) && Contains(e, "layout") && Contains(e, "navgraph.other.v1:x=4"))
      << e;
  e = load_error(good, kLayout, 342);
  EXPECT_TRUE(Contains(e, good) && Contains(e, "dims = 4") && Contains(e, "342")) << e;
  e = load_error(dir / "missing.yml");
  EXPECT_TRUE(Contains(e, dir / "missing.yml") && Contains(e, "no such file")) << e;

  // Truncated anywhere: mid-number, at a line end, just before the end marker.
  const std::size_t end_marker = text.rfind("end:");
  ASSERT_NE(end_marker, std::string::npos);
  for (const std::size_t size :
       {text.size() / 3, text.size() / 2 + 7, text.rfind('\n', text.size() * 9 / 10) + 1,
        end_marker, text.size() - 5}) {
    SCOPED_TRACE(size);
    const std::string cut = dir / ("cut" + std::to_string(size) + ".yml");
    WriteBytes(cut, text.substr(0, size));
    e = load_error(cut);
    EXPECT_TRUE(Contains(e, cut)) << e;
  }

  // The gzip form, cut short.
  const std::string gz = dir / "good.yml.gz";
  model.Save(gz);
  const std::string gz_bytes = ReadBytes(gz);
  const std::string cut_gz = dir / "cut.yml.gz";
  WriteBytes(cut_gz, gz_bytes.substr(0, gz_bytes.size() / 2));
  e = load_error(cut_gz);
  EXPECT_TRUE(Contains(e, cut_gz)) << e;

  // One support vector line gone: the SVM no longer matches its decision function.
  std::string missing_sv = text;
  const std::size_t sv = missing_sv.find("support_vectors:\n");
  ASSERT_NE(sv, std::string::npos);
  const std::size_t row = missing_sv.find('\n', sv) + 1;
  missing_sv.erase(row, missing_sv.find('\n', row) + 1 - row);
  const std::string broken_svm = dir / "broken_svm.yml";
  WriteBytes(broken_svm, missing_sv);
  e = load_error(broken_svm);
  EXPECT_TRUE(Contains(e, broken_svm)) << e;

  const std::string plain = dir / "notes.txt";
  WriteBytes(plain, "just some notes\nnot a model\n");
  e = load_error(plain);
  EXPECT_TRUE(Contains(e, plain)) << e;
  const std::string empty = dir / "empty.yml";
  WriteBytes(empty, "");
  EXPECT_TRUE(Contains(load_error(empty), empty));
  const std::string other = dir / "other.yml";
  WriteBytes(other, "%YAML:1.0\n---\nformat: something.else\nversion: 1\n");
  e = load_error(other);
  EXPECT_TRUE(Contains(e, other) && Contains(e, "not a navgraph human classifier")) << e;
  const std::string binary = dir / "random.bin";
  WriteBytes(binary, std::string("\x1f\x8b\x08\x00garbage\xff\xfe", 14));
  EXPECT_TRUE(Contains(load_error(binary), binary));

  std::string newer = text;
  newer.replace(newer.find("version: 1"), 10, "version: 2");
  const std::string v2 = dir / "v2.yml";
  WriteBytes(v2, newer);
  e = load_error(v2);
  EXPECT_TRUE(Contains(e, v2) && Contains(e, "version 2")) << e;

  // A consistent-looking file whose scaling does not match dims.
  std::string short_scale = text;
  const std::size_t scale = short_scale.find("scale: [");
  ASSERT_NE(scale, std::string::npos);
  const std::size_t comma = short_scale.find(',', scale);
  const std::size_t close = short_scale.find(']', scale);
  short_scale.erase(comma, close - comma);
  const std::string inconsistent = dir / "inconsistent.yml";
  WriteBytes(inconsistent, short_scale);
  e = load_error(inconsistent);
  EXPECT_TRUE(Contains(e, inconsistent) && Contains(e, "scaling.scale")) << e;
}

// Scenes hold near-copies of one cluster and a label drawn per scene: the label is not
// predictable from the features of another scene. Ungrouped folds see the same scene on
// both sides and score far above chance; grouped folds do not.
TEST(SvmClassifierTest, GroupedFoldsNeverSplitAScene) {
  std::mt19937 rng(17);
  std::normal_distribution<float> wide(0.0f, 3.0f);
  std::normal_distribution<float> tight(0.0f, 0.05f);
  TrainingSet set;
  set.dims = 4;
  for (int scene = 0; scene < 40; ++scene) {
    const int label = scene % 2;
    std::vector<float> centre(4);
    for (float& c : centre) c = wide(rng);
    for (int k = 0; k < 8; ++k) {
      std::vector<float> sample = centre;
      for (float& v : sample) v += tight(rng);
      set.Add(sample, label, 100 + scene);
    }
  }
  SvmTrainConfig config;
  config.c_grid = {10.0};
  config.gamma_grid = {3.0};
  config.folds = 4;
  TrainReport grouped;
  TrainHumanClassifier(set, kLayout, config, &grouped);
  EXPECT_EQ(grouped.folds, 4);
  std::map<int, std::set<int>> folds_of_scene;
  for (std::size_t i = 0; i < grouped.cv_indices.size(); ++i) {
    folds_of_scene[set.groups[grouped.cv_indices[i]]].insert(grouped.cv_folds[i]);
  }
  EXPECT_EQ(folds_of_scene.size(), 40u);
  for (const auto& [scene, folds] : folds_of_scene) EXPECT_EQ(folds.size(), 1u) << scene;
  EXPECT_LT(grouped.cv_auc, 0.8);

  TrainingSet ungrouped_set = set;
  ungrouped_set.groups.clear();
  TrainReport ungrouped;
  TrainHumanClassifier(ungrouped_set, kLayout, config, &ungrouped);
  EXPECT_GT(ungrouped.cv_auc, 0.95);

  // Fewer scenes than folds: one fold per scene.
  TrainingSet three_scenes = set;
  for (int& g : three_scenes.groups) g = g % 3;
  TrainReport three;
  TrainHumanClassifier(three_scenes, kLayout, config, &three);
  EXPECT_EQ(three.folds, 3);

  // Two scenes, persons in only one: a fold trains on others alone.
  TrainingSet split = set;
  for (std::size_t i = 0; i < split.size(); ++i) split.groups[i] = split.labels[i];
  const std::string error =
      MessageOf<std::invalid_argument>([&] { TrainHumanClassifier(split, kLayout, config); });
  EXPECT_TRUE(Contains(error, "fold")) << error;
}

TEST(SvmClassifierTest, SubsampleIsStratifiedAndBounded) {
  const TrainingSet set = Blobs(1000, 3, 4.0, 30);  // 250 persons
  SvmTrainConfig config = SmallGrid();
  config.max_training_samples = 200;
  TrainReport report;
  const HumanClassifier model = TrainHumanClassifier(set, kLayout, config, &report);
  EXPECT_EQ(report.samples_used, 200u);
  EXPECT_EQ(report.positives_used, 50u);
  EXPECT_EQ(report.cv_indices.size(), 200u);
  EXPECT_TRUE(std::is_sorted(report.cv_indices.begin(), report.cv_indices.end()));
  EXPECT_EQ(std::set<std::size_t>(report.cv_indices.begin(), report.cv_indices.end()).size(), 200u);
  EXPECT_EQ(model.info().samples, 1000u);
  EXPECT_EQ(model.info().positives, 250u);
  EXPECT_EQ(model.info().samples_used, 200u);
  EXPECT_LE(model.info().support_vectors, 200);
}

}  // namespace
}  // namespace navgraph::perception
