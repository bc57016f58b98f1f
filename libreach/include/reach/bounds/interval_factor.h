// SPDX-License-Identifier: Apache-2.0
// The per-axis factor of the interval abstraction (docs/bounds.md, "Factors"): for a grid axis,
// its boundary, a separable noise and a range of means [m_lo, m_hi] (the dynamics bounded over
// a source cell), an interval [lo, hi] for the probability of each successor cell that holds
// P(m + w in cell) for every mean in the range.
//
//   Gaussian and uniform noise: a cell's probability is unimodal in the mean (it rises while
//     the cell's nearer edge is the one closer to the mode, then falls), so its minimum over
//     the range is at an end and its maximum at an end or at the mean that centres the cell on
//     the noise's mode. Open edge cells of a saturating axis are monotone (extremes at the
//     ends). A periodic cell sums its images: the sum of the images' bounds. No noise on an
//     axis (sigma 0, a zero-width uniform): 0/1 by whether the range of means lies in the cell.
//   Discrete noise (1-D grids only): point j contributes p_j to `lo` of the cell holding the
//     whole shifted range m + w_j, and to `hi` of every cell the shifted range meets.
//   ProductNoise: its interval_probability_bounds.
//
// Besides the cells listed, `out` bounds the probability of leaving an absorbing axis and `rest`
// the mass of all the cells not listed: the noise's tail beyond its support
// (separable_tail_mass) plus the upper bounds of cells dropped by the truncation. Every end is
// then widened by kFactorMargin and clamped to [0, 1], to cover the rounding of the normal CDF
// differences (tests/bounds/test_interval_factor.cpp measures that rounding).
#pragma once

#include <vector>

#include "reach/core/types.h"
#include "reach/model/grid_model.h"

namespace reach {

/// Absolute widening of each factor end (the CDF differences err by less than 1e-15).
inline constexpr Real kFactorMargin = 4e-15;

struct IntervalFactor {
  Index first = 0;           ///< the first cell listed
  std::vector<Real> lo, hi;  ///< cells first, first + 1, ... (fewer than the axis's cells)
  Real out_lo = 0, out_hi = 0;
  Real rest = 0;
  Index size() const { return static_cast<Index>(lo.size()); }
  /// Sum of the lower ends (cells and out): the mass the adversary does not place.
  Real lower_mass() const;
  /// Sum of the upper ends (cells, out and rest).
  Real upper_mass() const;
};

/// Half-width of `noise`'s support on `axis`, for the tables' bands: separable_support, and for
/// discrete noise (which separable_support does not take) the largest |point| on that axis.
Real interval_support(const Noise& noise, Index axis);

/// Why `noise` on `axis` has no interval factor ("" if it has): correlated Gaussian noise,
/// discrete noise on a grid of more than one axis, a ProductNoise without
/// interval_probability_bounds.
std::string explain_no_interval_factor(const Noise& noise, Index axis, Index grid_dimension);

/// The factor of axis `axis` for means in [m_lo, m_hi] (m_lo <= m_hi, finite), cells whose upper
/// end is below `truncation` dropped into `rest`. Throws UnsupportedError where
/// explain_no_interval_factor is not empty.
void interval_factor(const Axis& ax, Boundary boundary, const Noise& noise, Index axis, Real m_lo,
                     Real m_hi, Real truncation, IntervalFactor& out);

}  // namespace reach
