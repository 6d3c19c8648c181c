#pragma once

// The sparse Cholesky solver of the pose-graph optimiser: CHOLMOD (SuiteSparse) behind
// a pimpl so that no SuiteSparse header reaches the users of mapping/pose_graph.hpp.
// The pattern (upper triangle, compressed columns) is given once; the symbolic analysis
// (fill-reducing ordering, supernodes) is done then and reused by every numeric
// factorisation. Not API: used by pose_graph.cpp and its tests.

#include <memory>
#include <string>
#include <vector>

namespace navgraph::mapping::internal {

// kBlockAmd: AMD on the graph of block_size × block_size blocks, expanded to scalars
// (the columns of a block stay together: larger supernodes, a cheaper analysis).
enum class Ordering { kBlockAmd, kAmd, kMetis, kNesdis, kCholmodDefault };

// Thread-compatible.
class SparseCholesky {
 public:
  SparseCholesky();
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  // The n×n symmetric matrix's upper triangle in compressed-column form (rows sorted
  // within each column, the diagonal present in every column). Runs the symbolic
  // analysis. Throws std::runtime_error when CHOLMOD fails.
  void SetPattern(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_index,
                  Ordering ordering = Ordering::kAmd, int block_size = 1);

  int size() const;
  int nonzeros() const;
  // The values, in the order of the pattern; fill them before Factorize().
  double* values();

  // Numeric factorisation of the current values. false when the matrix is not
  // positive definite (the message says at which column).
  bool Factorize(std::string* message);
  // x = A⁻¹·b with the last factorisation; x and b have size().
  void Solve(const double* b, double* x);

  // Fill of the factor (nonzeros of L), for diagnostics.
  double FactorNonzeros() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace navgraph::mapping::internal
