#include "cholmod_wrapper.hpp"

#include <algorithm>

#include "suma/core/errors.hpp"

namespace suma::graph {

namespace {
// CHOLMOD reports through Common->status, which every call site checks: no printing.
void silentHandler(int, const char*, int, const char*) {}
}  // namespace

CholmodCommon::CholmodCommon() {
  cholmod_start(&c_);
  c_.supernodal = CHOLMOD_SUPERNODAL;
  c_.print = 0;
  c_.error_handler = silentHandler;
}

CholmodCommon::~CholmodCommon() { cholmod_finish(&c_); }

void CholmodCommon::check(const char* call) {
  if (c_.status >= CHOLMOD_OK) return;
  std::string why;
  switch (c_.status) {
    case CHOLMOD_NOT_INSTALLED:
      why = "method not installed";
      break;
    case CHOLMOD_OUT_OF_MEMORY:
      why = "out of memory";
      break;
    case CHOLMOD_TOO_LARGE:
      why = "integer overflow (problem too large)";
      break;
    case CHOLMOD_INVALID:
      why = "invalid input";
      break;
    default:
      why = "status " + std::to_string(c_.status);
      break;
  }
  throw Error(std::string("pose graph: CHOLMOD ") + call + " failed: " + why);
}

std::string CholmodCommon::selectedOrdering() const {
  if (c_.selected < 0 || c_.selected >= CHOLMOD_MAXMETHODS) return "unknown";
  switch (c_.method[c_.selected].ordering) {
    case CHOLMOD_NATURAL:
      return "natural";
    case CHOLMOD_GIVEN:
      return "given";
    case CHOLMOD_AMD:
      return "AMD";
    case CHOLMOD_METIS:
      return "METIS";
    case CHOLMOD_NESDIS:
      return "NESDIS";
    case CHOLMOD_COLAMD:
      return "COLAMD";
    default:
      return "other";
  }
}

void CholmodCommon::useMatrixOrder() {
  c_.nmethods = 1;
  c_.method[0].ordering = CHOLMOD_NATURAL;
  c_.postorder = 0;
}

std::vector<int> fillReducingOrder(int n, const std::vector<std::pair<int, int>>& entries,
                                   std::string* method) {
  CholmodCommon common;
  cholmod_common* c = common.get();
  c->supernodal = CHOLMOD_SIMPLICIAL;  // only the ordering is wanted
  // Upper-triangular pattern: column j holds the diagonal and the entries (lo, j).
  std::vector<int> count(static_cast<std::size_t>(n) + 1, 1);
  count[0] = 0;
  for (const auto& [lo, hi] : entries) ++count[static_cast<std::size_t>(hi) + 1];
  for (int j = 0; j < n; ++j) count[static_cast<std::size_t>(j) + 1] += count[static_cast<std::size_t>(j)];
  const std::size_t nnz = static_cast<std::size_t>(count[static_cast<std::size_t>(n)]);
  cholmod_sparse* P = cholmod_allocate_sparse(static_cast<std::size_t>(n), static_cast<std::size_t>(n), nnz,
                                              /*sorted=*/0, /*packed=*/1, /*stype=*/1, CHOLMOD_PATTERN, c);
  common.check("cholmod_allocate_sparse");
  int* Pp = static_cast<int*>(P->p);
  int* Pi = static_cast<int*>(P->i);
  std::copy(count.begin(), count.end(), Pp);
  std::vector<int> fill(count.begin(), count.end() - 1);
  for (int j = 0; j < n; ++j) Pi[fill[static_cast<std::size_t>(j)]++] = j;
  for (const auto& [lo, hi] : entries) Pi[fill[static_cast<std::size_t>(hi)]++] = lo;
  cholmod_factor* L = cholmod_analyze(P, c);
  cholmod_free_sparse(&P, c);
  common.check("cholmod_analyze");
  if (L == nullptr) throw Error("pose graph: CHOLMOD could not order the graph");
  const int* perm = static_cast<const int*>(L->Perm);
  std::vector<int> order(perm, perm + n);
  if (method != nullptr) *method = common.selectedOrdering();
  cholmod_free_factor(&L, c);
  return order;
}

void CholmodSparse::allocate(std::size_t n, std::size_t nnz, int stype) {
  reset();
  A_ = cholmod_allocate_sparse(n, n, nnz, /*sorted=*/1, /*packed=*/1, stype, CHOLMOD_REAL, common_.get());
  common_.check("cholmod_allocate_sparse");
  if (A_ == nullptr) throw Error("pose graph: CHOLMOD could not allocate the Hessian");
}

void CholmodSparse::reset() {
  if (A_ != nullptr) cholmod_free_sparse(&A_, common_.get());
  A_ = nullptr;
}

void CholmodSparse::copyValues(const std::vector<double>& x) { std::copy(x.begin(), x.end(), values()); }

void CholmodFactor::analyse(CholmodSparse& A) {
  reset();
  L_ = cholmod_analyze(A.get(), common_.get());
  common_.check("cholmod_analyze");
  if (L_ == nullptr) throw Error("pose graph: CHOLMOD analysis failed");
}

bool CholmodFactor::factorise(CholmodSparse& A) {
  cholmod_factorize(A.get(), L_, common_.get());
  common_.check("cholmod_factorize");
  return common_.get()->status != CHOLMOD_NOT_POSDEF && L_->minor == L_->n;
}

void CholmodFactor::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  const std::size_t n = L_->n;
  if (B_ == nullptr || B_->nrow != n) {
    if (B_ != nullptr) cholmod_free_dense(&B_, common_.get());
    B_ = cholmod_allocate_dense(n, 1, n, CHOLMOD_REAL, common_.get());
    common_.check("cholmod_allocate_dense");
  }
  std::copy(b.data(), b.data() + n, static_cast<double*>(B_->x));
  if (cholmod_solve2(CHOLMOD_A, L_, B_, nullptr, &X_, nullptr, &Y_, &E_, common_.get()) == 0) {
    common_.check("cholmod_solve2");
    throw Error("pose graph: CHOLMOD solve failed");
  }
  x.resize(static_cast<Eigen::Index>(n));
  const double* xs = static_cast<const double*>(X_->x);
  std::copy(xs, xs + n, x.data());
}

void CholmodFactor::reset() {
  cholmod_common* c = common_.get();
  if (L_ != nullptr) cholmod_free_factor(&L_, c);
  for (cholmod_dense** d : {&B_, &X_, &Y_, &E_}) {
    if (*d != nullptr) cholmod_free_dense(d, c);
  }
  L_ = nullptr;
}

}  // namespace suma::graph
