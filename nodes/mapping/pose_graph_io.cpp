#include "mapping/pose_graph_io.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

#include "mapping/pose_graph_math.hpp"

namespace navgraph::mapping {
namespace {

struct Line {
  std::string_view tag;
  std::vector<std::string_view> fields;  // after the tag
  int number = 0;
};

struct RawVertex2 {
  int id;
  Pose2 pose;
  int line;
};
struct RawVertex3 {
  int id;
  Eigen::Isometry3d pose;
  int line;
};
struct RawEdge2 {
  int from, to;
  Pose2 z;
  Eigen::Matrix3d info;
  int line;
};
struct RawEdge3 {
  int from, to;
  Eigen::Isometry3d z;
  Eigen::Matrix<double, 6, 6> info;
  int line;
};

class Parser {
 public:
  Parser(const std::string& name, const G2oReadOptions& options) : name_(name), options_(options) {}

  [[noreturn]] void Fail(int line, const std::string& what) const {
    throw std::runtime_error(name_ + ":" + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error(name_ + ": " + what);
  }

  void ParseLine(const Line& l) {
    if (l.tag == "VERTEX_SE2") {
      SetDimension(2, l);
      Expect(l, 4, "id x y theta");
      v2_.push_back(
          {Int(l, 0, "id"), {Num(l, 1, "x"), Num(l, 2, "y"), Num(l, 3, "theta")}, l.number});
    } else if (l.tag == "EDGE_SE2") {
      SetDimension(2, l);
      Expect(l, 11, "i j dx dy dtheta I11 I12 I13 I22 I23 I33");
      RawEdge2 e{Int(l, 0, "i"),
                 Int(l, 1, "j"),
                 {Num(l, 2, "dx"), Num(l, 3, "dy"), Num(l, 4, "dtheta")},
                 {},
                 l.number};
      UpperTriangle<3>(l, 5, &e.info);
      e2_.push_back(e);
    } else if (l.tag == "VERTEX_SE3:QUAT") {
      SetDimension(3, l);
      Expect(l, 8, "id x y z qx qy qz qw");
      v3_.push_back({Int(l, 0, "id"), Pose3(l, 1), l.number});
    } else if (l.tag == "EDGE_SE3:QUAT") {
      SetDimension(3, l);
      Expect(l, 30, "i j x y z qx qy qz qw and 21 information entries");
      RawEdge3 e{Int(l, 0, "i"), Int(l, 1, "j"), Pose3(l, 2), {}, l.number};
      UpperTriangle<6>(l, 9, &e.info);
      e3_.push_back(e);
    } else if (l.tag == "FIX") {
      if (l.fields.empty()) Fail(l.number, "FIX: expected at least one vertex id");
      for (size_t k = 0; k < l.fields.size(); ++k) {
        fix_.push_back({Int(l, k, "id"), l.number});
      }
    } else {
      Fail(l.number,
           "unknown tag '" + std::string(l.tag) +
               "' (expected VERTEX_SE2, EDGE_SE2, VERTEX_SE3:QUAT, EDGE_SE3:QUAT or FIX)");
    }
  }

  G2oFile Finish() {
    G2oFile file;
    if (dimension_ == 0) Fail("no vertices or edges");
    file.dimension = dimension_;
    if (dimension_ == 2) {
      Build<Se2>(v2_, e2_, &file.graph2d, &file);
    } else {
      Build<Se3>(v3_, e3_, &file.graph3d, &file);
    }
    return file;
  }

 private:
  void SetDimension(int d, const Line& l) {
    if (dimension_ == 0) {
      dimension_ = d;
      dimension_line_ = l.number;
      return;
    }
    if (dimension_ != d) {
      Fail(l.number, std::string(l.tag) + " is " + std::to_string(d) + "D, but line " +
                         std::to_string(dimension_line_) + " made this a " +
                         std::to_string(dimension_) + "D graph: mixed 2D and 3D elements");
    }
  }

  void Expect(const Line& l, size_t n, const char* fields) const {
    if (l.fields.size() != n) {
      Fail(l.number, std::string(l.tag) + ": expected " + std::to_string(n) + " fields (" + fields +
                         "), got " + std::to_string(l.fields.size()));
    }
  }

  int Int(const Line& l, size_t k, const char* what) const {
    const std::string_view t = l.fields[k];
    int v = 0;
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size()) {
      Fail(l.number, std::string(l.tag) + ": " + what + " '" + std::string(t) +
                         "' is not an integer vertex id");
    }
    return v;
  }

