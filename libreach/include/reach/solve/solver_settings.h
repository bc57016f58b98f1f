// Options of the backward-recursion solvers, with JSON conversion (keys = member names).
#pragma once

#include <nlohmann/json_fwd.hpp>

#include "reach/core/types.h"

namespace reach {

struct SolverSettings {
  /// Keep V_k for every k (memory (N+1) x n Reals); false keeps only V_0 and two work vectors.
  bool store_all_values = true;
  /// Keep the policy mu_k(x) (memory N x n action ids).
  bool store_policy = true;
  /// Worker threads for a sweep (0 = all hardware threads). Results do not depend on it.
  int threads = 1;
  /// Backward recursion on an explicit matrix: use the plain reference loop instead of the fused,
  /// kind-specialised, prefetching sweep (the same values bit for bit; for tests and bench/).
  /// Not part of a spec's settings.
  bool reference_sweep = false;
  /// Unbounded horizons, interval iteration: stop when the bounds are within 2 * precision
  /// (absolute), and report their midpoint.
  Real precision = 1e-6;
  /// Unbounded horizons: the most iterations (policy improvements, or value sweeps).
  Index max_iterations = 1'000'000;
};

void to_json(nlohmann::json& j, const SolverSettings& s);
/// Reads the keys present; unknown keys throw nlohmann::json::other_error. Missing keys keep
/// their defaults.
void from_json(const nlohmann::json& j, SolverSettings& s);

}  // namespace reach
