// SPDX-License-Identifier: Apache-2.0
// One axis of a uniform grid: n cells of equal width `step`, cell i centered at
// first_center + i * step and covering [center - step/2, center + step/2).
//
// Two ways to lay an axis over [lo, hi]:
//   Axis::cells(name, lo, hi, n)      n cells that tile [lo, hi] exactly (centers at lo + (i+1/2)h)
//   Axis::nodes(name, lo, hi, step)   nodes lo, lo + step, ... <= hi (the paper's camera grid,
//                                     "discretized by 0.0262 rad"); node i owns the cell of
//                                     width `step` around it, so the covered domain extends
//                                     step/2 beyond the outer nodes.
#pragma once

#include <string>

#include "reach/core/types.h"

namespace reach {

class Axis {
 public:
  /// n cells tiling [lo, hi]. Throws ModelError unless lo < hi, n >= 1, hi - lo is finite and
  /// neighbouring cell centres are distinct doubles.
  static Axis cells(std::string name, Real lo, Real hi, Index n);
  /// Nodes lo + i*step for i = 0.. while <= hi (+1e-9 step). Throws unless lo <= hi, step > 0.
  static Axis nodes(std::string name, Real lo, Real hi, Real step);

  const std::string& name() const { return name_; }
  Index size() const { return n_; }
  Real step() const { return step_; }
  /// Center of cell i (no range check).
  Real center(Index i) const { return first_center_ + static_cast<Real>(i) * step_; }
  /// Lower and upper edge of the union of all cells.
  Real domain_lo() const { return first_center_ - 0.5 * step_; }
  Real domain_hi() const { return first_center_ + (static_cast<Real>(n_) - 0.5) * step_; }
  /// Cell containing x, or -1 if x lies outside [domain_lo, domain_hi). The upper edge
  /// belongs to the last cell so that a closed box [lo, hi] maps entirely inside.
  Index cell_of(Real x) const;
  /// The bounds as given ([lo, hi] of cells() or nodes()): the physical range of the variable,
  /// used to clamp a saturating axis. For nodes() the cells may end short of hi or past it.
  Real bound_lo() const { return bound_lo_; }
  Real bound_hi() const { return bound_hi_; }

 private:
  Axis(std::string name, Real first_center, Real step, Index n, Real bound_lo, Real bound_hi);
  /// `a`, unless its edges are not finite or neighbouring centres coincide (ModelError).
  static Axis checked(Axis a);

  std::string name_;
  Real first_center_;
  Real step_;
  Index n_;
  Real bound_lo_;
  Real bound_hi_;
};

}  // namespace reach
