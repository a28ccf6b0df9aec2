#pragma once
// RAII over the parts of CHOLMOD's C API the pose graph uses (int indices, real, supernodal LL^T).
// Private to the module: only the graph links SuiteSparse.
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <cholmod.h>

namespace suma::graph {

/// Owns a cholmod_common (cholmod_start / cholmod_finish), set up for supernodal factorisation.
class CholmodCommon {
 public:
  CholmodCommon();
  ~CholmodCommon();
  CholmodCommon(const CholmodCommon&) = delete;
  CholmodCommon& operator=(const CholmodCommon&) = delete;
  cholmod_common* get() { return &c_; }
  /// Throws suma::Error naming `call` when the last CHOLMOD call failed (status < 0).
  void check(const char* call);
  /// The ordering the last analysis chose ("AMD", "METIS", ...).
  std::string selectedOrdering() const;
  /// Analyses take the matrix's own order (natural, no postordering): for matrices assembled
  /// already permuted, so that cholmod_factorize permutes and transposes nothing.
  void useMatrixOrder();

 private:
  cholmod_common c_;
};

/// A fill-reducing, postordered order of the n x n symmetric pattern with the diagonal and the
/// entries (lo, hi) given (CHOLMOD's default choice, AMD or METIS, on a simplicial analysis):
/// order[k] is the index placed at position k. `method` receives the ordering's name.
std::vector<int> fillReducingOrder(int n, const std::vector<std::pair<int, int>>& entries,
                                   std::string* method);

/// A square real sparse matrix, one triangle stored, sorted and packed.
class CholmodSparse {
 public:
  explicit CholmodSparse(CholmodCommon& common) : common_(common) {}
  ~CholmodSparse() { reset(); }
  CholmodSparse(const CholmodSparse&) = delete;
  CholmodSparse& operator=(const CholmodSparse&) = delete;
  /// stype 1: upper triangle stored, -1: lower.
  void allocate(std::size_t n, std::size_t nnz, int stype);
  void reset();
  int* colPointers() { return static_cast<int*>(A_->p); }
  int* rowIndices() { return static_cast<int*>(A_->i); }
  double* values() { return static_cast<double*>(A_->x); }
  void copyValues(const std::vector<double>& x);
  cholmod_sparse* get() { return A_; }

 private:
  CholmodCommon& common_;
  cholmod_sparse* A_ = nullptr;
};

/// A symbolic factor (cholmod_analyze) reused by numeric factorisations of matrices with its pattern.
class CholmodFactor {
 public:
  explicit CholmodFactor(CholmodCommon& common) : common_(common) {}
  ~CholmodFactor() { reset(); }
  CholmodFactor(const CholmodFactor&) = delete;
  CholmodFactor& operator=(const CholmodFactor&) = delete;
  void analyse(CholmodSparse& A);
  /// Numeric factorisation; false when A is not positive definite.
  bool factorise(CholmodSparse& A);
  /// x = A^-1 b with the last factorisation.
  void solve(const Eigen::VectorXd& b, Eigen::VectorXd& x);
  void reset();
  explicit operator bool() const { return L_ != nullptr; }
  cholmod_factor* get() { return L_; }

 private:
  CholmodCommon& common_;
  cholmod_factor* L_ = nullptr;
  cholmod_dense* B_ = nullptr;  // reused right-hand side and workspaces of cholmod_solve2
  cholmod_dense* X_ = nullptr;
  cholmod_dense* Y_ = nullptr;
  cholmod_dense* E_ = nullptr;
};

}  // namespace suma::graph
