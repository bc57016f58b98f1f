// SPDX-License-Identifier: Apache-2.0
// The plain interval MDP of an interval abstraction, with explicit interval rows: the
// reference the product form is tested against (docs/bounds.md, "Product form and plain
// IMDP"), and an alternative for small grids ("abstraction": "plain").
//
// Row (x, a) lists every successor (q', c') with P in [w_lo prod_i lo_i, w_hi prod_i hi_i]
// (the switching bounds times the axes' factor ends), the sink (leaving the grid) with
// [1 - prod_i (1 - out_lo_i), 1 - prod_i (1 - out_hi_i)], and the unlisted cells with mass at
// most sum_i rest_i, each end rounded outward. The O-maximisation sorts each row's values. The
// product form's set of distributions lies inside this one, so its bounds are never wider.
#pragma once

#include <memory>
#include <vector>

#include "reach/bounds/interval_abstraction.h"

namespace reach {

class PlainIntervals final : public std::enable_shared_from_this<PlainIntervals> {
 public:
  /// Bytes the explicit rows of `abstraction` would take (an estimate from its factors).
  static double estimate_bytes(const IntervalAbstraction& abstraction);
  /// Multiplies the rows out. Throws ModelError (with the estimate) above `memory_limit_bytes`
  /// (0: 90% of the memory available).
  static std::shared_ptr<const PlainIntervals> build(const IntervalAbstraction& abstraction,
                                                     double memory_limit_bytes = 0);
  std::shared_ptr<const KernelOperator> view(BoundSide side) const;

  Index num_states() const { return num_states_; }
  Index num_actions() const { return num_actions_; }
  double bytes() const;
  /// The bound of row r = x * num_actions() + a against v; `scratch` holds the row's order.
  Real expectation(BoundSide side, Index r, const Real* v,
                   std::vector<std::int32_t>& scratch) const;

  // The rows (CSR, row r = x * num_actions() + a).
  std::vector<std::size_t> start;
  std::vector<StateId> column;
  std::vector<Real> lo, hi;
  std::vector<Real> sink_lo, sink_hi, rest, margin;

 private:
  PlainIntervals() = default;
  Index num_states_ = 0, num_actions_ = 0;
};

}  // namespace reach
