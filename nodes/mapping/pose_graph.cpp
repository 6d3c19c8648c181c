#include "mapping/pose_graph.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "mapping/pose_graph_math.hpp"
#include "mapping/pose_graph_solver.hpp"
#include "navgraph/base/violation.hpp"

namespace navgraph::mapping {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// ρ(s) and the IRLS weight ρ'(s) of g2o's kernels, s = eᵀΩe. The weight scales Ω in
// both H and b (g2o drops the ρ'' term too).
double Rho(const RobustKernel& k, double s, double* weight) {
  switch (k.type) {
    case RobustKernel::Type::kNone:
      *weight = 1.0;
      return s;
    case RobustKernel::Type::kHuber: {
      const double d2 = k.delta * k.delta;
      if (s <= d2) {
        *weight = 1.0;
        return s;
      }
      const double r = std::sqrt(s);
      *weight = k.delta / r;
      return 2.0 * k.delta * r - d2;
    }
    case RobustKernel::Type::kCauchy: {
      const double d2 = k.delta * k.delta;
      const double a = 1.0 + s / d2;
      *weight = 1.0 / a;
      return d2 * std::log(a);
    }
  }
  *weight = 1.0;
  return s;
}

// The solver's name of each FillOrdering (the same order).
internal::Ordering SolverOrdering(FillOrdering ordering) {
  using internal::Ordering;
  const Ordering orderings[] = {Ordering::kBlockAmd, Ordering::kAmd, Ordering::kMetis,
                                Ordering::kNesdis, Ordering::kCholmodDefault};
  return orderings[static_cast<int>(ordering)];
}

double Dot(const std::vector<double>& u, const std::vector<double>& v) {
  double sum = 0.0;
  for (size_t i = 0; i < u.size(); ++i) sum += u[i] * v[i];
  return sum;
}

// max |vᵢ|, the norm of the steps in the summary and the step tolerance.
double MaxAbs(const std::vector<double>& v) {
  double m = 0.0;
  for (double d : v) m = std::max(m, std::abs(d));
  return m;
}

}  // namespace

std::string OptimizerOptions::Validate() const {
  std::ostringstream out;
  if (max_iterations < 0) base::AddViolation(out, "max_iterations", max_iterations, ">= 0");
  if (!(relative_chi2_tolerance >= 0.0) || !std::isfinite(relative_chi2_tolerance))
    base::AddViolation(out, "relative_chi2_tolerance", relative_chi2_tolerance, ">= 0 and finite");
  if (!(step_tolerance >= 0.0) || !std::isfinite(step_tolerance))
    base::AddViolation(out, "step_tolerance", step_tolerance, ">= 0 and finite");
  if (!(absolute_chi2_tolerance >= 0.0) || !std::isfinite(absolute_chi2_tolerance))
    base::AddViolation(out, "absolute_chi2_tolerance", absolute_chi2_tolerance, ">= 0 and finite");
  if (!(initial_lambda_factor > 0.0) || !std::isfinite(initial_lambda_factor))
    base::AddViolation(out, "initial_lambda_factor", initial_lambda_factor, "> 0 and finite");
  if (!(max_lambda_factor > initial_lambda_factor) || !std::isfinite(max_lambda_factor))
    base::AddViolation(out, "max_lambda_factor", max_lambda_factor,
                       "> initial_lambda_factor and finite");
  if (max_step_halvings < 0)
    base::AddViolation(out, "max_step_halvings", max_step_halvings, ">= 0");
  if (max_step_doublings < 0)
    base::AddViolation(out, "max_step_doublings", max_step_doublings, ">= 0");
  if (anderson_memory < 0 || anderson_memory > 20)
    base::AddViolation(out, "anderson_memory", anderson_memory, ">= 0 and <= 20");
  return out.str();
}

const char* ToString(Termination t) {
  switch (t) {
    case Termination::kConverged:
      return "converged";
    case Termination::kMaxIterations:
      return "max_iterations";
    case Termination::kNoProgress:
      return "no_progress";
    case Termination::kDiverged:
      return "diverged";
    case Termination::kLinearSolverFailed:
      return "linear_solver_failed";
    case Termination::kInvalidOptions:
      return "invalid_options";
    case Termination::kNothingToOptimize:
      return "nothing_to_optimize";
  }
  return "?";
}

Se2::State Se2::ToState(const Pose& p) { return MakeSe2(p.x, p.y, p.theta); }
Se2::Pose Se2::ToPose(const State& s) { return {s.t.x(), s.t.y(), s.theta}; }

Se3::State Se3::ToState(const Pose& p) {
  State s;
  s.t = p.translation();
  s.q = Eigen::Quaterniond(p.linear());
  s.q.normalize();
  return s;
}
Se3::Pose Se3::ToPose(const State& s) {
  Pose p = Pose::Identity();
  p.linear() = s.q.toRotationMatrix();
  p.translation() = s.t;
  return p;
}

