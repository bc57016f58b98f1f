// How an episode of a reach-avoid or safety objective is decided, step by step (paper Sec. II-A):
// reach-avoid succeeds at the first k with x_k in K_k while x_j in K'_j for j < k, and fails on
// leaving K' first or at k = N; safety succeeds if x_k stays in K'_k for k = 0..N. Shared by
// libreach's Monte Carlo and by programs that run a policy on a real system (the surveillance
// controller).
#pragma once

#include "reach/core/types.h"
#include "reach/problem/reach_avoid_problem.h"

namespace reach {

enum class Verdict { Continue, Success, Failure };

/// The decision at step k from x_k's membership of the target and the safe set.
inline Verdict judge(Objective objective, bool in_target, bool in_safe, Index k, Index horizon) {
  if (objective == Objective::Safety) {
    if (!in_safe) return Verdict::Failure;
    return k == horizon ? Verdict::Success : Verdict::Continue;
  }
  if (in_target) return Verdict::Success;
  if (!in_safe || k == horizon) return Verdict::Failure;
  return Verdict::Continue;
}

}  // namespace reach
