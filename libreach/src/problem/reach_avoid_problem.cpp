#include "reach/problem/reach_avoid_problem.h"

#include <mutex>
#include <set>
#include <utility>

#include "reach/core/error.h"
#include "reach/core/format.h"
#include "reach/model/factored_kernel.h"

namespace reach {

Index ProblemKernel::num_states() const {
  return sparse ? sparse->num_states() : factored ? factored->num_states() : 0;
}

Index ReachAvoidProblem::num_actions() const {
  return kernel_ ? kernel_->num_actions() : factored_->num_actions();
}

struct ReachAvoidProblem::Materialized {
  std::once_flag once;
  std::shared_ptr<const TransitionKernel> kernel;
};

const std::shared_ptr<const TransitionKernel>& ReachAvoidProblem::kernel_ptr() const {
  if (kernel_ || !factored_) return kernel_;
  std::call_once(materialized_->once,
                 [this] { materialized_->kernel = factored_->materialize().kernel; });
  return materialized_->kernel;
}

ReachAvoidProblem::ReachAvoidProblem(ProblemKernel kernel, CoveringSequence target,
                                     CoveringSequence safe, Index horizon, Direction direction,
                                     Objective objective)
    : kernel_(std::move(kernel.sparse)),
      factored_(std::move(kernel.factored)),
      materialized_(std::make_shared<Materialized>()),
      num_states_(kernel_     ? kernel_->num_states()
                  : factored_ ? factored_->num_states()
                              : 0),
      target_(std::move(target)),
      safe_(std::move(safe)),
      horizon_(horizon),
      direction_(direction),
      objective_(objective) {
  validate();
}

ReachAvoidProblem::ReachAvoidProblem(ProblemKernel kernel, CoveringSequence target,
                                     CoveringSequence safe, Index horizon, Direction direction)
    : ReachAvoidProblem(std::move(kernel), std::move(target), std::move(safe), horizon, direction,
                        Objective::ReachAvoid) {}

ReachAvoidProblem ReachAvoidProblem::reach(ProblemKernel kernel, CoveringSequence target,
                                           Index horizon, Direction direction) {
  REACH_THROW_UNLESS(kernel, ModelError, "problem: no transition kernel");
  auto safe = CoveringSequence::constant(CoveringFunction::everything(kernel.num_states()));
  return ReachAvoidProblem(std::move(kernel), std::move(target), std::move(safe), horizon,
                           direction, Objective::ReachAvoid);
}

ReachAvoidProblem ReachAvoidProblem::safety(ProblemKernel kernel, CoveringSequence safe,
                                            Index horizon, Direction direction) {
  REACH_THROW_UNLESS(kernel, ModelError, "problem: no transition kernel");
  auto target = CoveringSequence::constant(CoveringFunction::empty(kernel.num_states()));
  return ReachAvoidProblem(std::move(kernel), std::move(target), std::move(safe), horizon,
                           direction, Objective::Safety);
}

ReachAvoidProblem ReachAvoidProblem::as_unbounded() const {
  // Random sets are fine (drawn afresh at each step); sets that change with k are not: they
  // have no stationary optimum in general.
  REACH_THROW_UNLESS(target_.is_constant(), ModelError,
                     "problem: an unbounded horizon needs a time-invariant target (it changes "
                     "with k)");
  REACH_THROW_UNLESS(safe_.is_constant(), ModelError,
                     "problem: an unbounded horizon needs a time-invariant safe set (it changes "
                     "with k)");
  ReachAvoidProblem out = *this;
  out.horizon_ = 0;
  out.unbounded_ = true;
  return out;
}

void ReachAvoidProblem::validate() const {
  REACH_THROW_UNLESS(kernel_ != nullptr || factored_ != nullptr, ModelError,
                     "problem: no transition kernel");
  REACH_THROW_UNLESS(horizon_ >= 0, ModelError, "problem: horizon must be >= 0, got " << horizon_);
  const Index n = num_states_;
  auto check_sequence = [&](const CoveringSequence& s, const char* name) {
    REACH_THROW_UNLESS(s.num_states() == n, ModelError,
                       "problem: " << name << " covering functions are over " << s.num_states()
                                   << " states, the kernel has " << n);
    REACH_THROW_UNLESS(s.is_constant() || s.num_steps() == horizon_ + 1, ModelError,
                       "problem: " << name << " is given for " << s.num_steps()
                                   << " steps, expected horizon + 1 = " << horizon_ + 1);
  };
  check_sequence(target_, "target");
  check_sequence(safe_, "safe set");
  // K_k must lie inside K'_k. Each distinct pair of stored functions is checked once.
  std::set<std::pair<Index, Index>> checked;
  for (Index k = 0; k <= horizon_; ++k) {
    auto key = std::make_pair(target_.function_index(k), safe_.function_index(k));
    if (!checked.insert(key).second) continue;
    const auto& K = target_.at(k);
    const auto& Ks = safe_.at(k);
    // A few ulps of slack: covering functions computed in different ways (a union's
    // 1 - (1 - p) against p itself) may differ in the last bits.
    Index x = K.first_violation_of_subset(Ks, kSubsetTolerance);
    REACH_THROW_UNLESS(x < 0, ModelError,
                       "problem: target is not inside the safe set at step "
                           << k << ", state " << x << ": p_K = " << round_trip(K[x])
                           << " > p_K' = " << round_trip(Ks[x]));
  }
}

}  // namespace reach
