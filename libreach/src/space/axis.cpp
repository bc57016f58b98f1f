// SPDX-License-Identifier: Apache-2.0
#include "reach/space/axis.h"

#include <cmath>
#include <utility>

#include "reach/core/error.h"

namespace reach {

Axis::Axis(std::string name, Real first_center, Real step, Index n, Real bound_lo, Real bound_hi)
    : name_(std::move(name)),
      first_center_(first_center),
      step_(step),
      n_(n),
      bound_lo_(bound_lo),
      bound_hi_(bound_hi) {}

// Cells that doubles can tell apart: finite edges, and neighbouring centres that differ (the
// step rounds away against the ends' magnitude: 100 cells over [1, 1 + 4e-16]). The centres grow
// with i, so the first and the last pair are where they would first coincide.
Axis Axis::checked(Axis a) {
  REACH_THROW_UNLESS(
      std::isfinite(a.domain_lo()) && std::isfinite(a.domain_hi()) && std::isfinite(a.step_) &&
          a.step_ > 0,
      ModelError,
      "axis '" << a.name_ << "': cells of width " << a.step_ << " do not have finite edges");
  const bool distinct =
      a.n_ < 2 || (a.center(1) > a.center(0) && a.center(a.n_ - 1) > a.center(a.n_ - 2));
  REACH_THROW_UNLESS(distinct, ModelError,
                     "axis '" << a.name_ << "': neighbouring cell centres are the same double ("
                              << a.n_ << " cells of width " << a.step_ << " at "
                              << a.center(a.n_ - 1) << "): use fewer cells or a wider range");
  return a;
}

Axis Axis::cells(std::string name, Real lo, Real hi, Index n) {
  REACH_THROW_UNLESS(
      std::isfinite(lo) && std::isfinite(hi) && lo < hi, ModelError,
      "axis '" << name << "': bounds must satisfy lo < hi, got lo = " << lo << ", hi = " << hi);
  REACH_THROW_UNLESS(
      n >= 1 && n <= kMaxStates, ModelError,
      "axis '" << name << "': number of cells must be in [1, " << kMaxStates << "], got " << n);
  REACH_THROW_UNLESS(std::isfinite(hi - lo), ModelError,
                     "axis '" << name << "': the width hi - lo is not a finite double (lo = " << lo
                              << ", hi = " << hi << ")");
  Real h = (hi - lo) / static_cast<Real>(n);
  return checked(Axis(std::move(name), lo + 0.5 * h, h, n, lo, hi));
}

Axis Axis::nodes(std::string name, Real lo, Real hi, Real step) {
  REACH_THROW_UNLESS(
      std::isfinite(lo) && std::isfinite(hi) && lo <= hi, ModelError,
      "axis '" << name << "': bounds must satisfy lo <= hi, got lo = " << lo << ", hi = " << hi);
  REACH_THROW_UNLESS(std::isfinite(step) && step > 0, ModelError,
                     "axis '" << name << "': step must be > 0, got " << step);
  REACH_THROW_UNLESS(std::isfinite(hi - lo), ModelError,
                     "axis '" << name << "': the width hi - lo is not a finite double (lo = " << lo
                              << ", hi = " << hi << ")");
  // The 1e-9 relative slack keeps a node that lands on hi up to rounding (e.g. 0..1 by 0.1).
  Real count = std::floor((hi - lo) / step + 1e-9) + 1;
  REACH_THROW_UNLESS(count <= static_cast<Real>(kMaxStates), ModelError,
                     "axis '" << name << "': a step of " << step << " over [" << lo << ", " << hi
                              << "] gives " << count << " nodes, more than the limit "
                              << kMaxStates);
  return checked(Axis(std::move(name), lo, step, static_cast<Index>(count), lo, hi));
}

Index Axis::cell_of(Real x) const {
  if (!(x >= domain_lo() && x <= domain_hi())) return -1;  // also rejects NaN
  auto i = static_cast<Index>(std::floor((x - domain_lo()) / step_));
  return i >= n_ ? n_ - 1 : (i < 0 ? 0 : i);
}

}  // namespace reach
