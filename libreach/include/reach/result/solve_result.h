// SPDX-License-Identifier: Apache-2.0
// What a solver returns: status, values, policy, and the numbers a user needs to trust them.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "reach/core/types.h"
#include "reach/model/transition_kernel.h"
#include "reach/result/policy.h"
#include "reach/result/value_function.h"

namespace reach {

enum class SolveStatus {
  Solved,     ///< all stages computed
  Cancelled,  ///< the progress observer asked to stop; values of uncomputed stages are absent
};

/// Numerical facts about one solve.
struct SolveDiagnostics {
  KernelDeficit kernel_deficit;  ///< mass leaving the domain (counted as failure)
  Real largest_clamp = 0;        ///< largest |V - clamp(V, 0, 1)| before clamping
  Index clamped_values = 0;      ///< how many computed values were clamped by more than 0
};

/// How an unbounded-horizon solve went (solve/unbounded.h); empty method for finite horizons.
struct UnboundedReport {
  /// What `precision` measures.
  enum class Precision {
    BellmanResidual,  ///< policy iteration: the linear solves are exact up to rounding
    HalfGap,          ///< interval iteration: V0 is within it of the true value
  };
  std::string method;  ///< "policy_iteration" or "interval_iteration"
  Precision precision_kind = Precision::HalfGap;
  Index iterations = 0;  ///< policy improvements, or value sweeps
  /// Interval iteration: half the largest gap between the upper and lower bound (the reported
  /// midpoint is within it of the true value). Policy iteration: the largest Bellman residual
  /// |x - opt_a P_a x| of the final solution (the linear solve is exact up to rounding).
  Real precision = 0;
  Index states_zero = 0;     ///< value 0 found by graph analysis (Prob0)
  Index states_one = 0;      ///< value 1 found by graph analysis (Prob1)
  Index states_maybe = 0;    ///< left for the numerical method
  Index end_components = 0;  ///< maximal end components among them (collapsed for sup)
  double graph_seconds = 0;

  /// What `precision` is, in a few words ("largest Bellman residual") or a sentence.
  std::string_view precision_meaning(bool sentence) const {
    if (precision_kind == Precision::BellmanResidual)
      return sentence ? "largest Bellman residual of the solution" : "largest Bellman residual";
    return sentence ? "half the gap between the upper and lower bounds: V0 is within it of the "
                      "true value"
                    : "half the gap between the bounds";
  }
};

struct SolveTimings {
  double total_seconds = 0;
  /// stage_seconds[k] = time to compute V_k from V_{k+1}; kept with the stages only (empty when
  /// only V_0 is stored).
  std::vector<double> stage_seconds;
};

struct SolveResult {
  SolveStatus status = SolveStatus::Solved;
  ValueFunction value;
  Policy policy;  ///< empty if SolverSettings::store_policy was false
  SolveDiagnostics diagnostics;
  SolveTimings timings;
  std::string solver;         ///< name of the solver that produced it
  UnboundedReport unbounded;  ///< filled by the unbounded-horizon solvers
};

std::string to_string(SolveStatus status);

}  // namespace reach
