// The pose-graph optimiser (paper Sec. 5.1) head to head with Ceres on the standard
// benchmarks (shared/data/posegraphs): the same g2o error e = t2v(Z⁻¹·Xa⁻¹·Xb) (quaternion
// vector part in SE3, normalised angle in SE2) weighted by chol(Ω) so that |r|² = eᵀΩe,
// the same initial guess and gauge, single-threaded; both final χ² computed by our
// evaluator. Prints a markdown table (docs/mapping-pose-graph.md).
//
//   OPENBLAS_NUM_THREADS=1 build/bench/mapping_pose_graph_bench [--runs N] [--files a,b,..]
//       [--method gn|lm] [--no-ceres] [--ceres-max-seconds S]

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "mapping/pose_graph.hpp"
#include "mapping/pose_graph_io.hpp"

// OpenBLAS (the BLAS CHOLMOD's supernodal factorisation calls) may spawn threads; the
// figures are single-threaded. Weak: absent with another BLAS.
extern "C" void openblas_set_num_threads(int) __attribute__((weak));

namespace {

namespace mp = navgraph::mapping;

bool g_verbose = false;  // per-iteration traces of our optimiser on stderr
mp::FillOrdering g_ordering = mp::FillOrdering::kBlockAmd;
int g_doublings = -1;      // -1: the default
int g_anderson = -1;       // -1: the default
double g_tolerance = 0.0;  // 0: the default

struct Reference {
  const char* file;
  double chi2;
  double alternative;  // another minimum good solvers reach (MIT), 0 = none
};

// The best known χ² of each file (from its own estimates, or the chained guess).
const Reference kReferences[] = {
    {"tinyGrid3D", 6.727882, 0},     {"smallGrid3D", 458.1538, 0}, {"sphere2500", 727.1493, 0},
    {"parking-garage", 1.238684, 0}, {"torus3D", 19972.36, 0},     {"intel", 45.0047, 0},
    {"CSAIL", 40.55513, 0},          {"manhattan", 3549.037, 0},   {"MIT", 526.33, 770.66},
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// ---- Ceres, g2o's residual ---------------------------------------------------------

template <typename T>
T NormalizeAngleJet(const T& a) {
  const T two_pi(2.0 * std::numbers::pi);
  return a - two_pi * ceres::floor((a + T(std::numbers::pi)) / two_pi);
}

struct Se2Residual {
  Se2Residual(const mp::Pose2& z, const Eigen::Matrix3d& info)
      : z_(z), sqrt_info_(info.llt().matrixU()) {}
  template <typename T>
  bool operator()(const T* a, const T* b, T* r) const {
    // P = Xa⁻¹·Xb, E = Z⁻¹·P.
    const T ca = ceres::cos(a[2]), sa = ceres::sin(a[2]);
    const T dx = b[0] - a[0], dy = b[1] - a[1];
    const T px = ca * dx + sa * dy, py = -sa * dx + ca * dy;
    const double cz = std::cos(z_.theta), sz = std::sin(z_.theta);
    const T qx = px - T(z_.x), qy = py - T(z_.y);
    Eigen::Matrix<T, 3, 1> e;
    e << cz * qx + sz * qy, -sz * qx + cz * qy, NormalizeAngleJet(b[2] - a[2] - T(z_.theta));
    Eigen::Map<Eigen::Matrix<T, 3, 1>> residual(r);
    residual = sqrt_info_.cast<T>() * e;
    return true;
  }
  mp::Pose2 z_;
  Eigen::Matrix3d sqrt_info_;
};

struct Se3Residual {
  Se3Residual(const Eigen::Isometry3d& z, const Eigen::Matrix<double, 6, 6>& info)
      : tz_(z.translation()),
        qz_(Eigen::Quaterniond(z.linear())),
        sqrt_info_(info.llt().matrixU()) {}
  template <typename T>
  bool operator()(const T* ta_p, const T* qa_p, const T* tb_p, const T* qb_p, T* r) const {
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> ta(ta_p), tb(tb_p);
    Eigen::Map<const Eigen::Quaternion<T>> qa(qa_p), qb(qb_p);
    const Eigen::Quaternion<T> qa_inv = qa.conjugate();
    const Eigen::Matrix<T, 3, 1> tp = qa_inv * (tb - ta);
    const Eigen::Quaternion<T> qz_inv = qz_.conjugate().cast<T>();
    const Eigen::Quaternion<T> qe = qz_inv * (qa_inv * qb);
    Eigen::Matrix<T, 6, 1> e;
    e.template head<3>() = qz_inv * (tp - tz_.cast<T>());
    // g2o's t2v: the quaternion with w ≥ 0 (qa, qb are unit quaternions: the manifold).
    const T sign = qe.w() < T(0.0) ? T(-1.0) : T(1.0);
    e.template tail<3>() = sign * qe.vec();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> residual(r);
    residual = sqrt_info_.cast<T>() * e;
    return true;
  }
  Eigen::Vector3d tz_;
  Eigen::Quaterniond qz_;
  Eigen::Matrix<double, 6, 6> sqrt_info_;
};

struct CeresRun {
  int iterations = 0;
  double chi2 = 0.0;
  double seconds = 0.0;
  std::string termination;
  double seconds_to_reference = -1.0;  // first iteration with χ² ≤ reference·(1 + 1e-6)
};

double g_reference = 0.0;  // the best known χ² of the file being measured

// Ceres's cost is ½|r|² of the same residual: χ² = 2·cost.
double CeresSecondsToReference(const ceres::Solver::Summary& s) {
  for (const auto& it : s.iterations) {
    if (2.0 * it.cost <= g_reference * (1.0 + 1e-6)) return it.cumulative_time_in_seconds;
  }
  return -1.0;
}

ceres::Solver::Options CeresOptions(double max_seconds) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  o.num_threads = 1;
  o.max_num_iterations = 100;
  // Tolerances tight enough to reach the optimum to 1e-6 (Ceres's defaults stop earlier).
  o.function_tolerance = 1e-9;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-10;
  o.max_solver_time_in_seconds = max_seconds;
  o.logging_type = ceres::SILENT;
  return o;
}

template <class Graph>
std::vector<bool> Gauge(const Graph& g) {
  std::vector<bool> fixed(g.NumVertices(), false);
  bool any = false;
  for (int i = 0; i < g.NumVertices(); ++i) any |= (fixed[i] = g.vertices()[i].fixed);
  if (!any) fixed[0] = true;
  return fixed;
}

CeresRun RunCeres(mp::PoseGraph2D g, double max_seconds) {
  std::vector<std::array<double, 3>> x(g.NumVertices());
  std::map<int, int> index;
  for (int i = 0; i < g.NumVertices(); ++i) {
    const auto& v = g.vertices()[i];
    x[i] = {v.state.t.x(), v.state.t.y(), v.state.theta};
    index[v.id] = i;
  }
  ceres::Problem problem;
  for (const auto& e : g.edges()) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Se2Residual, 3, 3, 3>(
                                 new Se2Residual(e.measurement, e.information)),
                             nullptr, x[index[e.from]].data(), x[index[e.to]].data());
  }
  const auto fixed = Gauge(g);
  for (int i = 0; i < g.NumVertices(); ++i) {
    if (fixed[i]) problem.SetParameterBlockConstant(x[i].data());
  }
  ceres::Solver::Summary summary;
  ceres::Solve(CeresOptions(max_seconds), &problem, &summary);
  for (int i = 0; i < g.NumVertices(); ++i) {
    g.SetEstimate(g.vertices()[i].id, mp::Pose2{x[i][0], x[i][1], x[i][2]});
  }
  return {static_cast<int>(summary.iterations.size()) - 1, g.Chi2(), summary.total_time_in_seconds,
          ceres::TerminationTypeToString(summary.termination_type),
          CeresSecondsToReference(summary)};
}

