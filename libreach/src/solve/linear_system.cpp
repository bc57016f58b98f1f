// SPDX-License-Identifier: Apache-2.0
#include "linear_system.h"

#include <sstream>
#include <string>

#include "reach/core/error.h"

#ifdef REACH_HAVE_UMFPACK
#include <suitesparse/umfpack.h>
#else
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#endif

namespace reach::detail {

namespace {

// A factorisation beyond these is refused (UMFPACK's own estimates, before factorising).
constexpr double kMaxFactorBytes = 4.0 * (1 << 30);
constexpr double kMaxFactorFlops = 2e11;

[[noreturn]] void refuse_size(Index unknowns, double bytes, double flops) {
  std::ostringstream msg;
  msg.precision(3);
  msg << "policy iteration: the LU factors of the policy's equations (" << unknowns
      << " unknowns) would need about " << bytes / (1 << 30) << " GiB and " << flops
      << " flops (limits " << kMaxFactorBytes / (1 << 30) << " GiB, " << kMaxFactorFlops
      << "); the model's graph fills in too much for a direct solver: use solver "
         "interval_iteration, which needs two value vectors";
  throw UnsupportedError(msg.str());
}

#ifdef REACH_HAVE_UMFPACK
std::string umfpack_message(long status) {
  switch (status) {
    case UMFPACK_WARNING_singular_matrix:
      return "the matrix is singular";
    case UMFPACK_ERROR_out_of_memory:
      return "out of memory";
    case UMFPACK_ERROR_invalid_matrix:
      return "invalid matrix";
    default:
      return "status " + std::to_string(status);
  }
}
#endif

}  // namespace

#ifdef REACH_HAVE_UMFPACK

const char* linear_solver_name() {
  return "UMFPACK";
}

std::vector<Real> solve_sparse_rows(const SparseRows& a, const std::vector<Real>& b) {
  // The CSR of A is the CSC of A^T: UMFPACK solves A^T^T x = b (UMFPACK_At).
  const auto m = static_cast<SuiteSparse_long>(a.size);
  std::vector<SuiteSparse_long> ap(a.start.begin(), a.start.end());
  std::vector<SuiteSparse_long> ai(a.column.begin(), a.column.end());
  double control[UMFPACK_CONTROL], info[UMFPACK_INFO];
  umfpack_dl_defaults(control);
  void* symbolic = nullptr;
  void* numeric = nullptr;
  long status =
      umfpack_dl_symbolic(m, m, ap.data(), ai.data(), a.value.data(), &symbolic, control, info);
  // LU factors of unstructured models fill in badly (a random 2*10^4-state MDP would need
  // about 10^12 flops and gigabytes): refuse before factorising, naming the alternative.
  if (status == UMFPACK_OK) {
    const double bytes = info[UMFPACK_NUMERIC_SIZE_ESTIMATE] * sizeof(double);
    const double flops = info[UMFPACK_FLOPS_ESTIMATE];
    if (bytes > kMaxFactorBytes || flops > kMaxFactorFlops) {
      umfpack_dl_free_symbolic(&symbolic);
      refuse_size(a.size, bytes, flops);
    }
    status =
        umfpack_dl_numeric(ap.data(), ai.data(), a.value.data(), symbolic, &numeric, control, info);
  }
  std::vector<Real> x(static_cast<std::size_t>(a.size), 0);
  if (status == UMFPACK_OK)
    status = umfpack_dl_solve(UMFPACK_At, ap.data(), ai.data(), a.value.data(), x.data(), b.data(),
                              numeric, control, info);
  umfpack_dl_free_symbolic(&symbolic);
  umfpack_dl_free_numeric(&numeric);
  REACH_THROW_UNLESS(status == UMFPACK_OK, ModelError,
                     "policy iteration: UMFPACK could not solve the policy's equations ("
                         << umfpack_message(status) << ", " << a.size << " unknowns)");
  return x;
}

#else

const char* linear_solver_name() {
  return "Eigen's SparseLU";
}

std::vector<Real> solve_sparse_rows(const SparseRows& a, const std::vector<Real>& b) {
  // Eigen gives no estimate of the factors before factorising: bound the worst case by the
  // dense size, and refuse what could exceed UMFPACK's limits (interval iteration instead).
  const double n = static_cast<double>(a.size);
  const double nnz = static_cast<double>(a.value.size());
  if (n > 2e5 && nnz * n > kMaxFactorFlops) refuse_size(a.size, nnz * n * 8, nnz * n);
  using RowMajor = Eigen::SparseMatrix<Real, Eigen::RowMajor, std::int64_t>;
  const auto m = static_cast<Eigen::Index>(a.size);
  Eigen::Map<const RowMajor> rows(m, m, static_cast<Eigen::Index>(a.value.size()), a.start.data(),
                                  a.column.data(), a.value.data());
  Eigen::SparseMatrix<Real, Eigen::ColMajor, int> cols = rows;
  Eigen::SparseLU<Eigen::SparseMatrix<Real, Eigen::ColMajor, int>, Eigen::COLAMDOrdering<int>> lu;
  lu.compute(cols);
  REACH_THROW_UNLESS(lu.info() == Eigen::Success, ModelError,
                     "policy iteration: Eigen's SparseLU could not factorise the policy's "
                     "equations ("
                         << lu.lastErrorMessage() << ", " << a.size << " unknowns)");
  const Eigen::Map<const Eigen::VectorXd> rhs(b.data(), m);
  const Eigen::VectorXd x = lu.solve(rhs);
  REACH_THROW_UNLESS(lu.info() == Eigen::Success, ModelError,
                     "policy iteration: Eigen's SparseLU could not solve the policy's equations ("
                         << a.size << " unknowns)");
  return std::vector<Real>(x.data(), x.data() + x.size());
}

#endif

}  // namespace reach::detail
