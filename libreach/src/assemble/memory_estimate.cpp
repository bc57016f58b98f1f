// SPDX-License-Identifier: Apache-2.0
#include "reach/assemble/memory_estimate.h"

namespace reach {

MemoryEstimate estimate_memory(const NonzeroEstimate& nonzeros, Index states, Index horizon,
                               const SolverSettings& settings, Index covering_steps) {
  const double n = static_cast<double>(states);
  const double N = static_cast<double>(horizon);
  MemoryEstimate m;
  m.nonzeros = nonzeros;
  // CSR: 4-byte column + 8-byte value per nonzero; per row an offset (8) and an action (4);
  // per state a row-group offset (8). The builder holds the same arrays while it fills them.
  m.kernel_bytes = nonzeros.nonzeros * 12 + nonzeros.rows * 12 + n * 8;
  // A factored kernel: its tables and workspace, and the sweep's expectation, optimum and
  // argmax vectors.
  if (nonzeros.factored) m.kernel_bytes = nonzeros.factored_bytes + n * (8 + 8 + 4);
  // V_0..V_N, or V_0 and two work vectors; plus the solver's two sweep vectors.
  m.value_bytes = ((settings.store_all_values() ? N + 1 : 3) + 2) * n * 8;
  m.policy_bytes = settings.store_policy ? N * n * 4 : 0;
  m.covering_bytes = static_cast<double>(covering_steps) * n * 8;
  return m;
}

}  // namespace reach
