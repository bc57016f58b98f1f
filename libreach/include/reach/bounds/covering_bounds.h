// SPDX-License-Identifier: Apache-2.0
// Covering functions over cells, for the interval abstraction (docs/bounds.md, "Sets over
// regions"): per state (q, c) and step k, bounds on the minimum and the maximum of p_{K_k}(x, q)
// over x in the cell c (StateSet::covering_range). The lower bound counts a cell as target only
// as far as the target covers all of it, and as safe only as far as all of it is safe; the upper
// bound the other way round. Stored as covering_on_grid stores values (constants, indicators).
//
// Which points of the cell: when every mode's noise has a density on every axis (Gaussian with
// sigma > 0, uniform of positive width), a successor lands on a cell's faces with probability 0,
// so the extremes over the open cell are what the recursion needs (and a set whose edge is a
// cell edge does not leak into the neighbouring cell). Otherwise (no noise on an axis, discrete
// or plugin noise) the closed cell, widened by an ulp, is used.
#pragma once

#include <utility>

#include "reach/model/grid_model.h"
#include "reach/sets/covering_sequence.h"
#include "reach/sets/state_set.h"

namespace reach {

struct CoveringBounds {
  CoveringSequence min;  ///< per state and step: the minimum over the cell
  CoveringSequence max;  ///< the maximum
};

/// True if every mode's noise has a density on every axis (then cells are taken open).
bool noise_has_density(const GridModel& model);

/// The bounds of `set` over every cell for k = 0..horizon. Throws UnsupportedError if the set
/// cannot bound itself (a sampled covering function, a plugin set without covering_range).
CoveringBounds covering_bounds_on_grid(const StateSet& set, const GridModel& model, Index horizon);

}  // namespace reach
