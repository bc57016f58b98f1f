#include "reach/build/memory_estimate.h"

#include <fstream>
#include <string>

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
  // V_0..V_N, or V_0 and two work vectors; plus the solver's two sweep vectors.
  m.value_bytes = ((settings.store_all_values ? N + 1 : 3) + 2) * n * 8;
  m.policy_bytes = settings.store_policy ? N * n * 4 : 0;
  m.covering_bytes = static_cast<double>(covering_steps) * n * 8;
  return m;
}

double available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key, unit;
  double value = 0;
  while (meminfo >> key >> value >> unit)
    if (key == "MemAvailable:") return value * 1024.0;
  return 8.0 * 1024 * 1024 * 1024;
}

}  // namespace reach
