// SPDX-License-Identifier: Apache-2.0
#include "reach/result/value_function.h"

#include "reach/core/error.h"

namespace reach {

ValueFunction::ValueFunction(Index num_states, Index horizon, bool all_stages)
    : num_states_(num_states),
      horizon_(horizon),
      all_stages_(all_stages),
      data_(static_cast<std::size_t>(num_states * (all_stages ? horizon + 1 : 1)), 0.0) {}

std::span<const Real> ValueFunction::stage(Index k) const {
  REACH_THROW_UNLESS(has_stage(k), UnsupportedError,
                     "value function: stage "
                         << k << " was not stored (stored: "
                         << (all_stages_ ? "0.." + std::to_string(horizon_) : std::string("0 only"))
                         << ")");
  return std::span<const Real>(data_).subspan(static_cast<std::size_t>(k * num_states_),
                                              static_cast<std::size_t>(num_states_));
}

std::span<Real> ValueFunction::stage(Index k) {
  REACH_THROW_UNLESS(has_stage(k), UnsupportedError,
                     "value function: stage " << k << " was not stored");
  return std::span<Real>(data_).subspan(static_cast<std::size_t>(k * num_states_),
                                        static_cast<std::size_t>(num_states_));
}

}  // namespace reach