// The structure of the linear system, built once per structure: the free variables,
// H's upper-triangle pattern and where each edge's blocks land in CHOLMOD's value
// array (the scatter map), and the symbolic factorisation.
template <class Space>
struct PoseGraph<Space>::Cache {
  static constexpr int D = Space::kDof;
  using Slots = std::array<int, D>;  // value index of the first row of each block column
  using BlockRows = std::vector<std::vector<int>>;  // per block column: block rows above
  // H's upper triangle in compressed columns.
  struct Pattern {
    std::vector<int> col_ptr, rows;
  };

  Cache(const PoseGraph& graph, FillOrdering fill_ordering);

  int num_free = 0;
  std::vector<int> var;           // per vertex: free variable index, or -1 when fixed
  std::vector<Slots> diag_slots;  // per free variable: its diagonal block's columns
  std::vector<int> diag_index;    // per scalar unknown: the value index of H(k, k)
  struct EdgeSlots {
    int a = -1, b = -1;    // vertex positions
    int va = -1, vb = -1;  // their free variable indices, or -1
    Slots off{};           // the off-diagonal block, when both are free
    bool a_above = true;   // va < vb: the stored block is H_ab (else H_ba)
  };
  std::vector<EdgeSlots> edge_slots;
  std::vector<State> z_inv;  // Z⁻¹ per edge
  FillOrdering ordering = FillOrdering::kBlockAmd;
  internal::SparseCholesky cholesky;

 private:
  void NumberFreeVariables(const std::vector<Vertex>& vertices);
  BlockRows MapEdges(const PoseGraph& graph);
  Pattern BuildPattern(const BlockRows& above);
  void MapOffDiagonalBlocks(const BlockRows& above, const std::vector<int>& col_ptr);
};

template <class Space>
PoseGraph<Space>::Cache::Cache(const PoseGraph& graph, FillOrdering fill_ordering) {
  NumberFreeVariables(graph.vertices_);
  const BlockRows above = MapEdges(graph);
  const Pattern pattern = BuildPattern(above);
  MapOffDiagonalBlocks(above, pattern.col_ptr);
  ordering = fill_ordering;
  // The symbolic analysis.
  const int n = num_free * D;
  if (n > 0) cholesky.SetPattern(n, pattern.col_ptr, pattern.rows, SolverOrdering(ordering), D);
}

// The gauge: the FIX vertices are held, or else the first vertex; the rest are numbered.
template <class Space>
void PoseGraph<Space>::Cache::NumberFreeVariables(const std::vector<Vertex>& vertices) {
  bool any_fixed = false;
  for (const auto& v : vertices) any_fixed |= v.fixed;
  var.assign(vertices.size(), -1);
  for (size_t i = 0; i < vertices.size(); ++i) {
    const bool fixed = any_fixed ? vertices[i].fixed : i == 0;
    if (!fixed) var[i] = num_free++;
  }
}

// Each edge's vertices, variables and Z⁻¹; returns the off-diagonal blocks of H's upper
// triangle: per block column j, the block rows i < j joined to it by an edge, sorted.
template <class Space>
auto PoseGraph<Space>::Cache::MapEdges(const PoseGraph& graph) -> BlockRows {
  const auto& edges = graph.edges_;
  BlockRows above(num_free);
  edge_slots.resize(edges.size());
  z_inv.resize(edges.size());
  for (size_t k = 0; k < edges.size(); ++k) {
    auto& s = edge_slots[k];
    s.a = graph.index_.at(edges[k].from);
    s.b = graph.index_.at(edges[k].to);
    s.va = var[s.a];
    s.vb = var[s.b];
    z_inv[k] = Inverse(Space::ToState(edges[k].measurement));
    if (s.va >= 0 && s.vb >= 0) above[std::max(s.va, s.vb)].push_back(std::min(s.va, s.vb));
  }
  for (auto& a : above) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  return above;
}

// Scalar column c of block column j holds the D rows of each block above, then rows
// 0…c of the diagonal block. Records the diagonal blocks' slots and the index of every
// diagonal value.
template <class Space>
auto PoseGraph<Space>::Cache::BuildPattern(const BlockRows& above) -> Pattern {
  const int nb = num_free;
  const int n = nb * D;
  std::vector<int> col_ptr(n + 1, 0), rows;
  for (int j = 0; j < nb; ++j) {
    for (int c = 0; c < D; ++c) {
      col_ptr[j * D + c + 1] = col_ptr[j * D + c] + static_cast<int>(above[j].size()) * D + c + 1;
    }
  }
  rows.resize(col_ptr[n]);
  diag_slots.resize(nb);
  diag_index.resize(n);
  for (int j = 0; j < nb; ++j) {
    for (int c = 0; c < D; ++c) {
      int p = col_ptr[j * D + c];
      for (int i : above[j]) {
        for (int r = 0; r < D; ++r) rows[p++] = i * D + r;
      }
      diag_slots[j][c] = p;
      for (int r = 0; r <= c; ++r) rows[p++] = j * D + r;
      diag_index[j * D + c] = p - 1;
    }
  }
  return {std::move(col_ptr), std::move(rows)};
}

