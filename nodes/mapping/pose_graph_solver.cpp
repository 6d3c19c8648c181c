#include "mapping/pose_graph_solver.hpp"

#include <amd.h>
#include <cholmod.h>

#include <cstring>
#include <stdexcept>

namespace navgraph::mapping::internal {

struct SparseCholesky::Impl {
  cholmod_common common{};
  cholmod_sparse* a = nullptr;
  cholmod_factor* l = nullptr;
  cholmod_dense* b = nullptr;
  cholmod_dense* x = nullptr;
  cholmod_dense* y = nullptr;  // cholmod_solve2's workspace, kept between solves
  cholmod_dense* e = nullptr;
  int n = 0;

  Impl() {
    cholmod_start(&common);
    // Errors are returned, not printed.
    common.print = 0;
    common.error_handler = nullptr;
  }
  ~Impl() {
    Release();
    cholmod_finish(&common);
  }
  void Release() {
    if (a) cholmod_free_sparse(&a, &common);
    if (l) cholmod_free_factor(&l, &common);
    if (b) cholmod_free_dense(&b, &common);
    if (x) cholmod_free_dense(&x, &common);
    if (y) cholmod_free_dense(&y, &common);
    if (e) cholmod_free_dense(&e, &common);
  }
};

SparseCholesky::SparseCholesky() : impl_(std::make_unique<Impl>()) {}
SparseCholesky::~SparseCholesky() = default;

void SparseCholesky::SetPattern(int n, const std::vector<int>& col_ptr,
                                const std::vector<int>& row_index, Ordering ordering,
                                int block_size) {
  Impl& m = *impl_;
  m.Release();
  m.n = n;
  const size_t nnz = row_index.size();
  // stype 1: the upper triangle is stored and used.
  m.a = cholmod_allocate_sparse(n, n, nnz, /*sorted=*/1, /*packed=*/1, /*stype=*/1, CHOLMOD_REAL,
                                &m.common);
  if (!m.a) throw std::runtime_error("CHOLMOD: cannot allocate the sparse matrix");
  std::memcpy(m.a->p, col_ptr.data(), sizeof(int) * (n + 1));
  std::memcpy(m.a->i, row_index.data(), sizeof(int) * nnz);
  std::memset(m.a->x, 0, sizeof(double) * nnz);

  // One ordering, chosen by the caller: CHOLMOD's default tries AMD and, when the fill is
  // high, METIS and NESDIS too, which costs more than it saves on pose graphs.
  std::vector<int> permutation;
  if (ordering == Ordering::kBlockAmd) {
    if (block_size < 1 || n % block_size != 0) {
      throw std::runtime_error("SparseCholesky: n is not a multiple of the block size");
    }
    // The block pattern: the rows of each block column's first column, divided by the
    // block size (whole blocks are stored, so that is the block's row set).
    const int nb = n / block_size;
    std::vector<int> bp(nb + 1, 0), bi;
    for (int j = 0; j < nb; ++j) {
      int last = -1;
      for (int p = col_ptr[j * block_size]; p < col_ptr[j * block_size + 1]; ++p) {
        const int r = row_index[p] / block_size;
        if (r != last) bi.push_back(r);
        last = r;
      }
      bp[j + 1] = static_cast<int>(bi.size());
    }
    std::vector<int> block_perm(nb);
    double control[AMD_CONTROL], info[AMD_INFO];
    amd_defaults(control);
    if (amd_order(nb, bp.data(), bi.data(), block_perm.data(), control, info) < AMD_OK) {
      throw std::runtime_error("AMD: the block ordering failed");
    }
    permutation.resize(n);
    for (int k = 0; k < nb; ++k) {
      for (int c = 0; c < block_size; ++c) {
        permutation[k * block_size + c] = block_perm[k] * block_size + c;
      }
    }
  }
  switch (ordering) {
    case Ordering::kBlockAmd:
      m.common.nmethods = 1;
      m.common.method[0].ordering = CHOLMOD_GIVEN;
      break;
    case Ordering::kAmd:
      m.common.nmethods = 1;
      m.common.method[0].ordering = CHOLMOD_AMD;
      break;
    case Ordering::kMetis:
      m.common.nmethods = 1;
      m.common.method[0].ordering = CHOLMOD_METIS;
      break;
    case Ordering::kNesdis:
      m.common.nmethods = 1;
      m.common.method[0].ordering = CHOLMOD_NESDIS;
      break;
    case Ordering::kCholmodDefault:
      m.common.nmethods = 0;
      break;
  }
  m.common.postorder = 1;
  // CHOLMOD's switch (flops/nnz(L) ≥ 40 → supernodal): simplicial wins on the 2D graphs
  // (3×3 blocks, BLAS calls too small to pay), supernodal on sphere2500 (2.7× faster).
  m.common.supernodal = CHOLMOD_AUTO;
  m.l = permutation.empty() ? cholmod_analyze(m.a, &m.common)
                            : cholmod_analyze_p(m.a, permutation.data(), nullptr, 0, &m.common);
  if (!m.l) throw std::runtime_error("CHOLMOD: the symbolic analysis failed");
  m.b = cholmod_zeros(n, 1, CHOLMOD_REAL, &m.common);
  if (!m.b) throw std::runtime_error("CHOLMOD: cannot allocate the right-hand side");
}

int SparseCholesky::size() const { return impl_->n; }

int SparseCholesky::nonzeros() const {
  return impl_->a ? static_cast<int>(static_cast<const int*>(impl_->a->p)[impl_->n]) : 0;
}

double* SparseCholesky::values() { return static_cast<double*>(impl_->a->x); }

bool SparseCholesky::Factorize(std::string* message) {
  Impl& m = *impl_;
  m.common.quick_return_if_not_posdef = 1;
  const int ok = cholmod_factorize(m.a, m.l, &m.common);
  if (!ok || m.common.status == CHOLMOD_NOT_POSDEF) {
    if (message) {
      *message =
          m.common.status == CHOLMOD_NOT_POSDEF
              ? "the information matrix is not positive definite (column " +
                    std::to_string(m.l->minor) + " of " + std::to_string(m.n) + ")"
              : "CHOLMOD factorisation failed (status " + std::to_string(m.common.status) + ")";
    }
    return false;
  }
  return true;
}

void SparseCholesky::Solve(const double* b, double* x) {
  Impl& m = *impl_;
  std::memcpy(m.b->x, b, sizeof(double) * m.n);
  if (!cholmod_solve2(CHOLMOD_A, m.l, m.b, nullptr, &m.x, nullptr, &m.y, &m.e, &m.common)) {
    throw std::runtime_error("CHOLMOD: solve failed");
  }
  std::memcpy(x, m.x->x, sizeof(double) * m.n);
}

double SparseCholesky::FactorNonzeros() const { return impl_->common.lnz; }

}  // namespace navgraph::mapping::internal
