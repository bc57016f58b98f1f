// SPDX-License-Identifier: Apache-2.0
// What a solver returns: status, values, policy, and the numbers a user needs to trust them.
#pragma once

#include <optional>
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

/// Guaranteed bounds on the continuous system's value (docs/bounds.md), from a bounds solve.
struct ValueBounds {
  ValueFunction lower;       ///< V_lower <= the continuous system's optimal value, stage by stage
  ValueFunction upper;       ///< ... <= V_upper
  std::string abstraction;   ///< "product" or "plain"
  std::vector<Index> order;  ///< the product form's contraction order (axes)
  /// The policy in SolveResult::policy is certified for this bound: it attains at least `lower`
  /// (sup) or at most `upper` (inf) on the continuous system.
  std::string certified;
  Real factor_margin = 0;       ///< widening of each factor end for rounding
  Real largest_row_margin = 0;  ///< largest widening of one O-maximisation
  Real largest_rest = 0;        ///< largest tail-and-truncation mass of one factor row
  Real truncation = 0;
  double build_seconds = 0;  ///< the abstraction's tables (in the build)
  double solve_seconds = 0;  ///< both bounds' recursions
  double bytes = 0;
  Index iterations = 0;  ///< unbounded horizons: sweeps of each bound
  Real last_change = 0;  ///< unbounded horizons: largest change of the last sweep
};

struct SolveResult {
  SolveStatus status = SolveStatus::Solved;
  ValueFunction value;
  Policy policy;  ///< empty if SolverSettings::store_policy was false
  SolveDiagnostics diagnostics;
  SolveTimings timings;
  std::string solver;         ///< name of the solver that produced it
  UnboundedReport unbounded;  ///< filled by the unbounded-horizon solvers
  /// Filled by the interval_bounds solver: value and policy above are the grid's value and the
  /// certified policy.
  std::optional<ValueBounds> bounds;
};

std::string to_string(SolveStatus status);

}  // namespace reach
