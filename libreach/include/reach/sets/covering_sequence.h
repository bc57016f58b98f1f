// SPDX-License-Identifier: Apache-2.0
// The covering functions p_{K_k}, k = 0..N, of a time-indexed (random) set.
//
// A constant sequence stores one function for every step and fits any horizon; a time-indexed
// one has exactly N+1 steps, and steps may share one stored function (e.g. a terminal-hitting
// target: empty for k < N, K at k = N, stores two functions, not N+1).
#pragma once

#include <memory>
#include <vector>

#include "reach/core/types.h"
#include "reach/sets/covering_function.h"

namespace reach {

class CoveringSequence {
 public:
  /// The same function at every step.
  static CoveringSequence constant(CoveringFunction f);
  /// One function per step k = 0..per_step.size()-1.
  static CoveringSequence time_indexed(std::vector<CoveringFunction> per_step);
  /// Steps that share stored functions: step k uses functions[step_to_function[k]].
  static CoveringSequence shared(std::vector<std::shared_ptr<const CoveringFunction>> functions,
                                 std::vector<Index> step_to_function);

  bool is_constant() const { return step_to_function_.empty(); }
  /// Number of steps for a time-indexed sequence (N+1); 0 for a constant one.
  Index num_steps() const { return static_cast<Index>(step_to_function_.size()); }
  Index num_states() const { return functions_.front()->size(); }
  const CoveringFunction& at(Index k) const {
    return is_constant() ? *functions_.front()
                         : *functions_[static_cast<std::size_t>(
                               step_to_function_[static_cast<std::size_t>(k)])];
  }
  /// Index of the stored function used at step k (0 for constant sequences).
  Index function_index(Index k) const {
    return is_constant() ? 0 : step_to_function_[static_cast<std::size_t>(k)];
  }
  Index num_functions() const { return static_cast<Index>(functions_.size()); }
  /// The sequence of complements 1 - p_{K_k}, sharing structure with this one.
  CoveringSequence complement() const;

 private:
  CoveringSequence() = default;

  std::vector<std::shared_ptr<const CoveringFunction>> functions_;
  std::vector<Index> step_to_function_;  // empty = constant
};

}  // namespace reach
