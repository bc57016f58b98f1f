// SPDX-License-Identifier: Apache-2.0
#include "reach/model/kernel_operator.h"

#include <algorithm>
#include <iomanip>
#include <sstream>

#include "reach/core/error.h"
#include "reach/core/probability.h"

namespace reach {

Index RowGroups::find(Index s, ActionId a) const {
  if (uniform_) return a < uniform_ ? s * uniform_ + a : -1;
  for (Index r = begin(s); r < end(s); ++r)
    if (action_[static_cast<std::size_t>(r)] == a) return r;
  return -1;
}

void combine_stage(const StageCoefficients& c, StateBlock block, const Real* best,
                   const ActionId* arg, const RowGroups& groups, Real* out, ActionId* policy,
                   ClampStats& clamps, int threads) {
  Real largest = 0;
  Index count = 0;
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for schedule(static) num_threads(threads) reduction(max : largest) \
    reduction(+ : count)
#endif
  for (Index s = block.begin; s < block.end; ++s) {
    const Real a = c.a(s);
    const Real b = c.b(s);
    const auto i = static_cast<std::size_t>(s - block.begin);
    // Where b = 0 the action cannot change V_k(s), and H need not have been evaluated.
    const Real h = b > 0 ? best[i] : 0;
    const ActionId action = b > 0 ? arg[i] : groups.action(groups.begin(s));
    Real excess = 0;
    const Real v = clamp_probability(a + b * h, excess);
    if (excess > 0) {
      ++count;
      if (excess > largest) largest = excess;
    }
    out[s] = v;
    if (policy) policy[s] = action;
  }
  (void)threads;
  clamps.merge(ClampStats{largest, count});
}

void stage_by_optimise(const KernelOperator& op, const StageCoefficients& c, Direction direction,
                       const Real* next, Real* out, ActionId* policy, OperatorWorkspace* work,
                       int threads, std::span<Real> scratch_best, std::span<ActionId> scratch_arg,
                       ClampStats& clamps) {
  const StateBlock all{0, op.num_states()};
  op.optimise(all, direction, next, scratch_best.data(), scratch_arg.data(), work, threads);
  combine_stage(c, all, scratch_best.data(), scratch_arg.data(), op.row_groups(), out, policy,
                clamps, threads);
}

void KernelOperator::stage(const StageCoefficients& c, Direction direction, const Real* next,
                           Real* out, ActionId* policy, OperatorWorkspace* work, int threads,
                           std::span<Real> scratch_best, std::span<ActionId> scratch_arg,
                           ClampStats& clamps) const {
  stage_by_optimise(*this, c, direction, next, out, policy, work, threads, scratch_best,
                    scratch_arg, clamps);
}

void keep_better(Direction direction, ActionId a, const Real* h, Real* best, ActionId* arg,
                 Index len, int threads) {
  const bool sup = direction == Direction::Sup;
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for schedule(static) num_threads(threads) if (len > 65536)
#endif
  for (Index i = 0; i < len; ++i) {
    if (sup ? h[i] > best[i] : h[i] < best[i]) {
      best[i] = h[i];
      arg[i] = a;
    }
  }
  (void)threads;
}

void evaluate_by_actions(StateBlock block, const ActionId* actions, Index num_actions,
                         const std::function<void(ActionId, Real*)>& expectation, Real* h,
                         Real* out) {
  const Index len = block.end - block.begin;
  const auto m = static_cast<ActionId>(num_actions);
  for (Index i = 0; i < len; ++i)
    REACH_THROW_UNLESS(actions[i] < m, ModelError,
                       "action " << actions[i] << " is not enabled in state " << block.begin + i);
  for (ActionId a = 0; a < m; ++a) {
    if (std::find(actions, actions + len, a) == actions + len) continue;
    expectation(a, h);
    for (Index i = 0; i < len; ++i)
      if (actions[i] == a) out[i] = h[block.begin + i];
  }
}

std::string materialize_refusal(const KernelOperator& op, double bytes, double limit) {
  std::ostringstream msg;
  msg << std::setprecision(3) << "this problem's kernel is " << op.storage()
      << "; what was asked needs it as an explicit matrix of about " << bytes / (1 << 30)
      << " GiB, more than the " << limit / (1 << 30)
      << " GiB available (backward recursion and policy evaluation work without it)";
  return msg.str();
}

}  // namespace reach