  double Num(const Line& l, size_t k, const char* what) const {
    const std::string_view t = l.fields[k];
    double v = 0.0;
    const char* begin = t.data();
    if (!t.empty() && t.front() == '+') ++begin;
    const auto [p, ec] = std::from_chars(begin, t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size()) {
      Fail(l.number,
           std::string(l.tag) + ": " + what + " '" + std::string(t) + "' is not a number");
    }
    if (!std::isfinite(v)) {
      Fail(l.number, std::string(l.tag) + ": " + what + " '" + std::string(t) + "' is not finite");
    }
    return v;
  }

  Eigen::Isometry3d Pose3(const Line& l, size_t k) const {
    const Eigen::Vector3d t(Num(l, k, "x"), Num(l, k + 1, "y"), Num(l, k + 2, "z"));
    Eigen::Quaterniond q(Num(l, k + 6, "qw"), Num(l, k + 3, "qx"), Num(l, k + 4, "qy"),
                         Num(l, k + 5, "qz"));
    const double n = q.norm();
    if (!(n > 1e-9)) {
      Fail(l.number, std::string(l.tag) + ": the quaternion (" + std::string(l.fields[k + 3]) +
                         " " + std::string(l.fields[k + 4]) + " " + std::string(l.fields[k + 5]) +
                         " " + std::string(l.fields[k + 6]) + ") has zero norm");
    }
    q.coeffs() /= n;
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.linear() = q.toRotationMatrix();
    p.translation() = t;
    return p;
  }

  template <int N>
  void UpperTriangle(const Line& l, size_t k, Eigen::Matrix<double, N, N>* m) const {
    for (int r = 0; r < N; ++r) {
      for (int c = r; c < N; ++c) {
        const std::string what = "I" + std::to_string(r + 1) + std::to_string(c + 1);
        (*m)(r, c) = (*m)(c, r) = Num(l, k++, what.c_str());
      }
    }
    // Cholesky as the test of positive definiteness: Ω must be a valid weight.
    Eigen::LLT<Eigen::Matrix<double, N, N>> llt(*m);
    if (llt.info() != Eigen::Success) {
      std::ostringstream s;
      s << std::string(l.tag) << " " << l.fields[0] << " " << l.fields[1]
        << ": the information matrix is not positive definite (its Cholesky factorisation "
           "fails); entries:";
      for (size_t j = k - N * (N + 1) / 2; j < k; ++j) s << " " << l.fields[j];
      Fail(l.number, s.str());
    }
  }

