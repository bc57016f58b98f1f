// SPDX-License-Identifier: Apache-2.0
// How much memory a solve will need, before anything large is allocated: the kernel (from the
// model's nonzero estimate, 12 bytes a nonzero plus the row arrays), the value functions kept,
// the policy, and the covering functions (dense, per step when they depend on k).
// `reach check` prints it, and build_problem() refuses a problem that exceeds the limit.
#pragma once

#include "reach/core/memory.h"
#include "reach/model/grid_model.h"
#include "reach/solve/solver_settings.h"

namespace reach {

struct MemoryEstimate {
  NonzeroEstimate nonzeros;
  double kernel_bytes = 0;
  double value_bytes = 0;
  double policy_bytes = 0;
  double covering_bytes = 0;
  double total_bytes() const { return kernel_bytes + value_bytes + policy_bytes + covering_bytes; }
};

/// `covering_steps`: the number of dense covering vectors the target and safe set need in all.
MemoryEstimate estimate_memory(const NonzeroEstimate& nonzeros, Index states, Index horizon,
                               const SolverSettings& settings, Index covering_steps);

}  // namespace reach
