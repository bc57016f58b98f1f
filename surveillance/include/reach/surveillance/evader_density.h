// SPDX-License-Identifier: Apache-2.0
// Evader marginals without sampling: the density of eq. (10)'s state (x, y, phi) propagated on a
// grid, deterministically (docs/surveillance.md, "Marginals by density propagation").
//
// The state is a set of point masses, one per (ground cell, heading bin), each carrying its mass
// and the mass-weighted sum of its positions, so a cell's mass sits at the exact mean of what
// fell in it and no grid interpolation smears the positions. Headings are bins of width
// 2 pi / heading_bins centred on the start's heading. One step of eq. (10):
//   1. each point mass moves by v dt (sin phi_m, cos phi_m), phi_m its bin's centre, and joins the
//      ground cell its new mean falls in (masses and position sums of one (cell, bin) add up);
//   2. each cell's heading vector is convolved with the turn's distribution, P(Omega dt in bin
//      t) for the normal truncated to |Omega| <= bound (exact normal-CDF differences).
// The position step is exact for every point mass; the approximations are the binning of the
// heading (it adds about bin^2 / 12 to the heading's variance per step) and the merging within a
// (cell, bin). tests/surveillance/test_evader_density.cpp checks means against the closed form and
// histograms against sampling; `reach-surveillance accuracy --density B` measures V_0 (the table in
// docs/surveillance.md: more accurate than sampling on the tracking tasks, less on acquire_1 and
// on the covering values, at equal time).
#pragma once

#include <vector>

#include "reach/surveillance/evader.h"

namespace reach::surveillance {

struct DensityOptions {
  Index heading_bins = 256;  ///< bins per full turn (2 pi)
  Index subcells = 1;        ///< point masses merge per ground cell / subcells (per axis)
  /// Point masses below this are dropped (their total is reported): the far tails of the turn
  /// distribution would otherwise keep every heading bin alive.
  double drop_below = 1e-15;
  /// What the propagation may hold at once (point masses and the gather's box); 0: 9 GiB.
  /// Checked before each step's allocation, so a spec asking for more fails at once.
  double memory_limit_bytes = 0;
};

struct DensityReport {
  double dropped_mass = 0;      ///< total mass dropped by DensityOptions::drop_below
  Index peak_point_masses = 0;  ///< largest number of (cell, heading) point masses at one step
};

/// Marginals for steps k = 0..horizon, as evader_marginals() gives them, from the propagated
/// density. An uncertain start is discretised on the same grid (Gaussian cell masses with their
/// exact conditional means; headings by bin), cut at 8 standard deviations.
std::vector<Marginal> evader_density_marginals(const UnicycleModel& m, const EvaderState& start,
                                               Index horizon, const GroundGrid& grid,
                                               const DensityOptions& options = {},
                                               CellPosition position = CellPosition::Center,
                                               StartUncertainty start_sd = {},
                                               DensityReport* report = nullptr);

/// The turn's distribution over heading bins of width `bin` (rad): for t = -T..T (index t + T),
/// the probability of Omega dt in [(t - 1/2) bin, (t + 1/2) bin), normalised, for the normal of
/// variance nu truncated to |Omega| <= bound.
std::vector<double> heading_step_distribution(const UnicycleModel& m, double bin);

}  // namespace reach::surveillance
