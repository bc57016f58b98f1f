// SPDX-License-Identifier: Apache-2.0
// Checks that numbers are probabilities, and clamping with accounting.
//
// Inputs are validated strictly (a probability must lie in [0, 1], finite). Computed values
// can leave [0, 1] by rounding (a sum of 1e9-tolerant rows); clamp_probability brings them back
// and reports how far they were out, so a result never silently hides a modelling error.
#pragma once

#include <cmath>

#include "reach/core/types.h"

namespace reach {

/// True if p is a finite number in [0, 1].
inline bool is_probability(Real p) {
  return std::isfinite(p) && p >= 0.0 && p <= 1.0;
}

/// Clamps v to [0, 1]; returns the clamped value and adds |v - clamped| to `excess` when nonzero.
inline Real clamp_probability(Real v, Real& largest_excess) {
  Real clamped = v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
  Real excess = std::abs(v - clamped);
  if (excess > largest_excess) largest_excess = excess;
  return clamped;
}

}  // namespace reach
