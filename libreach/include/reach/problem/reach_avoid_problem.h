// A finite-horizon stochastic reach-avoid problem with random sets (paper Sec. II-A):
//   kernel Q, target covering functions p_{K_k}, safe covering functions p_{K'_k} (k = 0..N),
//   horizon N >= 0, and the direction (Sup or Inf over Markov policies).
//
// Objective::ReachAvoid   r = P{exists j <= N: x_j in K_j and x_i in K'_i \ K_i for i < j}
//                          V_N = p_K[N],  V_k = p_K[k] + (p_K'[k] - p_K[k]) H(V_{k+1})  eq. (4)/(7)
// Objective::Safety       s = P{x_k in S_k for all k = 0..N}   (S is stored as `safe`)
//                          V_N = p_S[N],  V_k = p_S[k] H(V_{k+1})
//   Safety equals 1 - the opposite-direction reach of the complement of S when every row is
//   stochastic; with sub-stochastic rows the direct form counts leaving the domain as failure,
//   which the complement form would count as success (docs/theory.md).
//
// Unbounded horizon (N = infinity, as_unbounded()): P{exists j: x_j in K and x_i in K' for
// i < j} and P{x_k in S for all k}, for time-invariant sets (constant sequences; random ones are
// drawn afresh at each step, and the value is the limit of V^N_0); the solvers in
// solve/unbounded.h take it, backward recursion refuses it. horizon() is then 0 and the result
// holds one value function and one stationary policy (docs/theory.md, "Unbounded horizon").
//
// Constructors validate: matching state counts, horizon >= 0, time-indexed sequences with
// exactly N+1 steps, and p_K[k] <= p_K'[k] everywhere (a ModelError names k, state and values).
#pragma once

#include <memory>
#include <type_traits>

#include "reach/core/types.h"
#include "reach/model/transition_kernel.h"
#include "reach/core/direction.h"
#include "reach/sets/covering_sequence.h"

namespace reach {

enum class Objective { ReachAvoid, Safety };

class FactoredKernel;

/// The kernel a problem is posed on: an explicit matrix, or a factored kernel
/// (model/factored_kernel.h) that BackwardRecursion applies without storing the matrix.
struct ProblemKernel {
  std::shared_ptr<const TransitionKernel> sparse;
  std::shared_ptr<const FactoredKernel> factored;

  ProblemKernel(std::nullptr_t) {}
  template <class K>
  requires std::is_convertible_v<std::shared_ptr<K>, std::shared_ptr<const TransitionKernel>>
  ProblemKernel(std::shared_ptr<K> k) : sparse(std::move(k)) {}
  template <class K>
  requires std::is_convertible_v<std::shared_ptr<K>, std::shared_ptr<const FactoredKernel>>
  ProblemKernel(std::shared_ptr<K> k) : factored(std::move(k)) {}
  explicit operator bool() const { return sparse || factored; }
  Index num_states() const;
};

class ReachAvoidProblem {
 public:
  /// Reach-avoid: reach `target` while staying in `safe`.
  ReachAvoidProblem(ProblemKernel kernel, CoveringSequence target, CoveringSequence safe,
                    Index horizon, Direction direction);

  /// Reach: K' = whole space.
  static ReachAvoidProblem reach(ProblemKernel kernel, CoveringSequence target, Index horizon,
                                 Direction direction);
  /// Safety: stay in `safe` at every step k = 0..N.
  static ReachAvoidProblem safety(ProblemKernel kernel, CoveringSequence safe, Index horizon,
                                  Direction direction);

  Objective objective() const { return objective_; }
  /// The explicit matrix. For a factored problem it is built on first use (once, thread-safe)
  /// for the solvers, simulations and exports that need rows; ModelError if it would not fit
  /// in memory.
  const TransitionKernel& kernel() const { return *kernel_ptr(); }
  const std::shared_ptr<const TransitionKernel>& kernel_ptr() const;
  /// The factored kernel, or null for a problem posed on an explicit matrix.
  const FactoredKernel* factored_kernel() const { return factored_.get(); }
  const std::shared_ptr<const FactoredKernel>& factored_kernel_ptr() const { return factored_; }
  /// p_{K_k}; for Safety problems the empty set.
  const CoveringSequence& target() const { return target_; }
  /// p_{K'_k}; for Safety problems the set S to stay in.
  const CoveringSequence& safe() const { return safe_; }
  Index horizon() const { return horizon_; }
  /// True for N = infinity (then horizon() is 0).
  bool unbounded() const { return unbounded_; }
  /// The same objective over an unbounded horizon. Throws ModelError unless the sets are
  /// time-invariant (constant sequences).
  ReachAvoidProblem as_unbounded() const;
  Direction direction() const { return direction_; }
  Index num_states() const { return num_states_; }
  /// Actions of the kernel (sparse or factored).
  Index num_actions() const;

  /// Terminal value V_N(x).
  Real terminal_value(Index x) const {
    return objective_ == Objective::Safety ? safe_.at(horizon_)[x] : target_.at(horizon_)[x];
  }

 private:
  ReachAvoidProblem(ProblemKernel kernel, CoveringSequence target, CoveringSequence safe,
                    Index horizon, Direction direction, Objective objective);
  void validate() const;

  struct Materialized;
  std::shared_ptr<const TransitionKernel> kernel_;
  std::shared_ptr<const FactoredKernel> factored_;
  std::shared_ptr<Materialized> materialized_;  ///< shared by copies (as_unbounded)
  Index num_states_ = 0;
  CoveringSequence target_;
  CoveringSequence safe_;
  Index horizon_;
  Direction direction_;
  Objective objective_;
  bool unbounded_ = false;
};

}  // namespace reach
