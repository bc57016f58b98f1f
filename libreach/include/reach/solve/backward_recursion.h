// SPDX-License-Identifier: Apache-2.0
// Dynamic programming for finite-horizon reach-avoid and safety with random sets.
//
// BackwardRecursion::solve computes, for k = N-1 down to 0 (paper Theorem 6, eqs. (7), (8)):
//   V_k(x)  = a_k(x) + b_k(x) * opt_a H(x, a, V_{k+1}),   H(x,a,V) = sum_y Q(y|x,a) V(y)
//   mu_k(x) = the optimising action
// with (a, b) = (p_K, p_K' - p_K) for reach-avoid and (0, p_S) for safety, opt = max or min.
//
// Tie-break (deterministic): among actions attaining the optimum exactly, the lowest action id.
// Where b_k(x) = 0 the action cannot change V_k(x); mu_k(x) is then the state's first enabled
// action and H is not evaluated.
// Values are clamped to [0, 1] (row sums may exceed 1 by kRowSumTolerance); the clamp is
// reported in SolveDiagnostics.
//
// evaluate_policy computes V^mu_k of a given Markov policy (paper Lemma 3, eq. (4)).
#pragma once

#include "reach/result/policy.h"
#include "reach/result/value_function.h"
#include "reach/solve/solver.h"

namespace reach {

class BackwardRecursion final : public Solver {
 public:
  std::string name() const override { return "backward_recursion"; }
  std::string explain_unsupported(const ReachAvoidProblem& problem) const override;
  SolveResult solve(const ReachAvoidProblem& problem, const SolverSettings& settings,
                    const ProgressObserver& observer = {}) const override;
};

/// The threads a sweep uses for SolverSettings::threads = `requested`: 1 when libreach was built
/// without OpenMP.
int sweep_threads(int requested);

/// Solves with BackwardRecursion and default settings.
SolveResult solve(const ReachAvoidProblem& problem, const SolverSettings& settings = {});

/// V^mu_k for k = 0..N of policy mu (all stages stored). Throws ModelError if mu_k(x) is not
/// enabled in x or the policy's shape does not match the problem.
ValueFunction evaluate_policy(const ReachAvoidProblem& problem, const Policy& policy);

}  // namespace reach
