// SPDX-License-Identifier: Apache-2.0
// The layout of an axis-by-axis contraction of a product-form grid kernel: the factored kernel
// (model/factored_kernel.h) contracts the exact factors this way, the interval abstraction
// (bounds/interval_abstraction.h) its interval factors, and a plugin's own product-form operator
// may too.
//
// Axes are contracted one at a time in a given order. Step t contracts axis order[t]: its input
// tensor is indexed by (parent: the source axes met before, ascending; the axis's successor
// cell; the successor cells of the axes still to come, in contraction order), C order; its
// output by (src: parent's axes and the axis's dependencies, ascending; the axes still to come).
// A factor row of step t is one combination of the cells of the axes f_axis depends on
// (Dynamics::depends_on), C order over those axes.
#pragma once

#include <span>
#include <vector>

#include "reach/core/types.h"
#include "reach/model/dynamics.h"
#include "reach/space/grid.h"

namespace reach {

struct ContractionStep {
  Index axis = 0;                    ///< the axis contracted
  Index cells = 0;                   ///< its cells (the input's middle index)
  std::vector<Index> deps;           ///< state axes f_axis depends on, ascending
  std::vector<Index> src;            ///< source axes after this step, ascending
  std::vector<Index> src_dims;       ///< their cell counts
  std::vector<Index> parent_stride;  ///< per src axis: stride into the parent flat (0: not in it)
  std::vector<Index> row_stride;     ///< per src axis: stride into the factor rows (0: not a dep)
  Index parent_size = 1, src_size = 1, rem_size = 1, rows = 1;
};

/// The steps contracting the grid's axes in `order` (a permutation of 0..d-1) for dynamics f.
std::vector<ContractionStep> contraction_layout(const Grid& grid, const Dynamics& f,
                                                std::span<const Index> order);

/// Per grid axis: its stride into the flat index of the last step's source (0 for an axis no
/// component depends on).
std::vector<Index> final_strides(const ContractionStep& last, Index dimension);

/// out[c] = in[the flat of c's source coordinates] for every cell c: the last step's result
/// spread over the cells when the dynamics ignore some axes entirely.
void broadcast_to_cells(const Grid& grid, const std::vector<Index>& final_stride, const Real* in,
                        Real* out);

/// The source entries s of a step walked in order, with the parent entry and the factor row
/// each reads (the last src axis moves fastest).
class StepOdometer {
 public:
  /// At source entry s.
  StepOdometer(const ContractionStep& step, Index s);
  Index parent() const { return parent_; }
  Index row() const { return row_; }
  /// To source entry s + 1.
  void advance() {
    for (Index k = static_cast<Index>(step_.src.size()); k-- > 0;) {
      const auto ku = static_cast<std::size_t>(k);
      parent_ += step_.parent_stride[ku];
      row_ += step_.row_stride[ku];
      if (++idx_[k] < step_.src_dims[ku]) return;
      parent_ -= step_.parent_stride[ku] * step_.src_dims[ku];
      row_ -= step_.row_stride[ku] * step_.src_dims[ku];
      idx_[k] = 0;
    }
  }

 private:
  const ContractionStep& step_;
  Index idx_[16] = {};
  Index parent_ = 0, row_ = 0;
};

}  // namespace reach