// The scatter map of the off-diagonal blocks: where each edge's block starts in every
// column of the pattern.
template <class Space>
void PoseGraph<Space>::Cache::MapOffDiagonalBlocks(const BlockRows& above,
                                                   const std::vector<int>& col_ptr) {
  for (auto& s : edge_slots) {
    if (s.va < 0 || s.vb < 0) continue;
    const int i = std::min(s.va, s.vb), j = std::max(s.va, s.vb);
    const int pos =
        static_cast<int>(std::lower_bound(above[j].begin(), above[j].end(), i) - above[j].begin());
    for (int c = 0; c < D; ++c) s.off[c] = col_ptr[j * D + c] + pos * D;
    s.a_above = s.va < s.vb;
  }
}

template <class Space>
PoseGraph<Space>::PoseGraph() = default;
template <class Space>
PoseGraph<Space>::~PoseGraph() = default;
template <class Space>
PoseGraph<Space>::PoseGraph(PoseGraph&&) noexcept = default;
template <class Space>
PoseGraph<Space>& PoseGraph<Space>::operator=(PoseGraph&&) noexcept = default;
template <class Space>
PoseGraph<Space>::PoseGraph(const PoseGraph& other)
    : vertices_(other.vertices_), edges_(other.edges_), index_(other.index_) {}
template <class Space>
PoseGraph<Space>& PoseGraph<Space>::operator=(const PoseGraph& other) {
  if (this != &other) {
    vertices_ = other.vertices_;
    edges_ = other.edges_;
    index_ = other.index_;
    cache_.reset();
  }
  return *this;
}

template <class Space>
void PoseGraph<Space>::Invalidate() {
  cache_.reset();
}

template <class Space>
void PoseGraph<Space>::AddVertex(int id, const Pose& estimate, bool fixed) {
  if (index_.count(id)) {
    throw std::invalid_argument("PoseGraph::AddVertex: vertex " + std::to_string(id) +
                                " already exists");
  }
  index_[id] = static_cast<int>(vertices_.size());
  vertices_.push_back({id, Space::ToState(estimate), fixed});
  Invalidate();
}

template <class Space>
int PoseGraph<Space>::AddEdge(int from, int to, const Pose& measurement,
                              const Information& information, const RobustKernel& kernel) {
  for (int id : {from, to}) {
    if (!index_.count(id)) {
      throw std::invalid_argument("PoseGraph::AddEdge: edge " + std::to_string(from) + "->" +
                                  std::to_string(to) + " references vertex " + std::to_string(id) +
                                  ", which does not exist");
    }
  }
  if (from == to) {
    throw std::invalid_argument("PoseGraph::AddEdge: edge " + std::to_string(from) + "->" +
                                std::to_string(to) + " connects a vertex to itself");
  }
  edges_.push_back({from, to, measurement, information, kernel});
  Invalidate();
  return static_cast<int>(edges_.size()) - 1;
}

template <class Space>
void PoseGraph<Space>::SetEstimate(int id, const Pose& estimate) {
  const auto it = index_.find(id);
  if (it == index_.end())
    throw std::out_of_range("PoseGraph::SetEstimate: no vertex " + std::to_string(id));
  vertices_[it->second].state = Space::ToState(estimate);
}

template <class Space>
void PoseGraph<Space>::SetFixed(int id, bool fixed) {
  const auto it = index_.find(id);
  if (it == index_.end())
    throw std::out_of_range("PoseGraph::SetFixed: no vertex " + std::to_string(id));
  if (vertices_[it->second].fixed != fixed) {
    vertices_[it->second].fixed = fixed;
    Invalidate();
  }
}

template <class Space>
void PoseGraph<Space>::SetKernel(int edge_index, const RobustKernel& kernel) {
  if (edge_index < 0 || edge_index >= NumEdges())
    throw std::out_of_range("PoseGraph::SetKernel: no edge " + std::to_string(edge_index));
  edges_[edge_index].kernel = kernel;
}

template <class Space>
void PoseGraph<Space>::SetAllKernels(const RobustKernel& kernel) {
  for (auto& e : edges_) e.kernel = kernel;
}

template <class Space>
typename PoseGraph<Space>::Pose PoseGraph<Space>::Estimate(int id) const {
  const auto it = index_.find(id);
  if (it == index_.end())
    throw std::out_of_range("PoseGraph::Estimate: no vertex " + std::to_string(id));
  return Space::ToPose(vertices_[it->second].state);
}