  template <class Space, class RawVertex, class RawEdge>
  void Build(const std::vector<RawVertex>& raw_vertices, const std::vector<RawEdge>& raw_edges,
             PoseGraph<Space>* graph, G2oFile* file) {
    using State = typename Space::State;
    const char* vertex_tag = Space::kDim == 2 ? "VERTEX_SE2" : "VERTEX_SE3:QUAT";
    file->vertex_lines = static_cast<int>(raw_vertices.size());
    file->edge_lines = static_cast<int>(raw_edges.size());
    // Vertices: declared ones, or (a file of edges only) every id the edges name, in the
    // order of first appearance.
    std::unordered_map<int, int> index;  // id → position
    std::vector<int> ids, lines;
    std::vector<State> states;
    std::vector<bool> known;
    for (const auto& v : raw_vertices) {
      const auto [it, inserted] = index.emplace(v.id, static_cast<int>(ids.size()));
      if (!inserted) {
        Fail(v.line, std::string(vertex_tag) + " " + std::to_string(v.id) +
                         ": duplicate vertex id (first declared on line " +
                         std::to_string(lines[it->second]) + ")");
      }
      ids.push_back(v.id);
      lines.push_back(v.line);
      states.push_back(Space::ToState(v.pose));
      known.push_back(true);
    }
    const bool declared = !raw_vertices.empty();
    for (const auto& e : raw_edges) {
      if (e.from == e.to) {
        Fail(e.line, "edge " + std::to_string(e.from) + " -> " + std::to_string(e.to) +
                         " connects a vertex to itself");
      }
      for (int id : {e.from, e.to}) {
        if (index.count(id)) continue;
        if (declared) {
          Fail(e.line, "edge " + std::to_string(e.from) + " -> " + std::to_string(e.to) +
                           ": vertex " + std::to_string(id) + " is not declared by any " +
                           vertex_tag + " line");
        }
        index.emplace(id, static_cast<int>(ids.size()));
        ids.push_back(id);
        lines.push_back(e.line);
        states.emplace_back();
        known.push_back(false);
      }
    }
    for (const auto& [id, line] : fix_) {
      if (!index.count(id)) {
        Fail(line, "FIX " + std::to_string(id) + ": no such vertex");
      }
      file->fixed.push_back(id);
    }

    // Connectivity: one component, or the optimum is not unique (and the chaining
    // cannot reach every vertex).
    const int n = static_cast<int>(ids.size());
    std::vector<int> parent(n);
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int a) {
      while (parent[a] != a) a = parent[a] = parent[parent[a]];
      return a;
    };
    std::vector<std::vector<std::pair<int, int>>> adjacency(n);  // (edge, other end)
    std::vector<State> z(raw_edges.size());
    for (size_t k = 0; k < raw_edges.size(); ++k) {
      const int a = index[raw_edges[k].from], b = index[raw_edges[k].to];
      parent[find(a)] = find(b);
      adjacency[a].push_back({static_cast<int>(k), b});
      adjacency[b].push_back({static_cast<int>(k), a});
      z[k] = Space::ToState(raw_edges[k].z);
    }
    int root = 0;
    if (!file->fixed.empty()) root = index[file->fixed.front()];
    int components = 0;
    for (int i = 0; i < n; ++i) components += find(i) == i;
    if (components > 1) {
      for (int i = 0; i < n; ++i) {
        if (find(i) != find(root)) {
          Fail(lines[i], "the graph is not connected: " + std::to_string(components) +
                             " components; vertex " + std::to_string(ids[i]) +
                             " cannot be reached from vertex " + std::to_string(ids[root]));
        }
      }
    }

    // The initial guess of vertices without an estimate: compose the edges along a
    // spanning tree from the root (odometry i → i+1 first when asked).
    if (!known[root]) {
      states[root] = State{};
      known[root] = true;
      ++file->chained_vertices;
    }
    auto chain = [&](int k, int from) {  // the other end of edge k from a known vertex
      const auto& e = raw_edges[k];
      const int a = index[e.from], b = index[e.to];
      if (from == a) {
        states[b] = Compose(states[a], z[k]);
        known[b] = true;
        return b;
      }
      states[a] = Compose(states[b], Inverse(z[k]));
      known[a] = true;
      return a;
    };
    if (options_.initial_guess == InitialGuess::kOdometry) {
      std::vector<int> odometry;
      for (size_t k = 0; k < raw_edges.size(); ++k) {
        if (raw_edges[k].to == raw_edges[k].from + 1) odometry.push_back(static_cast<int>(k));
      }
      std::sort(odometry.begin(), odometry.end(),
                [&](int p, int q) { return raw_edges[p].from < raw_edges[q].from; });
      for (int k : odometry) {
        const int a = index[raw_edges[k].from], b = index[raw_edges[k].to];
        if (known[a] && !known[b]) {
          chain(k, a);
          ++file->chained_vertices;
        }
      }
    }
    std::deque<int> queue;
    for (int i = 0; i < n; ++i) {
      if (known[i]) queue.push_back(i);
    }
    if (options_.initial_guess == InitialGuess::kBreadthFirst) queue = {root};
    while (!queue.empty()) {
      const int v = queue.front();
      queue.pop_front();
      for (const auto& [k, other] : adjacency[v]) {
        if (known[other]) continue;
        queue.push_back(chain(k, v));
        ++file->chained_vertices;
      }
    }

