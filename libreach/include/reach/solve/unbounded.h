// SPDX-License-Identifier: Apache-2.0
// Unbounded-horizon reach-avoid and safety (N = infinity) over memoryless policies, the way
// PRISM and Storm compute P{max,min}=? [ a U b ] and [ G a ] (docs/theory.md, "Unbounded
// horizon"):
//
//   1. graph analysis (no numbers): the states whose optimal value is 0 (Prob0E for sup,
//      Prob0A for inf) or 1 (Prob1E, Prob1A), so that the equations left have one solution;
//   2a. PolicyIteration: evaluate a policy by solving (I - P_mu) x = b on the remaining states
//      with a direct sparse LU (UMFPACK, or Eigen's SparseLU in a build without SuiteSparse),
//      improve it greedily, until no state improves. Sup starts
//      from a policy that reaches the target with positive probability from every state, and
//      switches only on a strict improvement, so every system solved is nonsingular;
//   2b. IntervalIteration: value iteration from below (0) and above (1) at once, stopping when
//      the bounds are within 2 * precision (sound, unlike a stopping rule on the change
//      between sweeps). For sup, maximal end components are collapsed first, without which
//      the upper bound would not converge.
//
// Sets must be deterministic and time-invariant (ReachAvoidProblem::as_unbounded). A row's
// deficit (1 - row sum) is the probability of leaving the model, which is failure for
// reach-avoid and for safety; the graph analysis treats deficits of at most kRowSumTolerance
// as rounding. Both return one value vector and one stationary policy (Policy with one stage),
// and fill SolveResult::unbounded.
#pragma once

#include <span>
#include <vector>

#include "reach/solve/solver.h"

namespace reach {

enum class ReachValueClass : std::uint8_t { Zero, One, Maybe };

/// The graph analysis of unbounded reach-avoid: target b, region a (states where the path may
/// continue: safe and not target). `deficit_reaches_target`: a row's deficit leads to the
/// target instead of failure (used for safety through its complement).
struct ReachGraphAnalysis {
  std::vector<ReachValueClass> value_class;  ///< per state
  /// Per state, a row that keeps the optimal value where the class decides it (Zero for inf,
  /// One for sup), and for Maybe states under sup a row with positive probability of getting
  /// closer to the target; -1 where any row does.
  std::vector<Index> witness_row;
  Index zero = 0, one = 0, maybe = 0;
};

ReachGraphAnalysis analyse_unbounded_reach(const TransitionKernel& kernel,
                                           std::span<const char> target,
                                           std::span<const char> region, Direction direction,
                                           bool deficit_reaches_target = false);

class PolicyIteration final : public Solver {
 public:
  /// The direct sparse solver of the policy evaluations: "UMFPACK" (REACH_WITH_UMFPACK, the
  /// default build) or "Eigen's SparseLU".
  static const char* linear_solver();
  std::string name() const override { return "policy_iteration"; }
  std::string explain_unsupported(const ReachAvoidProblem& problem) const override;
  SolveResult solve(const ReachAvoidProblem& problem, const SolverSettings& settings,
                    const ProgressObserver& observer = {}) const override;
};

class IntervalIteration final : public Solver {
 public:
  std::string name() const override { return "interval_iteration"; }
  std::string explain_unsupported(const ReachAvoidProblem& problem) const override;
  SolveResult solve(const ReachAvoidProblem& problem, const SolverSettings& settings,
                    const ProgressObserver& observer = {}) const override;
};

}  // namespace reach