template <class Space>
double PoseGraph<Space>::Chi2() const {
  double chi2 = 0.0;
  for (const auto& e : edges_) {
    const auto& a = vertices_[index_.at(e.from)].state;
    const auto& b = vertices_[index_.at(e.to)].state;
    const auto r = EdgeError(Inverse(Space::ToState(e.measurement)), a, b);
    chi2 += r.dot(e.information * r);
  }
  return chi2;
}

template <class Space>
double PoseGraph<Space>::RobustCost() const {
  double cost = 0.0;
  for (const auto& e : edges_) {
    const auto& a = vertices_[index_.at(e.from)].state;
    const auto& b = vertices_[index_.at(e.to)].state;
    const auto r = EdgeError(Inverse(Space::ToState(e.measurement)), a, b);
    double w;
    cost += Rho(e.kernel, r.dot(e.information * r), &w);
  }
  return cost;
}

namespace {

// The linear system of the optimiser: H (in the cache's pattern), b and the step Δ,
// generic over the space (block size D).
template <class Space, class Graph, class Cache>
class Solver {
 public:
  static constexpr int D = Space::kDof;
  using State = typename Space::State;
  using Vec = Eigen::Matrix<double, D, 1>;
  using Mat = Eigen::Matrix<double, D, D>;

  Solver(const Graph& graph, Cache& cache)
      : edges_(graph.edges()), cache_(cache), n_(cache.num_free * D), b_(n_), delta_(n_) {}

  // Σ eᵀΩe and Σ ρ(eᵀΩe) at x.
  void Evaluate(const std::vector<State>& x, double* chi2, double* robust) const {
    double c = 0.0, r = 0.0;
    for (size_t k = 0; k < edges_.size(); ++k) {
      const auto& s = cache_.edge_slots[k];
      const Vec e = EdgeError(cache_.z_inv[k], x[s.a], x[s.b]);
      const double q = e.dot(edges_[k].information * e);
      double w;
      c += q;
      r += Rho(edges_[k].kernel, q, &w);
    }
    *chi2 = c;
    *robust = r;
  }

  // H (upper triangle, into CHOLMOD's values) and b = Jᵀ W e at x (Eq. 3-9: the normal
  // equations of the linearised problem); saves diag(H) for the LM damping.
  void Linearize(const std::vector<State>& x) {
    double* h = cache_.cholesky.values();
    std::memset(h, 0, sizeof(double) * cache_.cholesky.nonzeros());
    std::fill(b_.begin(), b_.end(), 0.0);
    Vec e;
    Mat ja, jb;
    for (size_t k = 0; k < edges_.size(); ++k) {
      const auto& s = cache_.edge_slots[k];
      if (s.va < 0 && s.vb < 0) continue;
      mapping::Linearize(cache_.z_inv[k], x[s.a], x[s.b], &e, &ja, &jb);
      const Mat& omega = edges_[k].information;
      double w = 1.0;
      if (edges_[k].kernel.type != RobustKernel::Type::kNone)
        Rho(edges_[k].kernel, e.dot(omega * e), &w);
      const Vec we = w * (omega * e);
      if (s.va >= 0) {
        const Mat wja = w * (omega * ja);
        const Mat haa = ja.transpose() * wja;
        AddDiagonal(s.va, haa);
        AddB(s.va, ja.transpose() * we);
        if (s.vb >= 0) {
          if (s.a_above) {
            AddOff(s.off, jb.transpose() * wja, /*transposed=*/true);  // H_ab = Jaᵀ W Jb
          } else {
            AddOff(s.off, jb.transpose() * wja, /*transposed=*/false);  // H_ba = Jbᵀ W Ja
          }
        }
      }
      if (s.vb >= 0) {
        const Mat hbb = jb.transpose() * (w * (omega * jb));
        AddDiagonal(s.vb, hbb);
        AddB(s.vb, jb.transpose() * we);
      }
    }
    diag_.resize(n_);
    max_diag_ = 0.0;
    for (int i = 0; i < n_; ++i) {
      diag_[i] = h[cache_.diag_index[i]];
      max_diag_ = std::max(max_diag_, diag_[i]);
    }
  }

  // H + λD: the damped system of Levenberg-Marquardt (λ = 0: Gauss-Newton); D = I
  // (Levenberg) or D = diag(H), floored at 1e-9·max diag(H) (Marquardt's scaling).
  void SetScaling(bool marquardt) { marquardt_ = marquardt; }
  double Scale(int i) const { return marquardt_ ? std::max(diag_[i], 1e-9 * max_diag_) : 1.0; }
  void Damp(double lambda) {
    double* h = cache_.cholesky.values();
    for (int i = 0; i < n_; ++i) h[cache_.diag_index[i]] = diag_[i] + lambda * Scale(i);
  }
  // The unit of λ: max diag(H) for λI, 1 for λ·diag(H).
  double LambdaUnit() const { return marquardt_ ? 1.0 : max_diag_; }

