// SPDX-License-Identifier: Apache-2.0
// A continuous-state stochastic hybrid system x' = f_q(x, u) + w_q on a grid, and its
// abstraction to a finite TransitionKernel.
//
// State: (mode q, grid cell c), flattened as q * grid.size() + c (modes outer, see
// docs/data-layout.md). From state (q, c) under action a, with x the center of c and u the
// action's input:
//   1. the continuous part moves by the current mode's dynamics: y = f_q(x, u) + w_q;
//   2. the mode switches to q' != q with probability P_{q->q'}(x, u) (constants or
//      expressions), and stays q with the remaining probability;
//   3. P((q', c') | (q, c), a) = P_{q->q'}(x, u) * P(y in cell c').
// P(y in cell c') integrates the noise density over the cell: exactly (products of normal CDF
// differences) for diagonal Gaussian and uniform noise, by Genz's method for a full covariance,
// by point masses for discrete noise. Representing the source cell by its center is the
// abstraction's only approximation (Abate et al., HSCC 2007); its error falls with the cell size.
//
// Per-axis boundaries: absorb (mass leaving the grid is lost = failure), saturate (mass beyond an
// edge is put in the edge cell, as a clamped actuator), periodic (the axis wraps, for angles).
// Entries below `truncation` are dropped; the dropped mass is reported and, never renormalised,
// counts as failure.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "reach/expr/expression.h"
#include "reach/model/action_space.h"
#include "reach/model/dynamics.h"
#include "reach/model/noise.h"
#include "reach/model/transition_kernel.h"
#include "reach/space/grid.h"

namespace reach {

enum class Boundary { Absorb, Saturate, Periodic };

struct ModeModel {
  std::string name;
  std::shared_ptr<const Dynamics> dynamics;
  Noise noise;
};

/// P(mode `from` -> mode `to`) as a constant or an expression over the state and input names.
struct ModeSwitch {
  Index from = 0;
  Index to = 0;
  std::variant<Real, std::shared_ptr<const Expression>> probability;
};

struct GridModel {
  Grid grid;
  std::vector<Boundary> boundaries;  ///< one per grid axis
  std::vector<ModeModel> modes;      ///< at least one
  ActionSpace actions;
  std::vector<ModeSwitch> switches;  ///< the probability not switched away stays in the mode
  Real truncation = 0;               ///< entries below this are dropped (counted as failure)

  Index num_modes() const { return static_cast<Index>(modes.size()); }
  Index num_states() const { return grid.size() * num_modes(); }
  Index state_index(Index mode, Index cell) const { return mode * grid.size() + cell; }
  Index mode_of(Index state) const { return state / grid.size(); }
  Index cell_of_state(Index state) const { return state % grid.size(); }
  /// Throws ModelError on inconsistent dimensions, periodic axes with non-separable noise, or
  /// a truncation outside [0, 1).
  void validate() const;
  /// Probabilities P_{q->q'}(x, u) for all q' (including staying), written to `out`
  /// (size num_modes()). Throws ModelError if any is outside [0, 1] or they exceed 1 in sum.
  void switching_probabilities(Index mode, const Real* x, const Real* u, Real* out) const;
  /// Bounds of the switching probabilities over the box lo <= x <= hi for input u: out_lo[q'] <=
  /// P_{q->q'}(x, u) <= out_hi[q'] for every x in the box (constants exactly, expressions by
  /// Expression::bounds, staying as 1 - the others), clamped to [0, 1] and rounded outward.
  /// Throws UnsupportedError if an expression cannot be bounded over the box.
  void switching_bounds(Index mode, const Real* lo, const Real* hi, const Real* u, Real* out_lo,
                        Real* out_hi) const;
  /// Maps a continuous point through the boundaries: saturate clamps to the axis bounds,
  /// periodic wraps; returns false if an absorbing axis is left.
  bool apply_boundaries(Real* x) const;
  /// Cell of a point that apply_boundaries() accepted (saturating axes clamp the cell index).
  Index locate(const Real* x) const;
};

struct KernelBuildReport {
  Real truncation = 0;
  Real max_row_dropped = 0;  ///< largest mass one row lost to the truncation
  Real total_dropped = 0;    ///< sum over rows of the mass lost to truncation
  Index dropped_entries = 0;
  Real max_row_absorbed = 0;  ///< largest mass one row lost across absorbing boundaries
  /// Largest bound on one row's numerical integration error (sum over its entries; correlated
  /// Gaussian noise only, see noise.h: the other noises are integrated in closed form).
  Real max_row_integration_error = 0;
  double seconds = 0;
};

struct GridKernel {
  std::shared_ptr<const TransitionKernel> kernel;
  KernelBuildReport report;
};

struct NonzeroEstimate;

/// Builds the abstraction. `progress(fraction)` is called now and then if given. Rows are
/// computed on `threads` threads (0: all, or one for fewer than 2^17 rows per thread, where the
/// hand-off costs more than the rows); the kernel, the report and any error are the same for
/// every thread count. `estimate`, if given, is estimate_nonzeros(model) computed already: it
/// sizes the arrays and picks the threads, and is otherwise computed here (for the camera
/// kernel, 1.1 ms of a 5.5 ms build).
GridKernel build_grid_kernel(const GridModel& model,
                             const std::function<void(double)>& progress = {}, int threads = 0,
                             const NonzeroEstimate* estimate = nullptr);

/// The kernel's size before building it (for `reach check` and the memory guard).
struct NonzeroEstimate {
  double nonzeros = 0;            ///< estimated entries of the whole kernel
  double rows = 0;                ///< #states x #actions
  bool exact = false;             ///< every row was counted (small models)
  bool upper_bound_only = false;  ///< some rows counted as the cells visited (correlated noise)
  /// The kernel is factored (model/factored_kernel.h, "kernel" in a spec): nothing is stored
  /// per nonzero; its tables and workspace take `factored_bytes`.
  bool factored = false;
  double factored_bytes = 0;
  /// Estimated seconds of one sweep, each way (0 where that way is not possible).
  double sparse_sweep_seconds = 0;
  double factored_sweep_seconds = 0;
};
/// Counts the entries of a seeded sample of 4096 rows computed as the builder computes them
/// (every row when there are fewer) and scales the mean up, with a 10% margin; see
/// tests/build/test_memory_estimate.cpp for how close it comes.
NonzeroEstimate estimate_nonzeros(const GridModel& model);

}  // namespace reach
