// SPDX-License-Identifier: Apache-2.0
// How an episode is decided, step by step, from the problem's coefficients (problem/objective.h):
// at k < N the episode succeeds if x_k is in the set of a_k (the target: reached), fails if it is
// outside the set of a_k + b_k (the safe set: left), and goes on otherwise; at k = N it succeeds
// if x_N is in the terminal set (the target, or the safe set for safety). This is the paper's
// reach-avoid event (Sec. II-A) and safety alike, with no branch on the objective. Shared by
// libreach's Monte Carlo and by programs that run a policy on a real system (the surveillance
// controller).
#pragma once

#include "reach/core/types.h"
#include "reach/problem/objective.h"

namespace reach {

enum class Verdict { Continue, Success, Failure };

/// Where x_k lies: in the set of a_k (the target), of a_k + b_k (the safe set), of V_N.
struct Membership {
  bool reach_now = false;
  bool may_continue = false;
  bool terminal = false;
};

/// The membership from x_k's in the target and the safe set (the terminal set is one of them).
inline Membership membership(bool in_target, bool in_safe, TerminalSet terminal) {
  return {in_target, in_safe, terminal == TerminalSet::Safe ? in_safe : in_target};
}

/// The decision at step k of an episode of N steps.
inline Verdict judge(const Membership& x, Index k, Index horizon) {
  if (k == horizon) return x.terminal ? Verdict::Success : Verdict::Failure;
  if (x.reach_now) return Verdict::Success;
  return x.may_continue ? Verdict::Continue : Verdict::Failure;
}

}  // namespace reach
