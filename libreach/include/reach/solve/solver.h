// SPDX-License-Identifier: Apache-2.0
// The solver interface: a solver can say why it cannot solve a problem before it is asked to.
#pragma once

#include <functional>
#include <string>

#include "reach/problem/reach_avoid_problem.h"
#include "reach/result/solve_result.h"
#include "reach/solve/solver_settings.h"

namespace reach {

/// Progress of a backward recursion: stage k has just been computed, N stages in all.
struct StageProgress {
  Index stage;
  Index horizon;
};
/// Called after each stage; return false to cancel (the result is then SolveStatus::Cancelled).
using ProgressObserver = std::function<bool(const StageProgress&)>;

class Solver {
 public:
  virtual ~Solver() = default;
  virtual std::string name() const = 0;
  /// Empty if this solver can solve `problem`; otherwise the reason, in one sentence.
  virtual std::string explain_unsupported(const ReachAvoidProblem& problem) const = 0;
  /// Solves; throws UnsupportedError with explain_unsupported()'s text if it cannot.
  virtual SolveResult solve(const ReachAvoidProblem& problem, const SolverSettings& settings,
                            const ProgressObserver& observer = {}) const = 0;
};

}  // namespace reach
