// SPDX-License-Identifier: Apache-2.0
// Covering functions of a StateSet on a grid model's states, for steps k = 0..N.
//
// Each state (mode q, cell c) is represented by its cell center, as the kernel is. A set that does
// not change with k is evaluated once; values that are all 0/1 are stored as an indicator
// (1 byte per state), all-equal values as a constant.
#pragma once

#include "reach/model/grid_model.h"
#include "reach/sets/covering_sequence.h"
#include "reach/sets/state_set.h"

namespace reach {

CoveringFunction covering_at_step(const StateSet& set, const GridModel& model, Index k);
CoveringSequence covering_on_grid(const StateSet& set, const GridModel& model, Index horizon);

}  // namespace reach