  // Δ = −H⁻¹b; false (with a message) when H is not positive definite.
  bool SolveStep(std::string* message, double* solve_seconds) {
    const auto t0 = Clock::now();
    if (!cache_.cholesky.Factorize(message)) {
      *solve_seconds += Since(t0);
      return false;
    }
    cache_.cholesky.Solve(b_.data(), delta_.data());
    for (double& d : delta_) d = -d;
    *solve_seconds += Since(t0);
    return true;
  }

  // x ⊕ s·Δ into out.
  void Apply(const std::vector<State>& x, double s, std::vector<State>* out) const {
    ApplyVector(x, delta_, s, out);
  }
  // x ⊕ s·v for any increment v (Anderson acceleration's).
  void ApplyVector(const std::vector<State>& x, const std::vector<double>& v, double s,
                   std::vector<State>* out) const {
    out->resize(x.size());
    double d[D];
    for (size_t i = 0; i < x.size(); ++i) {
      const int k = cache_.var[i];
      if (k < 0) {
        (*out)[i] = x[i];
        continue;
      }
      for (int j = 0; j < D; ++j) d[j] = s * v[k * D + j];
      (*out)[i] = Oplus(x[i], d);
    }
  }
  const std::vector<double>& delta() const { return delta_; }

  double StepNorm() const { return MaxAbs(delta_); }
  // The decrease of the quadratic model, L(0) − L(Δ) = −Δᵀb + λΔᵀDΔ (for F = Σ eᵀΩe
  // the model is F + 2Δᵀb + ΔᵀHΔ and (H + λD)Δ = −b).
  double PredictedDecrease(double lambda) const {
    double db = 0.0, dd = 0.0;
    for (int i = 0; i < n_; ++i) {
      db += delta_[i] * b_[i];
      dd += delta_[i] * delta_[i] * Scale(i);
    }
    return -db + lambda * dd;
  }
  double max_diag() const { return max_diag_; }

 private:
  void AddDiagonal(int v, const Mat& m) {
    double* h = cache_.cholesky.values();
    const auto& slots = cache_.diag_slots[v];
    for (int c = 0; c < D; ++c) {
      double* col = h + slots[c];
      for (int r = 0; r <= c; ++r) col[r] += m(r, c);
    }
  }
  // m is the block's transpose when `transposed` (H_ab = (Jbᵀ W Ja)ᵀ).
  void AddOff(const typename Cache::Slots& slots, const Mat& m, bool transposed) {
    double* h = cache_.cholesky.values();
    for (int c = 0; c < D; ++c) {
      double* col = h + slots[c];
      if (transposed) {
        for (int r = 0; r < D; ++r) col[r] += m(c, r);
      } else {
        for (int r = 0; r < D; ++r) col[r] += m(r, c);
      }
    }
  }
  void AddB(int v, const Vec& g) {
    for (int j = 0; j < D; ++j) b_[v * D + j] += g[j];
  }

  const std::vector<typename Graph::Edge>& edges_;
  Cache& cache_;
  int n_;
  std::vector<double> b_, delta_, diag_;
  double max_diag_ = 0.0;
  bool marquardt_ = false;
};

// Anderson acceleration (type II) of the fixed-point map x → x ⊕ f(x), f the GN increment,
// over the last `memory` iterations: with ΔF and ΔX the differences of successive values
// of f and the increments applied, the accelerated increment is f − (ΔX + ΔF)γ,
// γ = argmin |f − ΔF γ|. Increments of different iterations are added as if they lived in
// one tangent space (near convergence the frames differ by tiny rotations).
class AndersonAccelerator {
 public:
  explicit AndersonAccelerator(int memory) : memory_(memory) {}

  bool enabled() const { return memory_ > 0; }

  // Takes this iteration's f; true when there was history to extrapolate from, the
  // increment then in accelerated(). Tell it what was applied: TookAccelerated or TookScaled.
  bool Extrapolate(const std::vector<double>& f) {
    const bool extrapolated = !previous_f_.empty();
    if (extrapolated) {
      Remember(f);
      const Eigen::VectorXd gamma = Coefficients(f);
      accelerated_.assign(f.begin(), f.end());
      const int m = static_cast<int>(history_f_.size());
      for (int i = 0; i < m; ++i) {
        for (size_t k = 0; k < f.size(); ++k) {
          accelerated_[k] -= gamma[i] * (history_x_[i][k] + history_f_[i][k]);
        }
      }
    }
    previous_f_.assign(f.begin(), f.end());
    return extrapolated;
  }
  const std::vector<double>& accelerated() const { return accelerated_; }

  // The increment applied this iteration (ΔX's next column): the accelerated one, or s·f.
  void TookAccelerated() { previous_applied_ = accelerated_; }
  void TookScaled(const std::vector<double>& f, double s) {
    previous_applied_.assign(f.begin(), f.end());
    for (double& v : previous_applied_) v *= s;
  }

