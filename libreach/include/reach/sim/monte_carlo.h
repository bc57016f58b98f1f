// SPDX-License-Identifier: Apache-2.0
// Monte Carlo rollouts of a Markov policy on the finite model, to check V_0 by sampling.
//
// One episode from x_0: for k = 0..N, draw whether x_k is in K_k and in K'_k from the covering
// functions (time-independent random sets, the paper's decoupled approach: one uniform U_k per
// step, x_k in K_k iff U_k < p_K(x_k), in K'_k iff U_k < p_K'(x_k), so K_k is inside K'_k);
// stop with success or failure as the objective says, else draw x_{k+1} ~ Q(. | x_k, mu_k(x_k))
// (the row's deficit = leaving the domain = failure).
//
// Reproducible: episode e uses its own generator seeded from (seed, e), so results do not depend
// on thread count. The estimate is the success frequency p^ with standard error
// sqrt(p^(1-p^)/M).
#pragma once

#include <cstdint>

#include "reach/problem/reach_avoid_problem.h"
#include "reach/result/policy.h"

namespace reach {

struct SimulationSettings {
  Index episodes = 10000;
  std::uint64_t seed = 1;
};

struct SimulationResult {
  Index episodes = 0;
  Index successes = 0;
  Real frequency = 0;
  Real standard_error = 0;
};

/// Rollouts of `policy` from state `initial_state`. Throws ModelError on a bad state or policy.
SimulationResult simulate(const ReachAvoidProblem& problem, const Policy& policy,
                          Index initial_state, const SimulationSettings& settings);

}  // namespace reach
