// SPDX-License-Identifier: Apache-2.0
// The interval abstraction of a grid model, in product form and matrix-free (docs/bounds.md).
//
// The grid model's cells are regions. From a state (q, c) under action a, the continuous system
// moves to y = f_q(x, u_a) + w for some x in the cell c; the abstraction does not know which x,
// so each successor cell gets the interval of its probability over all x in c. With noise
// independent across axes the probability of a successor cell is a product of per-axis factors,
// and so are the intervals: axis i's factor interval comes from the range of f_{q,i} over the
// cell (Dynamics::bounds) and the exact cell-integrated noise (bounds/interval_factor.h).
// Leaving an absorbing axis leads to a sink of value 0; mode switching probabilities are
// bounded over the cell the same way (GridModel::switching_bounds).
//
// Two KernelOperator views (model/kernel_operator.h) solve with the ordinary backward recursion:
//   lower  H_lo(x, a, V) = min over the interval set of sum_y P(y) V(y)   (the adversary)
//   upper  H_hi(x, a, V) = max over it
// The optimum over each axis's interval set is found by the O-maximisation of Givan et al.
// (sort the values, give every cell its lower end, then the remaining mass to the lowest values
// for min, the highest for max), axis by axis (Mathiesen, Haesaert, Laurenti 2025: orthogonally
// decoupled IMDPs): the adversary of axis i may pick its distribution knowing the successors on
// the axes contracted before, a relaxation of the product set, so the result is sound and never
// wider than the plain IMDP with intervals prod lo, prod hi (bounds/plain_intervals.h).
// The axes are contracted in the order of least work (intermediate tensors are indexed by the
// source axes met so far, as the factored kernel's). Nothing is stored per state: the tables
// hold one factor row per action and combination of the cells an axis's dynamics depend on.
//
// Floating point: factor ends are widened by kFactorMargin; each O-maximisation's result is
// widened by its own a-priori rounding bound (the row margin); stages by 2^-50. The views report
// the largest margins (IntervalReport).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "reach/bounds/interval_factor.h"
#include "reach/model/grid_model.h"
#include "reach/model/kernel_operator.h"

namespace reach {

namespace detail {
struct IntervalModeTables;
}

/// Which bound a view computes.
enum class BoundSide { Lower, Upper };

struct IntervalOptions {
  /// Factor cells whose upper end is below this are dropped (their mass bounded in `rest`,
  /// valued 0 for the lower bound and 1 for the upper one): sound, and wider.
  Real truncation = 0;
  /// Threads for building the tables and for the sweeps' setup (0: all).
  int threads = 0;
  /// The order in which axes are contracted (a permutation); empty: the cheapest.
  std::vector<Index> order;
};

struct IntervalReport {
  double seconds = 0;      ///< building the tables
  double table_bytes = 0;  ///< the per-axis factor tables and switch bounds
  std::vector<Index> order;
  double walks_per_sweep = 0;  ///< O-maximisations of one sweep (every action once)
  Real largest_rest = 0;       ///< largest tail-and-truncation mass of one factor row
  Real factor_margin = kFactorMargin;
  Real largest_row_margin = 0;  ///< largest widening of one O-maximisation (all levels summed)
  Real truncation = 0;
};

class IntervalAbstraction final : public std::enable_shared_from_this<IntervalAbstraction> {
 public:
  /// Why the model has no interval abstraction ("" if it has): noise that is not independent
  /// across axes, dynamics or switching probabilities that cannot bound themselves.
  static std::string explain_unsupported(const GridModel& model);
  /// Bytes of the tables, estimated from the model.
  static double estimate_bytes(const GridModel& model);
  /// Builds the tables. Throws UnsupportedError where explain_unsupported() is not empty, and
  /// ModelError for dynamics with non-finite bounds (naming the cell and the action).
  static std::shared_ptr<const IntervalAbstraction> build(GridModel model,
                                                          IntervalOptions options = {});
  ~IntervalAbstraction();
  IntervalAbstraction(const IntervalAbstraction&) = delete;
  IntervalAbstraction& operator=(const IntervalAbstraction&) = delete;

  /// The operator of one bound (sharing these tables).
  std::shared_ptr<const KernelOperator> view(BoundSide side) const;
  const GridModel& model() const { return model_; }
  const IntervalReport& report() const { return report_; }

  /// The factor of `axis` for the row of state `state` under `action` (for tests and the plain
  /// IMDP): its listed cells, out and rest.
  IntervalFactor factor(Index state, ActionId action, Index axis) const;
  /// The switching bounds of `state` under `action` into lo and hi (num_modes() entries; the
  /// staying mode 1 and the others 0 when no switch leaves the state's mode).
  void switch_bounds(Index state, ActionId action, Real* lo, Real* hi) const;

  /// One bound's expectation for every state: out[x] = H_side(x, a, v) (v and out have
  /// num_states() entries; `work` from the view's make_workspace()).
  void expectation(BoundSide side, ActionId a, const Real* v, Real* out, OperatorWorkspace* work,
                   int threads) const;
  std::unique_ptr<OperatorWorkspace> make_workspace() const;

 private:
  IntervalAbstraction(GridModel model, IntervalOptions options);
  class Workspace;
  void build_mode(Index q);
  void build_level(detail::IntervalModeTables& t, Index q, std::size_t level);
  void spatial(const detail::IntervalModeTables& t, BoundSide side, ActionId a, const Real* v,
               Real* out, Workspace& work, int threads) const;

  GridModel model_;
  IntervalOptions options_;
  IntervalReport report_;
  std::vector<std::unique_ptr<detail::IntervalModeTables>> modes_;
};

}  // namespace reach