    for (int i = 0; i < n; ++i) graph->AddVertex(ids[i], Space::ToPose(states[i]));
    for (int id : file->fixed) graph->SetFixed(id, true);
    for (const auto& e : raw_edges) graph->AddEdge(e.from, e.to, e.z, e.info);
  }

  std::string name_;
  G2oReadOptions options_;
  int dimension_ = 0;
  int dimension_line_ = 0;
  std::vector<RawVertex2> v2_;
  std::vector<RawVertex3> v3_;
  std::vector<RawEdge2> e2_;
  std::vector<RawEdge3> e3_;
  std::vector<std::pair<int, int>> fix_;  // id, line
};

void Split(std::string_view s, Line* l) {
  l->fields.clear();
  l->tag = {};
  size_t i = 0;
  bool first = true;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    if (i >= s.size()) break;
    const size_t j = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (first) {
      l->tag = s.substr(j, i - j);
      first = false;
    } else {
      l->fields.push_back(s.substr(j, i - j));
    }
  }
}

void Put(std::ostream& out, double v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.17g", v);
  out << ' ';
  out.write(buf, n);
}

template <int N>
void PutInformation(std::ostream& out, const Eigen::Matrix<double, N, N>& m) {
  for (int r = 0; r < N; ++r) {
    for (int c = r; c < N; ++c) Put(out, m(r, c));
  }
}

void PutQuaternionPose(std::ostream& out, const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  for (int k = 0; k < 3; ++k) Put(out, t[k]);
  Put(out, q.x());
  Put(out, q.y());
  Put(out, q.z());
  Put(out, q.w());
}

template <class Graph>
void PutFixed(std::ostream& out, const Graph& graph) {
  for (const auto& v : graph.vertices()) {
    if (v.fixed) out << "FIX " << v.id << '\n';
  }
}

void CheckWritten(const std::ofstream& out, const std::string& path) {
  if (!out) throw std::runtime_error(path + ": cannot write the g2o file");
}

}  // namespace

G2oFile ParseG2o(std::istream& in, const std::string& name, const G2oReadOptions& options) {
  Parser parser(name, options);
  std::string text;
  Line line;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    Split(text, &line);
    if (line.tag.empty() || line.tag.front() == '#') continue;
    line.number = number;
    parser.ParseLine(line);
  }
  return parser.Finish();
}

G2oFile ReadG2o(const std::string& path, const G2oReadOptions& options) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open the g2o file");
  return ParseG2o(in, path, options);
}

void WriteG2o(std::ostream& out, const PoseGraph2D& graph) {
  for (const auto& v : graph.vertices()) {
    out << "VERTEX_SE2 " << v.id;
    Put(out, v.state.t.x());
    Put(out, v.state.t.y());
    Put(out, v.state.theta);
    out << '\n';
  }
  PutFixed(out, graph);
  for (const auto& e : graph.edges()) {
    out << "EDGE_SE2 " << e.from << ' ' << e.to;
    Put(out, e.measurement.x);
    Put(out, e.measurement.y);
    Put(out, e.measurement.theta);
    PutInformation<3>(out, e.information);
    out << '\n';
  }
}

void WriteG2o(std::ostream& out, const PoseGraph3D& graph) {
  for (const auto& v : graph.vertices()) {
    out << "VERTEX_SE3:QUAT " << v.id;
    PutQuaternionPose(out, v.state.t, v.state.q);
    out << '\n';
  }
  PutFixed(out, graph);
  for (const auto& e : graph.edges()) {
    out << "EDGE_SE3:QUAT " << e.from << ' ' << e.to;
    const Se3::State z = Se3::ToState(e.measurement);
    PutQuaternionPose(out, z.t, z.q);
    PutInformation<6>(out, e.information);
    out << '\n';
  }
}

void WriteG2o(const std::string& path, const PoseGraph2D& graph) {
  std::ofstream out(path);
  CheckWritten(out, path);
  WriteG2o(out, graph);
  out.close();
  CheckWritten(out, path);
}

void WriteG2o(const std::string& path, const PoseGraph3D& graph) {
  std::ofstream out(path);
  CheckWritten(out, path);
  WriteG2o(out, graph);
  out.close();
  CheckWritten(out, path);
}

}  // namespace navgraph::mapping