 private:
  // Appends the newest columns of ΔF and ΔX, dropping the oldest beyond the memory.
  void Remember(const std::vector<double>& f) {
    std::vector<double> df(f.size()), dx(previous_applied_);
    for (size_t i = 0; i < f.size(); ++i) df[i] = f[i] - previous_f_[i];
    history_f_.push_back(std::move(df));
    history_x_.push_back(std::move(dx));
    if (static_cast<int>(history_f_.size()) > memory_) {
      history_f_.pop_front();
      history_x_.pop_front();
    }
  }
  // γ from the normal equations ΔFᵀΔF γ = ΔFᵀf, slightly regularised.
  Eigen::VectorXd Coefficients(const std::vector<double>& f) const {
    const int m = static_cast<int>(history_f_.size());
    Eigen::MatrixXd a(m, m);
    Eigen::VectorXd r(m);
    for (int i = 0; i < m; ++i) {
      r[i] = Dot(history_f_[i], f);
      for (int j = 0; j <= i; ++j) a(i, j) = a(j, i) = Dot(history_f_[i], history_f_[j]);
    }
    a.diagonal().array() += 1e-10 * a.trace() + 1e-300;
    return a.ldlt().solve(r);
  }

  int memory_;
  std::deque<std::vector<double>> history_f_, history_x_;  // the columns of ΔF and ΔX
  std::vector<double> previous_f_, previous_applied_, accelerated_;
};

// One run of Optimize: the estimate and its cost, the steps of Gauss-Newton and of
// Levenberg-Marquardt, the termination and the summary's iteration records.
template <class Space, class Graph, class Cache>
class OptimizerRun {
 public:
  using State = typename Space::State;

  OptimizerRun(const Graph& graph, Cache& cache, const OptimizerOptions& options,
               Clock::time_point t0, Summary* summary)
      : options_(options),
        t0_(t0),
        summary_(*summary),
        solver_(graph, cache),
        anderson_(options.anderson_memory),
        message_("reached max_iterations = " + std::to_string(options.max_iterations)) {
    current_.x.resize(graph.vertices().size());
    for (size_t i = 0; i < current_.x.size(); ++i) current_.x[i] = graph.vertices()[i].state;
    current_.chi2 = summary->initial_chi2;
    current_.cost = summary->initial_robust_cost;
    best_cost_ = current_.cost;
  }

  const std::vector<State>& x() const { return current_.x; }
  double chi2() const { return current_.chi2; }
  double cost() const { return current_.cost; }
  Termination termination() const { return termination_; }
  const std::string& message() const { return message_; }
  bool stopped() const { return stopped_; }

  void Stop(Termination t, std::string why) {
    termination_ = t;
    message_ = std::move(why);
    stopped_ = true;
  }

  // Gauss-Newton (Sec. 5.1, Eq. 3-9): solve HΔ = −b at x and take the step, scaled or
  // replaced by Anderson's when that lowers the cost more. Every step is taken; when one
  // raises the cost the best point seen is kept for RestoreBest.
  void GaussNewtonIteration(int it) {
    summary_.iterations = it;
    solver_.Linearize(current_.x);
    solver_.Damp(0.0);
    ++summary_.factorizations;
    std::string why;
    if (!solver_.SolveStep(&why, &summary_.linear_solver_seconds)) {
      Stop(Termination::kLinearSolverFailed, why);
      return;
    }
    const double step = solver_.StepNorm();
    double scale = HalveWhileCostRises();
    scale = DoubleWhileCostFalls(scale);
    double applied_norm = step * scale;
    if (anderson_.enabled()) Accelerate(scale, &applied_norm);
    if (!std::isfinite(trial_.cost)) {
      Stop(Termination::kDiverged, "the cost became " + std::to_string(trial_.cost));
      Record(it, 0.0, step, false);
      return;
    }
    KeepBest();
    const double previous = current_.cost;
    std::swap(current_, trial_);
    Record(it, 0.0, applied_norm, true);
    if (Converged(previous, current_.cost, applied_norm, &why)) {
      Stop(Termination::kConverged, why);
    }
  }

  // Gauss-Newton's end: back to the best point seen, if a step left it.
  void RestoreBest() {
    if (best_is_current_) return;
    current_.x.swap(best_);
    solver_.Evaluate(current_.x, &current_.chi2, &current_.cost);
    message_ += "; restored the best estimate seen";
  }

  // Levenberg-Marquardt's start: H at x and λ₀ = initial_lambda_factor · LambdaUnit().
  void StartLevenbergMarquardt() {
    solver_.Linearize(current_.x);
    solver_.SetScaling(options_.lm_diagonal_scaling);
    lambda_ = options_.initial_lambda_factor * solver_.LambdaUnit();
    nu_ = 2.0;
  }

