// SPDX-License-Identifier: Apache-2.0
// Kernel rows of a grid model with correlated Gaussian noise (internal to grid_model.cpp).
//
// The mean is first snapped to 2^-40 of a cell on each axis, so that rows whose means differ by
// whole cells see identical cell edges relative to their means and share one computed pattern
// (a cache keyed by the fractional offsets and the clipping at the grid's edges). The snap moves
// the mean by at most 2^-41 h_j; its effect on the row, the total-variation distance
// ||L^-1 delta|| / sqrt(2 pi) between the two normals, is added to the row's error.
//
//   d = 2   cell probabilities from the corner values P(X > x_i, Y > y_j) (Genz's bivariate
//           algorithm), each corner shared by the cells around it; per column only the cells
//           within 9 conditional standard deviations of the regression line are evaluated
//           (the mass outside is below 2 Phi(-9) = 2.3e-19 of the column's).
//   d >= 3  one box probability per cell (noise.h), skipping cells whose smallest marginal
//           interval probability, a bound on the cell's, is below the truncation threshold
//           (that bound is counted as dropped).
// As for separable noise, cells beyond 9 marginal standard deviations of the mean are not visited.
#pragma once

#include <map>
#include <utility>
#include <vector>

#include "reach/model/grid_model.h"
#include "reach/model/noise.h"

namespace reach::detail {

class CorrelatedRows {
 public:
  using Entry = std::pair<Index, Real>;

  CorrelatedRows(const Grid& grid, const std::vector<Boundary>& boundaries,
                 const CorrelatedGaussianNoise& noise);

  /// Fills `out` with the row's (cell, p), sorted by cell, p >= threshold; adds the mass of the
  /// cells below the threshold to `dropped` and `dropped_entries`, and the row's numerical error
  /// bound to `error`.
  void compute(const Real* mean, Real threshold, std::vector<Entry>& out, Real& dropped,
               Index& dropped_entries, Real& error);

  /// The number of cells compute() would evaluate for this mean (an upper bound on the row's
  /// entries, for the nonzero estimate).
  double candidate_cells(const Real* mean);

 private:
  struct AxisWindow {
    Index base = 0;   // cell holding the snapped mean (may lie outside the grid)
    Real offset = 0;  // snapped fractional position of the mean in that cell, in [0, 1)
    Index first = 0;  // clipped window of cells, absolute
    Index last = -1;  // (last < first: all mass leaves the grid)
    bool open_lo = false, open_hi = false;  // saturating edge cells extend to -+infinity
  };
  struct Pattern {
    std::vector<std::pair<Index, Real>> entries;  // (cell relative to the base cell, p)
    Real dropped = 0, error = 0;
    Index dropped_entries = 0;
  };

  bool window(const Real* mean, std::vector<AxisWindow>& w, Real& shift_error) const;
  // Lower and upper cell edge of absolute cell i on axis j, relative to the snapped mean.
  Real edge(Index j, const AxisWindow& w, Index i) const;
  void compute_pattern(const std::vector<AxisWindow>& w, Real threshold, Pattern& p);
  void bivariate(const std::vector<AxisWindow>& w, Real threshold, Pattern& p);
  void general(const std::vector<AxisWindow>& w, Real threshold, Pattern& p);

  const Grid& grid_;
  const std::vector<Boundary>& boundaries_;
  const CorrelatedGaussianNoise& noise_;
  std::vector<Real> sigma_;
  std::map<std::vector<long long>, Pattern> cache_;
  std::size_t cached_entries_ = 0;
  std::vector<AxisWindow> w_;
  Pattern scratch_;
  std::vector<Real> left_, right_;  // corner values on two x-lines (d = 2)
};

}  // namespace reach::detail
