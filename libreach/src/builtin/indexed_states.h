// SPDX-License-Identifier: Apache-2.0
// What explicit and imported models share: state s is the point x = (s) for set types, and the
// kernel is already built (its size is exact). Internal to libreach.
#pragma once

#include <vector>

#include "reach/assemble/memory_estimate.h"
#include "reach/model/transition_kernel.h"
#include "reach/plugin/model_definition.h"
#include "reach/sets/covering_sequence.h"
#include "reach/sets/state_set.h"

namespace reach::detail {

/// The covering functions of `set` on states 0..n-1, each the point x = (s), k = 0..horizon.
inline CoveringSequence covering_by_state_index(const StateSet& set, Index num_states,
                                                Index horizon) {
  auto at_step = [&](Index k) {
    std::vector<Real> values(static_cast<std::size_t>(num_states));
    for (Index s = 0; s < num_states; ++s) {
      const Real x = static_cast<Real>(s);
      values[static_cast<std::size_t>(s)] = set.covering(&x, 0, k);
    }
    return CoveringFunction::dense(std::move(values));
  };
  if (!set.depends_on_step()) return CoveringSequence::constant(at_step(0));
  std::vector<CoveringFunction> steps;
  for (Index k = 0; k <= horizon; ++k)
    steps.push_back(at_step(k));
  return CoveringSequence::time_indexed(std::move(steps));
}

/// The exact size of a kernel that is already built.
inline NonzeroEstimate exact_nonzeros(const TransitionKernel& k) {
  NonzeroEstimate e;
  e.nonzeros = static_cast<double>(k.num_nonzeros());
  e.rows = static_cast<double>(k.num_rows());
  e.exact = true;
  return e;
}

/// A model whose kernel is an explicit matrix built when the model was read (explicit and
/// imported models): the kernel, its exact size, and sets over states numbered 0..n-1.
class IndexedModelDefinition : public ModelDefinition {
 public:
  IndexedModelDefinition(std::shared_ptr<const TransitionKernel> kernel, ActionSpace actions)
      : kernel_(std::move(kernel)), actions_(std::move(actions)) {}
  Index num_states() const override { return kernel_->num_states(); }
  const ActionSpace& actions() const override { return actions_; }
  const SetSpace& set_space() const override { return space_; }
  CoveringSequence covering(const StateSet& set, Index horizon) const override {
    return covering_by_state_index(set, num_states(), horizon);
  }
  NonzeroEstimate estimate_nonzeros() const override { return exact_nonzeros(*kernel_); }
  BuiltKernel build_kernel(const std::function<void(double)>&) const override {
    BuiltKernel k;
    k.kernel = kernel_;
    return k;
  }

 protected:
  std::shared_ptr<const TransitionKernel> kernel_;
  ActionSpace actions_;
  SetSpace space_;
};

}  // namespace reach::detail