  // Levenberg-Marquardt: solve (H + λD)Δ = −b; take the step when it lowers the cost with
  // gain ratio ρ > 0 (then relinearise), else raise λ and retry on the same H.
  void LevenbergMarquardtIteration(int it) {
    summary_.iterations = it;
    solver_.Damp(lambda_);
    ++summary_.factorizations;
    std::string why;
    double step = 0.0;
    if (solver_.SolveStep(&why, &summary_.linear_solver_seconds)) {
      step = solver_.StepNorm();
      TryStep(1.0, &trial_);
      const double predicted = solver_.PredictedDecrease(lambda_);
      const double rho = (current_.cost - trial_.cost) / predicted;
      if (std::isfinite(trial_.cost) && trial_.cost < current_.cost && rho > 0.0) {
        AcceptLevenbergMarquardtStep(it, rho, step);
        return;
      }
      // A rejected step at the noise floor: the optimum, within rounding.
      if (std::isfinite(trial_.cost) && NearGaussNewton() &&
          (step <= options_.step_tolerance ||
           std::abs(trial_.cost - current_.cost) <=
               options_.relative_chi2_tolerance * current_.cost)) {
        Record(it, lambda_, step, false);
        Stop(Termination::kConverged,
             step <= options_.step_tolerance
                 ? "rejected step " + std::to_string(step) + " <= step_tolerance"
                 : "rejected step within relative_chi2_tolerance");
        return;
      }
    }
    Record(it, lambda_, step, false);
    RaiseDamping();
  }

 private:
  // An estimate and its costs.
  struct Point {
    std::vector<State> x;
    double chi2 = 0.0;
    double cost = 0.0;
  };

  // p ← x ⊕ s·Δ, evaluated.
  void TryStep(double s, Point* p) {
    solver_.Apply(current_.x, s, &p->x);
    solver_.Evaluate(p->x, &p->chi2, &p->cost);
  }

  // GN: trial ← x ⊕ s·Δ with s halved while the cost rises, at most max_step_halvings
  // times; returns s.
  double HalveWhileCostRises() {
    double scale = 1.0;
    for (int h = 0;; ++h) {
      TryStep(scale, &trial_);
      if (!(trial_.cost > current_.cost) || h >= options_.max_step_halvings) break;
      scale *= 0.5;
    }
    return scale;
  }

  // GN: after a full step that lowers the cost, s doubled while the cost falls, at most
  // max_step_doublings times; returns s. Where GN converges only linearly (large
  // residuals: the steps shrink by a constant ratio along one direction, torus3D), a longer
  // step along Δ saves iterations; trying one costs an error evaluation, a small fraction
  // of a factorisation.
  double DoubleWhileCostFalls(double scale) {
    if (!(scale == 1.0 && trial_.cost < current_.cost)) return scale;
    for (int k = 0; k < options_.max_step_doublings; ++k) {
      TryStep(2.0 * scale, &probe_);
      if (!(probe_.cost < trial_.cost)) break;
      scale *= 2.0;
      std::swap(trial_, probe_);
    }
    return scale;
  }

  // GN: where it converges linearly (torus3D), Anderson's combination of the last steps
  // extrapolates the slow modes; its point replaces the trial only when its cost is lower.
  void Accelerate(double scale, double* applied_norm) {
    const std::vector<double>& f = solver_.delta();
    if (anderson_.Extrapolate(f)) {
      const std::vector<double>& accelerated = anderson_.accelerated();
      solver_.ApplyVector(current_.x, accelerated, 1.0, &probe_.x);
      solver_.Evaluate(probe_.x, &probe_.chi2, &probe_.cost);
      if (probe_.cost < trial_.cost) {
        std::swap(trial_, probe_);
        anderson_.TookAccelerated();
        *applied_norm = MaxAbs(accelerated);
        return;
      }
    }
    anderson_.TookScaled(f, scale);
  }

  // GN: before the step to trial, remember x if it is the best point seen so far.
  void KeepBest() {
    if (trial_.cost <= best_cost_) {
      best_cost_ = trial_.cost;
      best_is_current_ = true;
    } else if (best_is_current_) {
      best_ = current_.x;
      best_is_current_ = false;
    }
  }

  // LM: moves to trial and shrinks λ; converged when the change was small and the step
  // close to Gauss-Newton's (a heavily damped step is short and gains little wherever it
  // is), else relinearises at the new x.
  void AcceptLevenbergMarquardtStep(int it, double rho, double step) {
    const double previous = current_.cost;
    std::swap(current_, trial_);
    ShrinkDamping(rho);
    Record(it, lambda_, step, true);
    std::string why;
    if ((NearGaussNewton() || current_.cost <= options_.absolute_chi2_tolerance) &&
        Converged(previous, current_.cost, step, &why)) {
      Stop(Termination::kConverged, why);
      return;
    }
    solver_.Linearize(current_.x);
  }

