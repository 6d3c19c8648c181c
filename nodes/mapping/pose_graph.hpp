#pragma once

// The pose graph of graph-based SLAM (paper Sec. 5.1, Eq. 3-9): nodes are robot poses,
// edges relative measurements with information matrices; the optimiser minimises
// Σ eᵀΩe by Gauss-Newton (or Levenberg-Marquardt) on the sparse information matrix H,
// solved by a CHOLMOD Cholesky factorisation whose symbolic analysis is reused.
//
// The error of an edge i→j is g2o's: e = t2v(Z⁻¹·Xi⁻¹·Xj), the angle normalised to
// (−π, π] in SE(2), [translation; vector part of the quaternion (w ≥ 0)] in SE(3); the
// state update is right-multiplied, X ← X·v2t(Δ) (SE(3): Δ = [dt; dq], q = (√(1−|dq|²), dq)).
// docs/mapping-pose-graph.md.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "navgraph/base/se2.hpp"

namespace navgraph::mapping {

// A pose in SE(2): position [m] and heading [rad].
using Pose2 = base::Pose2;

// The robust kernel of one edge (g2o's definitions, on s = eᵀΩe):
// Huber ρ(s) = s for s ≤ δ², 2δ√s − δ² beyond; Cauchy ρ(s) = δ²·log(1 + s/δ²).
struct RobustKernel {
  enum class Type { kNone, kHuber, kCauchy };
  Type type = Type::kNone;
  double delta = 1.0;  // δ, in units of √χ² (the Mahalanobis distance where it bends)

  static RobustKernel None() { return {}; }
  static RobustKernel Huber(double d) { return {Type::kHuber, d}; }
  static RobustKernel Cauchy(double d) { return {Type::kCauchy, d}; }
};

enum class Method { kGaussNewton, kLevenbergMarquardt };

// The fill-reducing ordering of CHOLMOD's symbolic analysis (done once per structure).
enum class FillOrdering {
  kBlockAmd,       // AMD on the graph of pose blocks (as Ceres orders), expanded
  kAmd,            // approximate minimum degree on the scalar pattern
  kMetis,          // METIS nested dissection (Debian's CHOLMOD is built with it)
  kNesdis,         // CHOLMOD's own nested dissection (METIS-based)
  kCholmodChoice,  // CHOLMOD's default: AMD, then METIS/NESDIS if AMD fills much
};

// Options of PoseGraph*::Optimize. The defaults reach the best known χ² of the
// standard benchmarks (docs/mapping-pose-graph.md).
struct OptimizerOptions {
  Method method = Method::kGaussNewton;  // GN: on the benchmarks faster than LM, never worse
  int max_iterations = 100;              // outer iterations (LM: accepted or not)
  // Converged when the relative decrease of the (robust) cost of one iteration,
  // (F_prev − F)/F_prev, falls below this (g2o's and Ceres's function tolerance). 1e-7
  // leaves F within 1e-6 of the optimum even where GN converges only linearly (rate
  // up to ≈ 0.9); where it converges quadratically, far closer.
  double relative_chi2_tolerance = 1e-7;
  // Converged when the largest component of the increment Δ [m, rad] falls below this.
  double step_tolerance = 1e-9;
  // Converged when the cost itself falls below this (a noise-free graph).
  double absolute_chi2_tolerance = 1e-18;
  // LM: damp with λ·diag(H) (Marquardt) instead of λ·I (Levenberg, g2o's).
  bool lm_diagonal_scaling = false;
  // LM: initial damping λ = initial_lambda_factor · u, u = max(diag H) for λ·I, 1 for
  // λ·diag(H).
  double initial_lambda_factor = 1e-5;
  // LM: give up (no further progress) when λ exceeds this multiple of u.
  double max_lambda_factor = 1e10;
  // GN: when a step raises the cost, retry it halved, at most this many times
  // (0 = pure Gauss-Newton, every step taken).
  int max_step_halvings = 0;
  // GN: after a step that lowers the cost, try it doubled, up to this many times, and
  // keep the best (0 = off). Cheap (an error evaluation each) and it speeds up the
  // linear convergence of large-residual graphs.
  int max_step_doublings = 0;
  // GN: Anderson acceleration over this many past steps (0 = off); the accelerated
  // point replaces the GN step only when its cost is lower (docs/mapping-pose-graph.md).
  int anderson_memory = 10;
  FillOrdering ordering = FillOrdering::kBlockAmd;
  // Keep the per-iteration records in Summary::per_iteration.
  bool record_iterations = true;

