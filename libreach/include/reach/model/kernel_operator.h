// SPDX-License-Identifier: Apache-2.0
// The operator seam: what every solver sees of a controlled kernel Q(y | x, a), whatever stores
// it (docs/architecture.md, "The operator seam"). An explicit row-grouped CSR matrix
// (TransitionKernel), a factored grid kernel applied axis by axis (FactoredKernel), and the
// next ones (interval bounds, distributed or compressed storage) are operators; a new storage
// is a new operator, not a new branch in a solver.
//
// An operator has
//   * #states and #actions, and row groups: state s owns rows [begin(s), end(s)), one per
//     enabled action, actions increasing (RowGroups; every action everywhere when uniform);
//   * the deficit: the mass its rows lose (1 - row sum, the probability of leaving the domain);
//   * the expectation H(x, a, V) = sum_y Q(y | x, a) V(y) (paper eq. (2)) of a block of states'
//     rows against a value vector, in two forms: reduced over each state's rows by max or min
//     (`optimise`, with the lowest optimal action), or one given row per state (`evaluate`);
//   * one stage of the recursion V_k = a_k + b_k * opt_a H(x, a, V_{k+1}) (paper eqs. (7),
//     (8)), which an operator may fuse (the CSR kernel does: one pass over its rows);
//   * the entries of one row (`row`), computed where they are not stored;
//   * explicit rows, if it stores them: a solver that needs the whole matrix (graph analysis,
//     linear solves) asks `explicit_rows()` and says why it cannot run when it is null.
// Nothing is ever multiplied out silently: `materialize` builds the explicit matrix only when
// asked, after a memory check.
//
// `optimise`, `evaluate` and `stage` give the same result for any thread count.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "reach/core/direction.h"
#include "reach/core/types.h"
#include "reach/sets/covering_function.h"

namespace reach {

class TransitionKernel;

/// Mass that rows lose (probability of leaving the domain), recorded at construction.
struct KernelDeficit {
  Real max_row_deficit = 0;     ///< max over rows of 1 - row sum (0 if every row is stochastic)
  Index rows_with_deficit = 0;  ///< rows whose deficit exceeds kRowSumTolerance
  Index worst_row = -1;         ///< a row attaining max_row_deficit (-1 if none)
};

/// Which rows belong to which state: explicit offsets and actions (a CSR kernel's arrays), or
/// uniform (every action enabled in every state, row r = s * #actions + a).
class RowGroups {
 public:
  static RowGroups uniform(Index num_states, Index num_actions) {
    RowGroups g;
    g.num_states_ = num_states;
    g.uniform_ = num_actions;
    return g;
  }
  static RowGroups explicit_groups(std::span<const Index> start, std::span<const ActionId> action) {
    RowGroups g;
    g.num_states_ = start.empty() ? 0 : static_cast<Index>(start.size()) - 1;
    g.start_ = start;
    g.action_ = action;
    return g;
  }
  Index num_states() const { return num_states_; }
  Index num_rows() const {
    return uniform_ ? num_states_ * uniform_ : static_cast<Index>(action_.size());
  }
  Index begin(Index s) const {
    return uniform_ ? s * uniform_ : start_[static_cast<std::size_t>(s)];
  }
  Index end(Index s) const { return begin(s + 1); }
  ActionId action(Index r) const {
    return uniform_ ? static_cast<ActionId>(r % uniform_) : action_[static_cast<std::size_t>(r)];
  }
  /// Row of state s for action a, or -1 if a is not enabled in s.
  Index find(Index s, ActionId a) const;
  /// #actions per state if every state has every action (uniform groups), else 0.
  Index uniform_actions() const { return uniform_; }

 private:
  Index num_states_ = 0;
  Index uniform_ = 0;
  std::span<const Index> start_;
  std::span<const ActionId> action_;
};

/// A half-open range of states [begin, end).
struct StateBlock {
  Index begin = 0;
  Index end = 0;
};

/// The entries of one row, columns ascending: spans into the operator's storage, or into the
/// RowBuffer given to KernelOperator::row when the operator computes rows.
struct RowView {
  std::span<const StateId> columns;
  std::span<const Real> values;
};
struct RowBuffer {
  std::vector<StateId> columns;
  std::vector<Real> values;
};

/// Largest clamp applied to keep values in [0, 1] (rows may sum to 1 + kRowSumTolerance).
struct ClampStats {
  Real largest = 0;
  Index count = 0;
  void merge(const ClampStats& o) {
    if (o.largest > largest) largest = o.largest;
    count += o.count;
  }
};

/// One stage of eqs. (7), (8): V_k = a_k + b_k * opt_a H(x, a, V_{k+1}) with a_k = `reach_now`
/// (p_K) and b_k = `continue_upper` - `reach_now` (p_K' - p_K), as the problem's objective
/// sets them (problem/objective.h).
struct StageCoefficients {
  const CoveringFunction& reach_now;       ///< a_k
  const CoveringFunction& continue_upper;  ///< a_k + b_k
  Real a(Index s) const { return reach_now[s]; }
  Real b(Index s) const { return continue_upper[s] - reach_now[s]; }
};

/// Scratch an operator needs for its expectations (e.g. a factored kernel's intermediate
/// tensors): made once per solve, reused for every call (no allocation inside a sweep).
class OperatorWorkspace {
 public:
  virtual ~OperatorWorkspace() = default;
};

class KernelOperator {
 public:
  virtual ~KernelOperator() = default;