  // Nielsen's update after a step with gain ratio ρ > 0: λ ← λ·max(1/3, 1 − (2ρ − 1)³),
  // floored (a λ that underflows would take as long to grow back); ν ← 2.
  void ShrinkDamping(double rho) {
    lambda_ = std::max(lambda_ * std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3)),
                       1e-12 * solver_.LambdaUnit());
    nu_ = 2.0;
  }

  // Nielsen's update after a rejected step: λ ← λ·ν, ν ← 2ν; no progress past the limit.
  void RaiseDamping() {
    lambda_ *= nu_;
    nu_ *= 2.0;
    if (lambda_ > options_.max_lambda_factor * solver_.LambdaUnit()) {
      Stop(Termination::kNoProgress,
           "lambda " + std::to_string(lambda_) +
               " exceeds max_lambda_factor * max(diag H) without a step that lowers the cost");
    }
  }

  bool NearGaussNewton() const { return lambda_ <= 1e-3 * solver_.LambdaUnit(); }

  bool Converged(double previous, double current, double step, std::string* why) const {
    std::ostringstream m;
    if (current <= options_.absolute_chi2_tolerance) {
      m << "cost " << current << " <= absolute_chi2_tolerance";
    } else if (std::abs(previous - current) <= options_.relative_chi2_tolerance * previous) {
      m << "relative cost change " << std::abs(previous - current) / previous
        << " <= relative_chi2_tolerance";
    } else if (step <= options_.step_tolerance) {
      m << "step " << step << " <= step_tolerance";
    } else {
      return false;
    }
    *why = m.str();
    return true;
  }

  void Record(int it, double lambda, double step, bool accepted) {
    if (!options_.record_iterations) return;
    summary_.per_iteration.push_back(
        {it, current_.chi2, current_.cost, lambda, step, accepted, Since(t0_)});
  }

  const OptimizerOptions& options_;
  const Clock::time_point t0_;
  Summary& summary_;
  Solver<Space, Graph, Cache> solver_;
  AndersonAccelerator anderson_;
  Point current_, trial_, probe_;
  std::vector<State> best_;  // GN: the best point seen, while a step has left it
  double best_cost_ = 0.0;
  bool best_is_current_ = true;
  double lambda_ = 0.0, nu_ = 2.0;                         // LM: the damping and its growth factor
  Termination termination_ = Termination::kMaxIterations;  // until a Stop
  std::string message_;
  bool stopped_ = false;
};

}  // namespace

template <class Space>
Summary PoseGraph<Space>::Optimize(const OptimizerOptions& options) {
  const auto t0 = Clock::now();
  Summary summary;
  summary.vertices = NumVertices();
  summary.edges = NumEdges();
  summary.dimension = Space::kDim;
  summary.initial_chi2 = summary.final_chi2 = Chi2();
  summary.initial_robust_cost = summary.final_robust_cost = RobustCost();
  auto finish = [&](Termination t, std::string message) {
    summary.termination = t;
    summary.message = std::move(message);
    summary.seconds = Since(t0);
    return summary;
  };
  if (const std::string bad = options.Validate(); !bad.empty()) {
    return finish(Termination::kInvalidOptions, bad);
  }

  // The structure: free variables, pattern, scatter map, symbolic analysis (once).
  if (cache_ && cache_->ordering != options.ordering) cache_.reset();
  summary.symbolic_reused = cache_ != nullptr;
  if (!cache_) {
    const auto setup_start = Clock::now();
    cache_ = std::make_unique<Cache>(*this, options.ordering);
    summary.setup_seconds = Since(setup_start);
  }
  if (cache_->num_free == 0 || edges_.empty()) {
    return finish(Termination::kNothingToOptimize,
                  cache_->num_free == 0 ? "every vertex is fixed" : "the graph has no edges");
  }

  OptimizerRun<Space, PoseGraph, Cache> run(*this, *cache_, options, t0, &summary);
  if (run.cost() <= options.absolute_chi2_tolerance) {
    run.Stop(Termination::kConverged, "the initial cost is below absolute_chi2_tolerance");
  } else if (options.method == Method::kGaussNewton) {
    // Gauss-Newton (Sec. 5.1): every step taken, the best point seen kept.
    for (int it = 1; it <= options.max_iterations && !run.stopped(); ++it) {
      run.GaussNewtonIteration(it);
    }
    run.RestoreBest();
  } else {
    // Levenberg-Marquardt with Nielsen's damping update.
    run.StartLevenbergMarquardt();
    for (int it = 1; it <= options.max_iterations && !run.stopped(); ++it) {
      run.LevenbergMarquardtIteration(it);
    }
  }

  for (size_t i = 0; i < vertices_.size(); ++i) vertices_[i].state = run.x()[i];
  summary.final_chi2 = run.chi2();
  summary.final_robust_cost = run.cost();
  summary.factor_nonzeros = cache_->cholesky.FactorNonzeros();
  return finish(run.termination(), run.message());
}

template class PoseGraph<Se2>;
template class PoseGraph<Se3>;

}  // namespace navgraph::mapping
