// SPDX-License-Identifier: Apache-2.0
// Internal to estimate_nonzeros: rows too wide to count by evaluating them (issue 30: a 1-D grid
// of 10^6 cells with noise spanning most of it was refused only after 17 s and 700 MB of cached
// rows; 10^8 cells ran out of memory). Their cells are bounded from the noise's shape instead.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include "reach/model/grid_model.h"

namespace reach::detail {

/// Above this many cells a row spans within its noise's support (summed over axes), counting
/// by evaluation is too slow: 64 sampled rows of 10^6 cells are 10^8 normal CDFs.
inline constexpr double kWideRowCells = 1 << 16;

/// Cells axis i of a row with separable noise spans at most (the support, both ends partly).
inline double axis_band(const GridModel& model, const Noise& noise, Index i) {
  const Axis& ax = model.grid.axis(i);
  return std::min(static_cast<double>(ax.size()), 2 * separable_support(noise, i) / ax.step() + 2);
}

/// Whether the rows of a mode's separable noise are wide (see kWideRowCells).
inline bool has_wide_rows(const GridModel& model, const Noise& noise) {
  if (!noise_is_separable(noise)) return false;
  double cells = 0;
  for (Index i = 0; i < model.grid.dimension(); ++i)
    cells += axis_band(model, noise, i);
  return cells > kWideRowCells;
}

/// How far from the mean axis i keeps cells: where a Gaussian cell's mass h phi(x / s) / s
/// falls below the truncation (plus a cell), else the noise's support.
inline Real kept_radius(const GridModel& model, const Noise& noise, Index i) {
  const Real support = separable_support(noise, i);
  const auto* g = std::get_if<GaussianNoise>(&noise);
  const Real t = model.truncation, h = model.grid.axis(i).step();
  if (g == nullptr || t <= 0 || g->sigma(i) <= 0) return support;
  const Real s = g->sigma(i);
  const Real ratio = h / (s * t * std::sqrt(2 * std::numbers::pi));
  const Real x = ratio > 1 ? s * std::sqrt(2 * std::log(ratio)) : 0;
  return std::min(support, x + h);
}

/// An upper bound of the entries the builder keeps in the row of mean m: per axis the cells
/// within kept_radius of m on the grid (every factor of a kept product is at least the
/// truncation), multiplied. O(dimension): nothing is evaluated.
inline double wide_row_bound(const GridModel& model, const Noise& noise, const Real* m) {
  double cells = 1;
  for (Index i = 0; i < model.grid.dimension(); ++i) {
    const Axis& ax = model.grid.axis(i);
    const double n = static_cast<double>(ax.size()), h = ax.step(), lo = ax.domain_lo();
    const double r = kept_radius(model, noise, i);
    const Boundary b = model.boundaries[static_cast<std::size_t>(i)];
    if (b == Boundary::Periodic) {
      cells *= std::min(n, 2 * r / h + 2);
      continue;
    }
    double first = std::floor((m[i] - r - lo) / h), last = std::floor((m[i] + r - lo) / h);
    if (b == Boundary::Saturate) {  // the mass beyond an edge lands on the edge's cell
      first = std::clamp(first, 0.0, n - 1);
      last = std::clamp(last, 0.0, n - 1);
    }
    first = std::max(first, 0.0);
    last = std::min(last, n - 1);
    cells *= std::max(0.0, last - first + 1);
  }
  return cells;
}

}  // namespace reach::detail
