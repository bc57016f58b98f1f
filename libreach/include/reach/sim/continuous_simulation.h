// SPDX-License-Identifier: Apache-2.0
// Monte Carlo of a grid policy on the continuous model it was computed from: the true system,
// not the abstraction. Each episode starts at the continuous point x_0 (mode q_0); at each step
// k the random sets draw their parameters (shared by target and safe set), success/failure is
// decided by the sets' real shapes at the current point, the policy's action is that of the cell
// containing x_k, and x_{k+1} = f_q(x_k, u) + w is sampled (then mode switching). Leaving the
// grid across an absorbing boundary is failure; saturating axes clamp, periodic axes wrap.
//
// The difference to V_0 combines the abstraction's gridding error and sampling error; the
// frequency's standard error is sqrt(p(1-p)/M).
#pragma once

#include <span>

#include "reach/model/grid_model.h"
#include "reach/problem/reach_avoid_problem.h"
#include "reach/result/policy.h"
#include "reach/sets/state_set.h"
#include "reach/sim/monte_carlo.h"

namespace reach {

struct ContinuousSimulationInput {
  const GridModel& model;
  const StateSet& target;  ///< "nothing" for Objective::Safety
  const StateSet& safe;
  Objective objective;  ///< which of the two is the terminal set (problem/objective.h)
  Index horizon;
  const Policy& policy;
};

/// Monte Carlo of the model the DP solves, with set realisations: the state moves on the grid
/// by the kernel's rows (the abstraction), and at each step the random sets draw their
/// parameters and membership is decided at the cell center. Its frequency estimates the V_0 of
/// the abstraction directly from the sets' definition (not from their covering functions).
SimulationResult simulate_abstraction(const ContinuousSimulationInput& in,
                                      const KernelOperator& kernel, Index initial_state,
                                      const SimulationSettings& settings);

/// Throws ModelError if x_0 is outside the grid or the policy does not fit the model.
SimulationResult simulate_continuous(const ContinuousSimulationInput& in, std::span<const Real> x0,
                                     Index mode0, const SimulationSettings& settings);

}  // namespace reach
