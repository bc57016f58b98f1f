// SPDX-License-Identifier: Apache-2.0
// How evader_marginals() and evader_density_marginals() assemble their output the same way:
// cells appended in increasing order, and positions that are known exactly put back.
#pragma once

#include <vector>

#include "reach/surveillance/evader.h"

namespace reach::surveillance::detail {

/// An empty marginal whose bounding box takes the first appended center.
void begin_marginal(Marginal& m);
/// Appends a cell (in increasing flat order) with its probability and the point its mass sits at.
void append_cell(Marginal& m, Index cell, double probability, const Eigen::Vector2d& center);
/// At k = 0 the start is known exactly (the paper's Table I): a histogram would move it to its
/// cell's centre, which flips visibility for footprints that pass within a cell of it. Likewise at
/// any step where all the mass is in one cell and none outside (step 1 from a known state is
/// deterministic: x' = x + v sin(phi) dt uses the current heading): the mean is the position,
/// which the receding-horizon controller re-solves from.
void pin_exact_positions(std::vector<Marginal>& marginals, const EvaderState& start,
                         const StartUncertainty& start_sd);

}  // namespace reach::surveillance::detail
