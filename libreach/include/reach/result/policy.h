// SPDX-License-Identifier: Apache-2.0
// A deterministic Markov policy mu = (mu_0, ..., mu_{N-1}), mu_k(x) an action id enabled in x.
//
// Stored flat, stage-major: mu_k occupies [k*n, (k+1)*n) — shape (N, n), C order.
#pragma once

#include <span>
#include <vector>

#include "reach/core/types.h"

namespace reach {

class Policy {
 public:
  Policy() = default;
  Policy(Index num_states, Index horizon)
      : num_states_(num_states),
        horizon_(horizon),
        actions_(static_cast<std::size_t>(num_states * horizon), 0) {}

  Index num_states() const { return num_states_; }
  Index horizon() const { return horizon_; }
  bool empty() const { return actions_.empty() && horizon_ > 0; }
  ActionId operator()(Index k, Index x) const {
    return actions_[static_cast<std::size_t>(k * num_states_ + x)];
  }
  ActionId& operator()(Index k, Index x) {
    return actions_[static_cast<std::size_t>(k * num_states_ + x)];
  }
  std::span<const ActionId> stage(Index k) const {
    return std::span<const ActionId>(actions_).subspan(static_cast<std::size_t>(k * num_states_),
                                                       static_cast<std::size_t>(num_states_));
  }
  std::span<const ActionId> data() const { return actions_; }

 private:
  Index num_states_ = 0;
  Index horizon_ = 0;
  std::vector<ActionId> actions_;
};

}  // namespace reach
