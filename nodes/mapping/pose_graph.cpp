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
};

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

// The optimiser's working state, generic over the space (block size D).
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

  double StepNorm() const {
    double m = 0.0;
    for (double d : delta_) m = std::max(m, std::abs(d));
    return m;
  }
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
    auto cache = std::make_unique<Cache>();
    constexpr int D = kDof;
    bool any_fixed = false;
    for (const auto& v : vertices_) any_fixed |= v.fixed;
    cache->var.assign(vertices_.size(), -1);
    for (size_t i = 0; i < vertices_.size(); ++i) {
      // The gauge: FIX vertices, or else the first vertex.
      const bool fixed = any_fixed ? vertices_[i].fixed : i == 0;
      if (!fixed) cache->var[i] = cache->num_free++;
    }
    const int nb = cache->num_free;
    std::vector<std::vector<int>> above(nb);  // per block column: the block rows above
    cache->edge_slots.resize(edges_.size());
    cache->z_inv.resize(edges_.size());
    for (size_t k = 0; k < edges_.size(); ++k) {
      auto& s = cache->edge_slots[k];
      s.a = index_.at(edges_[k].from);
      s.b = index_.at(edges_[k].to);
      s.va = cache->var[s.a];
      s.vb = cache->var[s.b];
      cache->z_inv[k] = Inverse(Space::ToState(edges_[k].measurement));
      if (s.va >= 0 && s.vb >= 0) above[std::max(s.va, s.vb)].push_back(std::min(s.va, s.vb));
    }
    for (auto& a : above) {
      std::sort(a.begin(), a.end());
      a.erase(std::unique(a.begin(), a.end()), a.end());
    }
    const int n = nb * D;
    std::vector<int> col_ptr(n + 1, 0), rows;
    for (int j = 0; j < nb; ++j) {
      for (int c = 0; c < D; ++c) {
        col_ptr[j * D + c + 1] = col_ptr[j * D + c] + static_cast<int>(above[j].size()) * D + c + 1;
      }
    }
    rows.resize(col_ptr[n]);
    cache->diag_slots.resize(nb);
    cache->diag_index.resize(n);
    for (int j = 0; j < nb; ++j) {
      for (int c = 0; c < D; ++c) {
        int p = col_ptr[j * D + c];
        for (int i : above[j]) {
          for (int r = 0; r < D; ++r) rows[p++] = i * D + r;
        }
        cache->diag_slots[j][c] = p;
        for (int r = 0; r <= c; ++r) rows[p++] = j * D + r;
        cache->diag_index[j * D + c] = p - 1;
      }
    }
    for (auto& s : cache->edge_slots) {
      if (s.va < 0 || s.vb < 0) continue;
      const int i = std::min(s.va, s.vb), j = std::max(s.va, s.vb);
      const int pos = static_cast<int>(std::lower_bound(above[j].begin(), above[j].end(), i) -
                                       above[j].begin());
      for (int c = 0; c < D; ++c) s.off[c] = col_ptr[j * D + c] + pos * D;
      s.a_above = s.va < s.vb;
    }
    cache->ordering = options.ordering;
    if (n > 0) {
      using internal::Ordering;
      const Ordering ordering[] = {Ordering::kBlockAmd, Ordering::kAmd, Ordering::kMetis,
                                   Ordering::kNesdis, Ordering::kCholmodDefault};
      cache->cholesky.SetPattern(n, col_ptr, rows, ordering[static_cast<int>(options.ordering)], D);
    }
    cache_ = std::move(cache);
    summary.setup_seconds = Since(setup_start);
  }
  if (cache_->num_free == 0 || edges_.empty()) {
    return finish(Termination::kNothingToOptimize,
                  cache_->num_free == 0 ? "every vertex is fixed" : "the graph has no edges");
  }

  Solver<Space, PoseGraph, Cache> solver(*this, *cache_);
  std::vector<State> x(vertices_.size()), trial, probe, best;
  for (size_t i = 0; i < vertices_.size(); ++i) x[i] = vertices_[i].state;
  double chi2 = summary.initial_chi2, cost = summary.initial_robust_cost;
  Termination termination = Termination::kMaxIterations;
  std::string message = "reached max_iterations = " + std::to_string(options.max_iterations);
  auto record = [&](int it, double lambda, double step, bool accepted) {
    if (!options.record_iterations) return;
    summary.per_iteration.push_back({it, chi2, cost, lambda, step, accepted, Since(t0)});
  };
  auto converged = [&](double previous, double current, double step, std::string* why) {
    std::ostringstream m;
    if (current <= options.absolute_chi2_tolerance) {
      m << "cost " << current << " <= absolute_chi2_tolerance";
    } else if (std::abs(previous - current) <= options.relative_chi2_tolerance * previous) {
      m << "relative cost change " << std::abs(previous - current) / previous
        << " <= relative_chi2_tolerance";
    } else if (step <= options.step_tolerance) {
      m << "step " << step << " <= step_tolerance";
    } else {
      return false;
    }
    *why = m.str();
    return true;
  };

  if (cost <= options.absolute_chi2_tolerance) {
    termination = Termination::kConverged;
    message = "the initial cost is below absolute_chi2_tolerance";
  } else if (options.method == Method::kGaussNewton) {
    // Gauss-Newton (Sec. 5.1): every step is taken; when one raises the cost the best
    // point seen is kept and restored at the end.
    double best_cost = cost;
    bool best_is_current = true;
    std::deque<std::vector<double>> history_f, history_x;  // Anderson: ΔF and ΔX columns
    std::vector<double> previous_f, previous_applied, accelerated;
    for (int it = 1; it <= options.max_iterations; ++it) {
      summary.iterations = it;
      solver.Linearize(x);
      solver.Damp(0.0);
      ++summary.factorizations;
      std::string why;
      if (!solver.SolveStep(&why, &summary.linear_solver_seconds)) {
        termination = Termination::kLinearSolverFailed;
        message = why;
        break;
      }
      const double step = solver.StepNorm();
      double scale = 1.0, trial_chi2 = 0.0, trial_cost = 0.0;
      for (int h = 0;; ++h) {
        solver.Apply(x, scale, &trial);
        solver.Evaluate(trial, &trial_chi2, &trial_cost);
        if (!(trial_cost > cost) || h >= options.max_step_halvings) break;
        scale *= 0.5;
      }
      // Where GN converges only linearly (large residuals: the steps shrink by a constant
      // ratio along one direction, torus3D), a longer step along Δ saves iterations;
      // trying one costs an error evaluation, a small fraction of a factorisation.
      if (scale == 1.0 && trial_cost < cost) {
        for (int k = 0; k < options.max_step_doublings; ++k) {
          double probe_chi2, probe_cost;
          solver.Apply(x, 2.0 * scale, &probe);
          solver.Evaluate(probe, &probe_chi2, &probe_cost);
          if (!(probe_cost < trial_cost)) break;
          scale *= 2.0;
          trial.swap(probe);
          trial_chi2 = probe_chi2;
          trial_cost = probe_cost;
        }
      }
      double applied_norm = step * scale;
      if (options.anderson_memory > 0) {
        // Anderson acceleration (type II) of the fixed-point map x → x ⊕ Δ(x): where GN
        // converges linearly (torus3D), a combination of the last steps extrapolates the
        // slow modes. Increments of different iterations are added as if they lived in
        // one tangent space (near convergence the frames differ by tiny rotations); the
        // accelerated point is taken only when its cost is lower than the GN step's.
        const std::vector<double>& f = solver.delta();
        if (!previous_f.empty()) {
          std::vector<double> df(f.size()), dx(previous_applied);
          for (size_t i = 0; i < f.size(); ++i) df[i] = f[i] - previous_f[i];
          history_f.push_back(std::move(df));
          history_x.push_back(std::move(dx));
          if (static_cast<int>(history_f.size()) > options.anderson_memory) {
            history_f.pop_front();
            history_x.pop_front();
          }
          const int m = static_cast<int>(history_f.size());
          Eigen::MatrixXd a(m, m);
          Eigen::VectorXd r(m);
          auto dot = [](const std::vector<double>& u, const std::vector<double>& v) {
            double sum = 0.0;
            for (size_t i = 0; i < u.size(); ++i) sum += u[i] * v[i];
            return sum;
          };
          for (int i = 0; i < m; ++i) {
            r[i] = dot(history_f[i], f);
            for (int j = 0; j <= i; ++j) a(i, j) = a(j, i) = dot(history_f[i], history_f[j]);
          }
          a.diagonal().array() += 1e-10 * a.trace() + 1e-300;
          const Eigen::VectorXd gamma = a.ldlt().solve(r);
          accelerated.assign(f.begin(), f.end());
          for (int i = 0; i < m; ++i) {
            for (size_t k = 0; k < f.size(); ++k) {
              accelerated[k] -= gamma[i] * (history_x[i][k] + history_f[i][k]);
            }
          }
          double probe_chi2, probe_cost;
          solver.ApplyVector(x, accelerated, 1.0, &probe);
          solver.Evaluate(probe, &probe_chi2, &probe_cost);
          if (probe_cost < trial_cost) {
            trial.swap(probe);
            trial_chi2 = probe_chi2;
            trial_cost = probe_cost;
            previous_applied = accelerated;
            applied_norm = 0.0;
            for (double v : accelerated) applied_norm = std::max(applied_norm, std::abs(v));
          } else {
            previous_applied.assign(f.begin(), f.end());
            for (double& v : previous_applied) v *= scale;
          }
        } else {
          previous_applied.assign(f.begin(), f.end());
          for (double& v : previous_applied) v *= scale;
        }
        previous_f.assign(f.begin(), f.end());
      }
      if (!std::isfinite(trial_cost)) {
        termination = Termination::kDiverged;
        message = "the cost became " + std::to_string(trial_cost);
        record(it, 0.0, step, false);
        break;
      }
      if (trial_cost <= best_cost) {
        best_cost = trial_cost;
        best_is_current = true;
      } else if (best_is_current) {
        best = x;
        best_is_current = false;
      }
      const double previous = cost;
      x.swap(trial);
      chi2 = trial_chi2;
      cost = trial_cost;
      record(it, 0.0, applied_norm, true);
      if (converged(previous, cost, applied_norm, &why)) {
        termination = Termination::kConverged;
        message = why;
        break;
      }
    }
    if (!best_is_current) {
      x.swap(best);
      solver.Evaluate(x, &chi2, &cost);
      message += "; restored the best estimate seen";
    }
  } else {
    // Levenberg-Marquardt with Nielsen's damping update: λ shrinks by
    // max(1/3, 1 − (2ρ − 1)³) after a step with gain ratio ρ > 0, and grows by ν
    // (doubling) after each rejected one.
    solver.Linearize(x);
    solver.SetScaling(options.lm_diagonal_scaling);
    double lambda = options.initial_lambda_factor * solver.LambdaUnit();
    double nu = 2.0;
    for (int it = 1; it <= options.max_iterations; ++it) {
      summary.iterations = it;
      solver.Damp(lambda);
      ++summary.factorizations;
      std::string why;
      bool accepted = false;
      double step = 0.0;
      if (solver.SolveStep(&why, &summary.linear_solver_seconds)) {
        step = solver.StepNorm();
        double trial_chi2, trial_cost;
        solver.Apply(x, 1.0, &trial);
        solver.Evaluate(trial, &trial_chi2, &trial_cost);
        const double predicted = solver.PredictedDecrease(lambda);
        const double rho = (cost - trial_cost) / predicted;
        if (std::isfinite(trial_cost) && trial_cost < cost && rho > 0.0) {
          accepted = true;
          const double previous = cost;
          x.swap(trial);
          chi2 = trial_chi2;
          cost = trial_cost;
          // Floored: a λ that underflows would take as long to grow back.
          lambda = std::max(lambda * std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3)),
                            1e-12 * solver.LambdaUnit());
          nu = 2.0;
          record(it, lambda, step, true);
          // A heavily damped step is short and gains little wherever it is: small changes
          // mean convergence only when the step is close to Gauss-Newton's.
          const bool near_gauss_newton = lambda <= 1e-3 * solver.LambdaUnit();
          if ((near_gauss_newton || cost <= options.absolute_chi2_tolerance) &&
              converged(previous, cost, step, &why)) {
            termination = Termination::kConverged;
            message = why;
            break;
          }
          solver.Linearize(x);
          continue;
        }
        // A rejected step at the noise floor: the optimum, within rounding.
        if (std::isfinite(trial_cost) && lambda <= 1e-3 * solver.LambdaUnit() &&
            (step <= options.step_tolerance ||
             std::abs(trial_cost - cost) <= options.relative_chi2_tolerance * cost)) {
          record(it, lambda, step, false);
          termination = Termination::kConverged;
          message = step <= options.step_tolerance
                        ? "rejected step " + std::to_string(step) + " <= step_tolerance"
                        : "rejected step within relative_chi2_tolerance";
          break;
        }
      }
      record(it, lambda, step, accepted);
      lambda *= nu;
      nu *= 2.0;
      if (lambda > options.max_lambda_factor * solver.LambdaUnit()) {
        termination = Termination::kNoProgress;
        message = "lambda " + std::to_string(lambda) +
                  " exceeds max_lambda_factor * max(diag H) without a step that lowers the cost";
        break;
      }
    }
  }

  for (size_t i = 0; i < vertices_.size(); ++i) vertices_[i].state = x[i];
  summary.final_chi2 = chi2;
  summary.final_robust_cost = cost;
  summary.factor_nonzeros = cache_->cholesky.FactorNonzeros();
  return finish(termination, message);
}

template class PoseGraph<Se2>;
template class PoseGraph<Se3>;

}  // namespace navgraph::mapping
