#pragma once

// g2o pose-graph files (the format of the standard SLAM benchmarks and of g2o itself):
//   VERTEX_SE2 id x y θ
//   EDGE_SE2 i j dx dy dθ I11 I12 I13 I22 I23 I33
//   VERTEX_SE3:QUAT id x y z qx qy qz qw
//   EDGE_SE3:QUAT i j x y z qx qy qz qw I11 I12 … I66   (21 upper-triangular entries)
//   FIX id
// Blank lines and lines starting with '#' are skipped. Every malformed input is a
// std::runtime_error "<file>:<line>: <what>, naming the token".

#include <iosfwd>
#include <string>
#include <vector>

#include "mapping/pose_graph.hpp"

namespace navgraph::mapping {

// How a file without vertex lines (or with vertices missing) gets its initial guess.
enum class InitialGuess {
  kBreadthFirst,  // a breadth-first spanning tree from the first vertex, edges composed
  kOdometry,      // i → i+1 edges first (dead reckoning), then breadth-first for the rest
};

struct G2oReadOptions {
  InitialGuess initial_guess = InitialGuess::kBreadthFirst;
};

struct G2oFile {
  int dimension = 0;    // 2 or 3
  PoseGraph2D graph2d;  // when dimension == 2
  PoseGraph3D graph3d;  // when dimension == 3
  int vertex_lines = 0;
  int edge_lines = 0;
  int chained_vertices = 0;  // vertices whose estimate was chained from edges
  std::vector<int> fixed;    // ids named by FIX lines
};

// Reads and validates a g2o file: unknown tags, wrong field counts, non-numbers, NaN/inf,
// a zero quaternion, non-positive-definite information, duplicate vertex ids, edges
// naming undeclared vertices, mixed 2D/3D, FIX of an unknown vertex, a disconnected
// graph: each is an error naming file:line and the token. Throws std::runtime_error.
G2oFile ReadG2o(const std::string& path, const G2oReadOptions& options = {});
// The same from a stream; `name` is used in the messages.
G2oFile ParseG2o(std::istream& in, const std::string& name, const G2oReadOptions& options = {});

// Writes vertices (in insertion order), FIX lines for fixed vertices, then the edges, at
// full precision (%.17g), so that reading back gives the same graph. Throws
// std::runtime_error when the file cannot be written.
void WriteG2o(const std::string& path, const PoseGraph2D& graph);
void WriteG2o(const std::string& path, const PoseGraph3D& graph);
void WriteG2o(std::ostream& out, const PoseGraph2D& graph);
void WriteG2o(std::ostream& out, const PoseGraph3D& graph);

}  // namespace navgraph::mapping