  /// What stores the kernel, in a word: "sparse", "factored", ...
  virtual std::string storage() const = 0;
  virtual Index num_states() const = 0;
  virtual Index num_actions() const = 0;
  virtual RowGroups row_groups() const = 0;
  virtual const KernelDeficit& deficit() const = 0;
  /// Bytes the operator holds.
  virtual double stored_bytes() const = 0;
  /// Its size in one line, for reports: "6 rows, 8 nonzeros (0.0 MiB)".
  virtual std::string summary() const = 0;

  /// Scratch for the calls below (null if none is needed).
  virtual std::unique_ptr<OperatorWorkspace> make_workspace() const { return nullptr; }

  /// For s in `block`: best[s - begin] = opt over s's rows of H(s, row, v), arg[...] = its
  /// action (the lowest action attaining the optimum: rows are tried in increasing action id
  /// and only a strict improvement replaces the incumbent). v has num_states() entries.
  virtual void optimise(StateBlock block, Direction direction, const Real* v, Real* best,
                        ActionId* arg, OperatorWorkspace* work, int threads) const = 0;
  /// For s in `block`: out[s - begin] = H(s, actions[s - begin], v). Throws ModelError if an
  /// action is not enabled in its state.
  virtual void evaluate(StateBlock block, const ActionId* actions, const Real* v, Real* out,
                        OperatorWorkspace* work, int threads) const = 0;

  /// One stage over every state: out[s] = clamp(a(s) + b(s) * opt H(s, ., next)) into [0, 1],
  /// policy[s] = the optimising action (if policy is not null). Where b(s) <= 0 the action
  /// cannot change V_k(s): it is the state's first enabled action. `scratch_best` and
  /// `scratch_arg` have num_states() entries (the default two-pass implementation uses them).
  /// Operators may fuse the stage; the values must be those of stage_by_optimise.
  virtual void stage(const StageCoefficients& c, Direction direction, const Real* next, Real* out,
                     ActionId* policy, OperatorWorkspace* work, int threads,
                     std::span<Real> scratch_best, std::span<ActionId> scratch_arg,
                     ClampStats& clamps) const;

  /// The entries of row r, columns ascending (into `buffer` where the operator computes them).
  virtual RowView row(Index r, RowBuffer& buffer) const = 0;
  /// The explicit row-grouped matrix, if this operator stores one (else null).
  virtual const TransitionKernel* explicit_rows() const { return nullptr; }
  /// Estimated bytes of the explicit matrix equal to this operator.
  virtual double materialized_bytes() const = 0;
  /// The explicit matrix, built on request: ModelError (with the estimate) if it would need more
  /// than `memory_limit_bytes` (0: 90% of the memory available). Operators that store one
  /// return it without copying.
  virtual std::shared_ptr<const TransitionKernel> materialize(
      double memory_limit_bytes = 0) const = 0;
};

/// The reference form of KernelOperator::stage: `optimise` over all states, then the
/// combination, state by state (the values every fused stage must reproduce bit for bit).
void stage_by_optimise(const KernelOperator& op, const StageCoefficients& c, Direction direction,
                       const Real* next, Real* out, ActionId* policy, OperatorWorkspace* work,
                       int threads, std::span<Real> scratch_best, std::span<ActionId> scratch_arg,
                       ClampStats& clamps);

/// The combination of one stage for states [begin, end) given opt H in `best` and its action
/// in `arg` (indexed from `begin`): shared by every implementation of a stage.
void combine_stage(const StageCoefficients& c, StateBlock block, const Real* best,
                   const ActionId* arg, const RowGroups& groups, Real* out, ActionId* policy,
                   ClampStats& clamps, int threads);

/// Folds one action's expectations h[0..len) into the running optimum (best, arg): only a strict
/// improvement replaces the incumbent, so with actions folded in increasing id the lowest optimal
/// action wins (the tie-break of `optimise`).
void keep_better(Direction direction, ActionId a, const Real* h, Real* best, ActionId* arg,
                 Index len, int threads);

/// `evaluate` for operators that compute one action's expectations for every state at a time:
/// `expectation(a, h)` fills h (num_states entries) for action a, once per action some state of
/// the block uses. Throws ModelError if an action is not below num_actions.
void evaluate_by_actions(StateBlock block, const ActionId* actions, Index num_actions,
                         const std::function<void(ActionId, Real*)>& expectation, Real* h,
                         Real* out);

/// A ModelError message for a materialization refused by the memory check.
std::string materialize_refusal(const KernelOperator& op, double bytes, double limit);

}  // namespace reach
