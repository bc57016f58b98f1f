// SPDX-License-Identifier: Apache-2.0
// Internal to policy iteration: a square sparse system A x = b given by rows (CSR), solved by a
// direct sparse LU. SuiteSparse's UMFPACK where libreach is built with it (REACH_WITH_UMFPACK,
// the default), else Eigen's SparseLU with COLAMD ordering (no GPL dependency: docs/api.md,
// "Licences"). Both are exact up to rounding.
#pragma once

#include <cstdint>
#include <vector>

#include "reach/core/types.h"

namespace reach::detail {

struct SparseRows {
  Index size = 0;                   ///< unknowns (rows and columns)
  std::vector<std::int64_t> start;  ///< size + 1 offsets
  std::vector<std::int64_t> column;
  std::vector<Real> value;
};

/// The solution of A x = b. Throws UnsupportedError if the factors would be too large (with the
/// estimate, naming interval_iteration), ModelError if the matrix is singular.
std::vector<Real> solve_sparse_rows(const SparseRows& a, const std::vector<Real>& b);

/// "UMFPACK" or "Eigen's SparseLU": the solver this libreach was built with.
const char* linear_solver_name();

}  // namespace reach::detail
