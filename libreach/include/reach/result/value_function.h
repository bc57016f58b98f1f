// SPDX-License-Identifier: Apache-2.0
// Value functions V_k(x), k = 0..N, of a solved problem: V_k(x) is the optimal (or, for policy
// evaluation, the policy's) probability of success from state x at step k.
//
// Stored flat, stage-major: stage k occupies [k*n, (k+1)*n) of data() — shape (#stored, n) in
// C order. Either all N+1 stages are stored or only V_0 (SolverSettings::store_all_values).
#pragma once

#include <span>
#include <vector>

#include "reach/core/types.h"

namespace reach {

class ValueFunction {
 public:
  ValueFunction() = default;
  /// Storage for stages 0..N (all_stages) or stage 0 only, zero-initialised.
  ValueFunction(Index num_states, Index horizon, bool all_stages);

  Index num_states() const { return num_states_; }
  Index horizon() const { return horizon_; }
  bool has_stage(Index k) const { return k == 0 || (all_stages_ && k >= 0 && k <= horizon_); }
  bool all_stages() const { return all_stages_; }
  Index num_stored_stages() const { return all_stages_ ? horizon_ + 1 : 1; }
  /// V_k as a span of n values; throws UnsupportedError if stage k was not stored.
  std::span<const Real> stage(Index k) const;
  std::span<Real> stage(Index k);
  Real operator()(Index k, Index x) const { return stage(k)[static_cast<std::size_t>(x)]; }
  std::span<const Real> data() const { return data_; }

 private:
  Index num_states_ = 0;
  Index horizon_ = 0;
  bool all_stages_ = true;
  std::vector<Real> data_;
};

}  // namespace reach
