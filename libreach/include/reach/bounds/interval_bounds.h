// SPDX-License-Identifier: Apache-2.0
// Sound bounds on the value of a grid model's continuous system (docs/bounds.md): the bounding
// problems of a grid problem, and the solver that solves the grid problem and both bounds.
//
//   V_lower(c) <= sup over policies of P(success from x) <= V_upper(c)   for every x in cell c
// (inf for min problems), under the assumptions docs/bounds.md states: the noise distribution
// is the one given, the dynamics' and sets' bounds over a cell are sound (Dynamics::bounds,
// StateSet::covering_range), and the policy looks at the cell the state is in. The certified
// policy (maximising the lower bound for sup, minimising the upper for inf) attains its bound
// on the continuous system.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "reach/model/grid_model.h"
#include "reach/problem/reach_avoid_problem.h"
#include "reach/sets/state_set.h"
#include "reach/solve/solver.h"

namespace reach {

struct BoundsOptions {
  BoundsAbstraction abstraction = BoundsAbstraction::Product;
  /// Factor cells with an upper end below this are dropped (sound, wider); nullopt: the
  /// model's own truncation.
  std::optional<Real> truncation;
  int threads = 0;
  double memory_limit_bytes = 0;  ///< the plain form's rows (0: 90% of the memory available)
};

/// The bounding problems of objective `objective` with `target` and `safe` on `model`
/// (the sets an objective does not have are ignored), over `horizon` (nullopt: unbounded).
/// Throws UnsupportedError for dynamics, noise or sets without sound bounds over a cell.
std::shared_ptr<const BoundingProblems> make_bounding_problems(
    const GridModel& model, const StateSet& target, const StateSet& safe, Objective objective,
    std::optional<Index> horizon, Direction direction, const BoundsOptions& options = {});

/// Solves the grid problem (backward recursion, or interval iteration for an unbounded horizon)
/// and both bounding problems; the result's value is the grid value, its policy the certified
/// one, and `bounds` the bounds. Unbounded horizons iterate the lower bound up from 0 and the
/// upper down from 1 (each iterate is sound), until a sweep changes neither by more than
/// `precision` or after max_iterations sweeps.
class IntervalBoundsSolver final : public Solver {
 public:
  std::string name() const override { return "interval_bounds"; }
  std::string explain_unsupported(const ReachAvoidProblem& problem) const override;
  SolveResult solve(const ReachAvoidProblem& problem, const SolverSettings& settings,
                    const ProgressObserver& observer = {}) const override;
};

}  // namespace reach
