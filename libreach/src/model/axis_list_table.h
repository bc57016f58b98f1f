// SPDX-License-Identifier: Apache-2.0
// Every per-axis list a grid kernel's rows need, computed up front when each axis's mean depends
// on few state axes (Dynamics::depends_on): the camera model's pan mean depends on the pan cell
// and the action only, so its 21 060 rows need 61 x 9 pan lists. A row then finds its lists by
// indexing arrays, where the AxisDistributionCache hashes every row's means.
//
// The lists are those the rows would compute: for axis j the mean f_j(x, u) is evaluated at a
// point whose coordinates f_j depends on are the row's cell center and the others the first
// cell's center. With AffineDynamics the coefficients of the others are exactly 0, so the sum
// is the same to the last bit; expressions do not read the variables they do not use.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "axis_distribution.h"
#include "reach/model/grid_model.h"

namespace reach::detail {

class AxisListTable {
 public:
  /// The tables of `mode`, or nullopt when they would hold more than `max_lists` lists, its
  /// noise is not separable, or a mean is not finite (the row-by-row path reports which).
  static std::optional<AxisListTable> build(const GridModel& model, Index mode, double max_lists);
  /// The most lists build_grid_kernel builds tables for: a quarter of the mode's rows, so that
  /// each list serves four rows on average (otherwise the cache is as good and costs less).
  static double list_limit(const GridModel& model) {
    return 0.25 * static_cast<double>(model.grid.size()) *
           static_cast<double>(model.actions.size());
  }

  /// The per-axis indices of flat cell `cell` (C order), written to `out` (dimension() entries).
  static void cell_indices(const Grid& grid, Index cell, Index* out) {
    for (Index j = 0; j < grid.dimension(); ++j)
      out[j] = cell / grid.layout().stride(j) % grid.axis(j).size();
  }
  /// Every axis's list for action a at the cell with per-axis indices `cell`, into `out`.
  void lists(ActionId a, const Index* cell, std::span<const Entry>* out) const {
    for (std::size_t j = 0; j < axes_.size(); ++j)
      out[j] = list(static_cast<Index>(j), a, cell);
  }
  /// The list of axis j for action a at the cell with per-axis indices `cell`.
  std::span<const Entry> list(Index j, ActionId a, const Index* cell) const {
    const Axis& t = axes_[static_cast<std::size_t>(j)];
    std::size_t at = t.first_list + static_cast<std::size_t>(a) * t.combinations;
    for (std::size_t k = 0; k < t.deps.size(); ++k)
      at += static_cast<std::size_t>(cell[t.deps[k]] * t.dep_stride[k]);
    return {entries_.data() + start_[at], entries_.data() + start_[at + 1]};
  }

 private:
  struct Axis {
    std::vector<Index> deps, dep_stride;  // the state axes f_j depends on, C-order strides
    std::size_t combinations = 1, first_list = 0;
  };
  std::vector<Axis> axes_;
  std::vector<std::size_t> start_;  // list i is entries_[start_[i], start_[i + 1])
  std::vector<Entry> entries_;
};

}  // namespace reach::detail