CeresRun RunCeres(mp::PoseGraph3D g, double max_seconds) {
  const int n = g.NumVertices();
  std::vector<std::array<double, 3>> t(n);
  std::vector<std::array<double, 4>> q(n);  // x y z w (Eigen's storage order)
  std::map<int, int> index;
  for (int i = 0; i < n; ++i) {
    const auto& v = g.vertices()[i];
    t[i] = {v.state.t.x(), v.state.t.y(), v.state.t.z()};
    q[i] = {v.state.q.x(), v.state.q.y(), v.state.q.z(), v.state.q.w()};
    index[v.id] = i;
  }
  ceres::Problem problem;
  for (const auto& e : g.edges()) {
    const int a = index[e.from], b = index[e.to];
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Se3Residual, 6, 3, 4, 3, 4>(
                                 new Se3Residual(e.measurement, e.information)),
                             nullptr, t[a].data(), q[a].data(), t[b].data(), q[b].data());
  }
  for (int i = 0; i < n; ++i) {
    problem.SetManifold(q[i].data(), new ceres::EigenQuaternionManifold);
  }
  const auto fixed = Gauge(g);
  for (int i = 0; i < n; ++i) {
    if (fixed[i]) {
      problem.SetParameterBlockConstant(t[i].data());
      problem.SetParameterBlockConstant(q[i].data());
    }
  }
  ceres::Solver::Summary summary;
  ceres::Solve(CeresOptions(max_seconds), &problem, &summary);
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() =
        Eigen::Quaterniond(q[i][3], q[i][0], q[i][1], q[i][2]).normalized().toRotationMatrix();
    p.translation() = Eigen::Vector3d(t[i][0], t[i][1], t[i][2]);
    g.SetEstimate(g.vertices()[i].id, p);
  }
  return {static_cast<int>(summary.iterations.size()) - 1, g.Chi2(), summary.total_time_in_seconds,
          ceres::TerminationTypeToString(summary.termination_type),
          CeresSecondsToReference(summary)};
}

