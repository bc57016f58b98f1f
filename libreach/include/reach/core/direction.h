// SPDX-License-Identifier: Apache-2.0
// Whether the solver maximises (Sup, paper eq. (7)) or minimises (Inf) over Markov policies.
#pragma once

#include <string_view>

namespace reach {

enum class Direction { Sup, Inf };

inline Direction opposite(Direction d) {
  return d == Direction::Sup ? Direction::Inf : Direction::Sup;
}
inline std::string_view to_string(Direction d) {
  return d == Direction::Sup ? "max" : "min";
}

}  // namespace reach
