// SPDX-License-Identifier: Apache-2.0
// A uniform lattice over a box: the product of Axis objects, flattened in C order
// (last axis fastest, see ProductSpace). Maps linear index <-> multi-index <-> cell center, and
// continuous points to cells (or "outside").
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "reach/core/types.h"
#include "reach/space/axis.h"
#include "reach/space/product_space.h"

namespace reach {

class Grid {
 public:
  Grid() = default;
  /// Throws ModelError on zero axes, duplicate axis names, or more than kMaxStates cells.
  explicit Grid(std::vector<Axis> axes);

  Index dimension() const { return static_cast<Index>(axes_.size()); }
  Index size() const { return layout_.size(); }
  const std::vector<Axis>& axes() const { return axes_; }
  const Axis& axis(Index j) const { return axes_[static_cast<std::size_t>(j)]; }
  /// Position of the axis called `name`, if any.
  std::optional<Index> axis_index(const std::string& name) const;
  const ProductSpace& layout() const { return layout_; }

  Index flat(std::span<const Index> multi) const { return layout_.flat(multi); }
  std::vector<Index> multi_index(Index flat_index) const { return layout_.unflat(flat_index); }
  /// Cell center of flat index i, written to `point` (size dimension()).
  void center(Index flat_index, std::span<Real> point) const;
  std::vector<Real> center(Index flat_index) const;
  /// Flat index of the cell containing `point`, or nullopt if any coordinate is outside.
  std::optional<Index> cell_of(std::span<const Real> point) const;
  /// Multilinear interpolation of per-cell `values` (one per cell, flat order) at `point`,
  /// between cell centers; coordinates outside the centers' range are clamped to it.
  Real interpolate(std::span<const Real> values, std::span<const Real> point) const;

 private:
  std::vector<Axis> axes_;
  ProductSpace layout_;
};

}  // namespace reach