  // "" when valid; otherwise one line per bad field: "<field> = <value>. Violated
  // constraint: <constraint>".
  std::string Validate() const;
};

enum class Termination {
  kConverged,           // relative χ² change, step size or absolute χ² below tolerance
  kMaxIterations,       // max_iterations reached first
  kNoProgress,          // LM: λ grew past its limit without a step that lowers the cost
  kDiverged,            // the cost became NaN/inf
  kLinearSolverFailed,  // H was not positive definite (e.g. a gauge left free)
  kInvalidOptions,      // Options::Validate() failed; nothing was changed
  kNothingToOptimize,   // every vertex fixed, or no edges
};

const char* ToString(Termination t);

struct IterationRecord {
  int iteration = 0;
  double chi2 = 0.0;         // after the iteration (g2o's χ², no kernel)
  double robust_cost = 0.0;  // Σ ρ(eᵀΩe), what the optimiser minimises
  double lambda = 0.0;       // LM damping used (0 for GN)
  double step_norm = 0.0;    // max |Δ| of the step tried
  bool accepted = true;      // LM: whether the step was taken
  double seconds = 0.0;      // since Optimize started
};

struct Summary {
  int iterations = 0;  // outer iterations run
  int vertices = 0;
  int edges = 0;
  int dimension = 0;  // 2 or 3
  double initial_chi2 = 0.0;
  double final_chi2 = 0.0;
  double initial_robust_cost = 0.0;
  double final_robust_cost = 0.0;
  double seconds = 0.0;                // wall time of Optimize
  double linear_solver_seconds = 0.0;  // factorisation + solve
  double setup_seconds = 0.0;          // pattern, scatter map and symbolic analysis (0 if reused)
  double factor_nonzeros = 0.0;        // nonzeros of the Cholesky factor L (fill)
  int factorizations = 0;
  bool symbolic_reused = false;  // the structure was unchanged since the last Optimize
  Termination termination = Termination::kMaxIterations;
  std::string message;  // why it stopped, in words
  std::vector<IterationRecord> per_iteration;

  bool converged() const { return termination == Termination::kConverged; }
};

namespace internal {
class SparseCholesky;  // CHOLMOD, behind a pimpl (pose_graph_solver.hpp)
}

// SE(2): 3 degrees of freedom, Pose2 estimates.
struct Se2 {
  static constexpr int kDim = 2;
  static constexpr int kDof = 3;
  using Pose = Pose2;
  struct State {
    Eigen::Vector2d t = Eigen::Vector2d::Zero();
    double theta = 0.0;
    double c = 1.0, s = 0.0;  // cos θ, sin θ, kept with θ
  };
  static State ToState(const Pose& p);
  static Pose ToPose(const State& s);
};

// SE(3): 6 degrees of freedom, Eigen::Isometry3d estimates.
struct Se3 {
  static constexpr int kDim = 3;
  static constexpr int kDof = 6;
  using Pose = Eigen::Isometry3d;
  struct State {
    Eigen::Vector3d t = Eigen::Vector3d::Zero();
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  };
  static State ToState(const Pose& p);
  static Pose ToPose(const State& s);
};

// A pose graph and its optimiser, one type per dimension (PoseGraph2D, PoseGraph3D).
// Built incrementally: add vertices and edges, Optimize() from the current estimates
// (a warm start), read the poses back, add more, optimise again. The symbolic
// factorisation is kept while the structure (vertices, edges, fixed set) is unchanged.
// The gauge: vertices marked fixed are held; when none is, the first vertex added is.
// Thread-compatible: one thread at a time per object.
template <class Space>
class PoseGraph {
 public:
  using Pose = typename Space::Pose;
  using State = typename Space::State;
  static constexpr int kDof = Space::kDof;
  using Information = Eigen::Matrix<double, kDof, kDof>;

  struct Vertex {
    int id = 0;
    State state;
    bool fixed = false;
  };
  struct Edge {
    int from = 0;  // vertex ids
    int to = 0;
    Pose measurement;         // Z: the pose of `to` in the frame of `from`
    Information information;  // Ω, symmetric positive definite
    RobustKernel kernel;
  };

  PoseGraph();
  ~PoseGraph();
  PoseGraph(PoseGraph&&) noexcept;
  PoseGraph& operator=(PoseGraph&&) noexcept;
  PoseGraph(const PoseGraph& other);
  PoseGraph& operator=(const PoseGraph& other);

  // Throws std::invalid_argument on a duplicate id.
  void AddVertex(int id, const Pose& estimate, bool fixed = false);
  // Throws std::invalid_argument when a vertex is missing or from == to. Returns the
  // edge's index.
  int AddEdge(int from, int to, const Pose& measurement, const Information& information,
              const RobustKernel& kernel = {});
  // Throw std::out_of_range for an unknown id.
  void SetEstimate(int id, const Pose& estimate);
  void SetFixed(int id, bool fixed);
  void SetKernel(int edge_index, const RobustKernel& kernel);
  void SetAllKernels(const RobustKernel& kernel);
  Pose Estimate(int id) const;
  bool HasVertex(int id) const { return index_.count(id) != 0; }

  int NumVertices() const { return static_cast<int>(vertices_.size()); }
  int NumEdges() const { return static_cast<int>(edges_.size()); }
  const std::vector<Vertex>& vertices() const { return vertices_; }
  const std::vector<Edge>& edges() const { return edges_; }

  // g2o's χ² = Σ eᵀΩe at the current estimates (no kernel).
  double Chi2() const;
  // Σ ρ(eᵀΩe), the cost the optimiser minimises.
  double RobustCost() const;

  // Gauss-Newton or Levenberg-Marquardt from the current estimates; the estimates are
  // left at the best point reached. Non-convergence is reported in the Summary.
  Summary Optimize(const OptimizerOptions& options = {});

 private:
  struct Cache;
  void Invalidate();

  std::vector<Vertex> vertices_;
  std::vector<Edge> edges_;
  std::unordered_map<int, int> index_;  // vertex id → position in vertices_
  std::unique_ptr<Cache> cache_;        // the pattern and CHOLMOD's symbolic analysis
};

using PoseGraph2D = PoseGraph<Se2>;
using PoseGraph3D = PoseGraph<Se3>;

extern template class PoseGraph<Se2>;
extern template class PoseGraph<Se3>;

}  // namespace navgraph::mapping
