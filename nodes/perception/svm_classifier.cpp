#include "perception/svm_classifier.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <climits>
#include <cmath>
#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "perception/svm_model.hpp"

namespace navgraph::perception {
namespace {

constexpr const char* kScalingMethod = "standardize";
// Samples scored per matrix product: bounds the scratch (kBlock x support vectors floats).
constexpr int kBlock = 256;

std::string Quoted(std::string_view s) { return "'" + std::string(s) + "'"; }

}  // namespace

// ---- the model ---------------------------------------------------------------------------

namespace internal {

RbfDecision RbfDecision::FromSvm(const cv::ml::SVM& svm) {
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

void RbfDecision::Evaluate(const float* rows, int n, double* out) const {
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

std::vector<float> SvmModel::ScaleChecked(std::span<const float> features, int n,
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

}  // namespace internal

// ---- HumanClassifier ---------------------------------------------------------------------

HumanClassifier::HumanClassifier() = default;
HumanClassifier::HumanClassifier(std::shared_ptr<const internal::SvmModel> impl)
    : impl_(std::move(impl)) {}

HumanClassifier HumanClassifier::FromModel(std::shared_ptr<const internal::SvmModel> model) {
  return HumanClassifier(std::move(model));
}

const internal::SvmModel& HumanClassifier::impl() const {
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

// ---- file --------------------------------------------------------------------------------

void HumanClassifier::Save(const std::string& path) const {
  const internal::SvmModel& m = impl();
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
  auto impl = std::make_shared<internal::SvmModel>();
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
    impl->rbf = internal::RbfDecision::FromSvm(*impl->svm);
    info.support_vectors = static_cast<int>(impl->rbf.support.rows());
    if (reader.Int(training, "support_vectors", t) != info.support_vectors) {
      throw reader.Fail("training.support_vectors differs from the SVM's");
    }
  } catch (const cv::Exception& e) {
    // A parse error names the place in func ("<file>(<line>): <reason>").
    const std::string detail = e.code == cv::Error::StsParseError ? e.func : e.err;
    throw reader.Fail("corrupt or not a model file (OpenCV: " + detail + ")");
  } catch (const internal::ModelError& e) {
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
  const internal::SvmModel& m = impl();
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
  const internal::SvmModel& m = impl();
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