// ---- the table ---------------------------------------------------------------------

struct Row {
  std::string file;
  int dimension = 0, vertices = 0, edges = 0;
  std::string method, termination;
  int iterations = 0;
  double chi2 = 0, seconds = 0;
  double seconds_to_reference = -1.0;
  CeresRun ceres;
  bool has_ceres = false;
  int ceres_runs = 0;
  double reference = 0, alternative = 0;
};

double Relative(double chi2, double ref) { return std::abs(chi2 - ref) / ref; }

// (χ² − best)/best, signed: negative when below the best known value (✓ when not above
// it by more than 1e-6).
std::string RelText(double chi2, const Row& r) {
  char buf[64];
  double ref = r.reference;
  const char* which = "";
  if (r.alternative > 0 && Relative(chi2, r.alternative) < Relative(chi2, r.reference)) {
    ref = r.alternative;
    which = " (vs 770.66)";
  }
  const double rel = (chi2 - ref) / ref;
  std::snprintf(buf, sizeof buf, "%+.1e%s%s", rel, rel <= 1e-6 ? " ✓" : "", which);
  return buf;
}

template <class Graph>
Row Measure(const std::string& name, const Graph& original, const mp::OptimizerOptions& options,
            int runs, bool ceres, int ceres_runs, double ceres_max_seconds) {
  Row row;
  row.file = name;
  row.dimension = Graph::kDof == 3 ? 2 : 3;
  row.vertices = original.NumVertices();
  row.edges = original.NumEdges();
  row.method = options.method == mp::Method::kGaussNewton ? "GN" : "LM";
  std::vector<double> times, to_reference;
  for (int k = 0; k < runs; ++k) {
    Graph g = original;  // a fresh copy: the symbolic analysis is part of the time
    const mp::Summary s = g.Optimize(options);
    times.push_back(s.seconds);
    for (const auto& it : s.per_iteration) {
      if (it.chi2 <= g_reference * (1.0 + 1e-6)) {
        to_reference.push_back(it.seconds);
        break;
      }
    }
    row.iterations = s.iterations;
    row.chi2 = s.final_chi2;
    row.termination = mp::ToString(s.termination);
    if (g_verbose && k == 0) {
      std::fprintf(stderr,
                   "%s: %d factorisations, linear solver %.4f s, setup %.4f s of %.4f s; "
                   "nnz(L) %.0f; %s\n",
                   name.c_str(), s.factorizations, s.linear_solver_seconds, s.setup_seconds,
                   s.seconds, s.factor_nonzeros, s.message.c_str());
      for (const auto& it : s.per_iteration) {
        std::fprintf(stderr, "  %3d chi2 %.10g lambda %.3g step %.3g %s %.4f s\n", it.iteration,
                     it.chi2, it.lambda, it.step_norm, it.accepted ? "" : "rejected", it.seconds);
      }
    }
  }
  row.seconds = Median(times);
  if (to_reference.size() == times.size()) row.seconds_to_reference = Median(to_reference);
  if (ceres) {
    std::vector<double> ct, cr;
    for (int k = 0; k < ceres_runs; ++k) {
      row.ceres = RunCeres(original, ceres_max_seconds);
      ct.push_back(row.ceres.seconds);
      if (row.ceres.seconds_to_reference >= 0) cr.push_back(row.ceres.seconds_to_reference);
    }
    row.ceres.seconds = Median(ct);
    row.ceres.seconds_to_reference = cr.size() == ct.size() ? Median(cr) : -1.0;
    row.has_ceres = true;
    row.ceres_runs = ceres_runs;
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  std::string method = "default";
  std::vector<std::string> files = {"tinyGrid3D", "smallGrid3D", "sphere2500", "parking-garage",
                                    "torus3D",    "intel",       "MIT",        "CSAIL",
                                    "manhattan"};
  bool ceres = true;
  double ceres_max_seconds = 120.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--method" && i + 1 < argc) {
      method = argv[++i];
    } else if (a == "--files" && i + 1 < argc) {
      files.clear();
      std::stringstream s(argv[++i]);
      for (std::string f; std::getline(s, f, ',');) files.push_back(f);
    } else if (a == "--ordering" && i + 1 < argc) {
      const std::string o = argv[++i];
      g_ordering = o == "metis"     ? mp::FillOrdering::kMetis
                   : o == "nesdis"  ? mp::FillOrdering::kNesdis
                   : o == "cholmod" ? mp::FillOrdering::kCholmodChoice
                   : o == "amd"     ? mp::FillOrdering::kAmd
                                    : mp::FillOrdering::kBlockAmd;
    } else if (a == "--doublings" && i + 1 < argc) {
      g_doublings = std::atoi(argv[++i]);
    } else if (a == "--anderson" && i + 1 < argc) {
      g_anderson = std::atoi(argv[++i]);
    } else if (a == "--tolerance" && i + 1 < argc) {
      g_tolerance = std::atof(argv[++i]);
    } else if (a == "--verbose") {
      g_verbose = true;
    } else if (a == "--no-ceres") {
      ceres = false;
    } else if (a == "--ceres-max-seconds" && i + 1 < argc) {
      ceres_max_seconds = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--runs N] [--files a,b] [--method gn|lm|default] [--no-ceres] "
                   "[--ceres-max-seconds S]\n",
                   argv[0]);
      return 2;
    }
  }
  if (openblas_set_num_threads) openblas_set_num_threads(1);
  const std::string dir = std::string(NAVGRAPH_DATA_DIR) + "/posegraphs/";
  std::vector<Row> rows;
  for (const auto& name : files) {
    const auto ref = std::find_if(std::begin(kReferences), std::end(kReferences),
                                  [&](const Reference& r) { return name == r.file; });
    mp::G2oFile f;
    try {
      f = mp::ReadG2o(dir + name + ".g2o");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 1;
    }
    g_reference = ref != std::end(kReferences) ? ref->chi2 : 0.0;
    mp::OptimizerOptions options;
    if (method == "gn") options.method = mp::Method::kGaussNewton;
    if (method == "lm") options.method = mp::Method::kLevenbergMarquardt;
    options.ordering = g_ordering;
    if (g_doublings >= 0) options.max_step_doublings = g_doublings;
    if (g_anderson >= 0) options.anderson_memory = g_anderson;
    if (g_tolerance > 0) options.relative_chi2_tolerance = g_tolerance;
    // Ceres on torus3D takes tens of seconds a run: fewer runs there.
    const int ceres_runs = name == "torus3D" ? std::min(runs, 1) : std::min(runs, 3);
    Row row = f.dimension == 2
                  ? Measure(name, f.graph2d, options, runs, ceres, ceres_runs, ceres_max_seconds)
                  : Measure(name, f.graph3d, options, runs, ceres, ceres_runs, ceres_max_seconds);
    if (ref != std::end(kReferences)) {
      row.reference = ref->chi2;
      row.alternative = ref->alternative;
    }
    std::fprintf(stderr, "%s: ours %.7g in %.4f s (%d it, %s)", name.c_str(), row.chi2, row.seconds,
                 row.iterations, row.termination.c_str());
    if (row.has_ceres)
      std::fprintf(stderr, "; ceres %.7g in %.4f s (%d it, %s)", row.ceres.chi2, row.ceres.seconds,
                   row.ceres.iterations, row.ceres.termination.c_str());
    std::fprintf(stderr, "\n");
    rows.push_back(row);
  }

  std::printf(
      "| file | dim | V / E | ours | it | final χ² | rel. diff | time [s] | to best [s] | Ceres it "
      "| "
      "Ceres χ² | rel. diff | Ceres time [s] | to best [s] | speed-up |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  auto when = [](double s) {
    char buf[32];
    if (s < 0) return std::string("—");
    std::snprintf(buf, sizeof buf, "%.4f", s);
    return std::string(buf);
  };
  for (const auto& r : rows) {
    std::printf("| %s | %dD | %d / %d | %s (%s) | %d | %.7g | %s | %.4f | %s |", r.file.c_str(),
                r.dimension, r.vertices, r.edges, r.method.c_str(), r.termination.c_str(),
                r.iterations, r.chi2, RelText(r.chi2, r).c_str(), r.seconds,
                when(r.seconds_to_reference).c_str());
    if (r.has_ceres) {
      std::printf(" %d (%s) | %.7g | %s | %.4f%s | %s | %.2f× |\n", r.ceres.iterations,
                  r.ceres.termination.c_str(), r.ceres.chi2, RelText(r.ceres.chi2, r).c_str(),
                  r.ceres.seconds, r.ceres_runs < 3 ? " (1 run)" : "",
                  when(r.ceres.seconds_to_reference).c_str(), r.ceres.seconds / r.seconds);
    } else {
      std::printf(" | | | | | |\n");
    }
  }
  std::printf(
      "\nours: median of %d runs, Ceres: median of up to 3 (torus3D: 1); single-threaded "
      "(openblas_set_num_threads(1) %s)\n",
      runs, openblas_set_num_threads ? "called" : "not available");
  return 0;
}
