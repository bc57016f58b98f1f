// SPDX-License-Identifier: Apache-2.0
#include "reach/model/contraction_layout.h"

#include "reach/core/error.h"

namespace reach {

std::vector<ContractionStep> contraction_layout(const Grid& grid, const Dynamics& f,
                                                std::span<const Index> order) {
  const Index d = grid.dimension();
  REACH_THROW_UNLESS(d <= 16, ModelError, "a contraction supports at most 16 axes");
  std::vector<ContractionStep> out;
  std::vector<bool> in_src(static_cast<std::size_t>(d), false);
  for (std::size_t t = 0; t < order.size(); ++t) {
    ContractionStep L;
    L.axis = order[t];
    L.cells = grid.axis(L.axis).size();
    const std::vector<bool> prev = in_src;
    for (Index j = 0; j < d; ++j)
      if (f.depends_on(L.axis, j)) {
        L.deps.push_back(j);
        in_src[static_cast<std::size_t>(j)] = true;
      }
    // Strides: the parent flat and the factor-row flat are C order over their own axes.
    Index ps = 1, rs = 1;
    std::vector<Index> pstride(static_cast<std::size_t>(d), 0), rstride(pstride);
    for (Index j = d; j-- > 0;) {
      if (prev[static_cast<std::size_t>(j)]) {
        pstride[static_cast<std::size_t>(j)] = ps;
        ps *= grid.axis(j).size();
      }
      if (f.depends_on(L.axis, j)) {
        rstride[static_cast<std::size_t>(j)] = rs;
        rs *= grid.axis(j).size();
      }
    }
    L.parent_size = ps;
    L.rows = rs;
    for (Index j = 0; j < d; ++j)
      if (in_src[static_cast<std::size_t>(j)]) {
        L.src.push_back(j);
        L.src_dims.push_back(grid.axis(j).size());
        L.parent_stride.push_back(pstride[static_cast<std::size_t>(j)]);
        L.row_stride.push_back(rstride[static_cast<std::size_t>(j)]);
        L.src_size *= grid.axis(j).size();
      }
    for (std::size_t k = t + 1; k < order.size(); ++k)
      L.rem_size *= grid.axis(order[k]).size();
    out.push_back(std::move(L));
  }
  return out;
}

std::vector<Index> final_strides(const ContractionStep& last, Index dimension) {
  std::vector<Index> stride(static_cast<std::size_t>(dimension), 0);
  Index s = 1;
  for (std::size_t k = last.src.size(); k-- > 0;) {
    stride[static_cast<std::size_t>(last.src[k])] = s;
    s *= last.src_dims[k];
  }
  return stride;
}

void broadcast_to_cells(const Grid& grid, const std::vector<Index>& final_stride, const Real* in,
                        Real* out) {
  const Index d = grid.dimension();
  for (Index c = 0; c < grid.size(); ++c) {
    Index rest = c, at = 0;
    for (Index j = d; j-- > 0;) {
      at += (rest % grid.axis(j).size()) * final_stride[static_cast<std::size_t>(j)];
      rest /= grid.axis(j).size();
    }
    out[c] = in[at];
  }
}

StepOdometer::StepOdometer(const ContractionStep& step, Index s) : step_(step) {
  Index rest = s;
  for (Index k = static_cast<Index>(step.src.size()); k-- > 0;) {
    const auto ku = static_cast<std::size_t>(k);
    idx_[k] = rest % step.src_dims[ku];
    rest /= step.src_dims[ku];
    parent_ += idx_[k] * step.parent_stride[ku];
    row_ += idx_[k] * step.row_stride[ku];
  }
}

}  // namespace reach
