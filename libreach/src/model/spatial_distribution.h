// SPDX-License-Identifier: Apache-2.0
// One row of a grid kernel: the distribution over grid cells of y = m + w for a mean m and the
// mode's noise (sorted by cell, merged, truncated), as build_grid_kernel and estimate_nonzeros
// compute it. Separable noise multiplies per-axis lists (axis_distribution.h), correlated
// Gaussian noise integrates boxes (correlated_rows.h), discrete noise places its points.
#pragma once

#include <map>
#include <memory>
#include <span>
#include <vector>

#include "axis_distribution.h"
#include "correlated_rows.h"
#include "reach/model/grid_model.h"

namespace reach::detail {

class SpatialDistribution {
 public:
  SpatialDistribution(const GridModel& model) : model_(model) {
    per_axis_.resize(static_cast<std::size_t>(model.grid.dimension()));
  }

  // Fills `out` with (cell, p) for mean m under `noise`; adds dropped mass to `dropped`.
  void compute(const Noise& noise, const Real* m, Real threshold, std::vector<Entry>& out,
               Real& dropped, Index& dropped_entries) {
    out.clear();
    row_error = 0;
    if (noise_is_separable(noise))
      separable(noise, m, threshold, out, dropped, dropped_entries);
    else if (const auto* g = std::get_if<CorrelatedGaussianNoise>(&noise))
      correlated(*g, m, threshold, out, dropped, dropped_entries);
    else
      discrete(std::get<DiscreteNoise>(noise), m, threshold, out, dropped, dropped_entries);
  }

 private:
  void separable(const Noise& noise, const Real* m, Real threshold, std::vector<Entry>& out,
                 Real& dropped, Index& dropped_entries) {
    const Grid& grid = model_.grid;
    const auto d = static_cast<std::size_t>(grid.dimension());
    lists_.resize(d);
    for (std::size_t j = 0; j < d; ++j)
      lists_[j] = cache_.get(grid.axis(static_cast<Index>(j)), model_.boundaries[j], noise,
                             static_cast<Index>(j), m[j], per_axis_[j]);
    product(threshold, out, dropped, dropped_entries);
  }

 public:
  // The row whose per-axis lists are `lists` (separable noise), as compute() would give it.
  void compute_from_lists(std::span<const std::span<const Entry>> lists, Real threshold,
                          std::vector<Entry>& out, Real& dropped, Index& dropped_entries) {
    out.clear();
    row_error = 0;
    lists_.assign(lists.begin(), lists.end());
    product(threshold, out, dropped, dropped_entries);
  }

 private:
  void product(Real threshold, std::vector<Entry>& out, Real& dropped, Index& dropped_entries) {
    const std::size_t d = lists_.size();
    max_suffix_.assign(d + 1, 1.0);
    sum_suffix_.assign(d + 1, 1.0);
    for (std::size_t j = d; j-- > 0;) {
      Real mx = 0, sm = 0;
      for (const auto& e : lists_[j]) {
        mx = std::max(mx, e.second);
        sm += e.second;
      }
      max_suffix_[j] = mx * max_suffix_[j + 1];
      sum_suffix_[j] = sm * sum_suffix_[j + 1];
    }
    recurse(0, 1.0, 0, threshold, out, dropped, dropped_entries);
  }

  // Tensor product of the per-axis lists in C order (so cells come out sorted), pruning
  // subtrees whose largest possible entry is below the threshold.
  void recurse(std::size_t j, Real partial, Index index, Real threshold, std::vector<Entry>& out,
               Real& dropped, Index& dropped_entries) {
    const std::size_t d = per_axis_.size();
    if (j == d) {
      if (partial >= threshold) {
        out.emplace_back(index, partial);
      } else {
        dropped += partial;
        ++dropped_entries;
      }
      return;
    }
    if (partial * max_suffix_[j] < threshold) {
      dropped += partial * sum_suffix_[j];
      ++dropped_entries;
      return;
    }
    const Index stride = model_.grid.layout().stride(static_cast<Index>(j));
    for (const auto& [i, p] : lists_[j])
      recurse(j + 1, partial * p, index + i * stride, threshold, out, dropped, dropped_entries);
  }

  void correlated(const CorrelatedGaussianNoise& g, const Real* m, Real threshold,
                  std::vector<Entry>& out, Real& dropped, Index& dropped_entries) {
    correlated_rows(g).compute(m, threshold, out, dropped, dropped_entries, row_error);
  }

 public:
  detail::CorrelatedRows& correlated_rows(const CorrelatedGaussianNoise& g) {
    auto& rows = correlated_[&g];
    if (!rows) rows = std::make_unique<detail::CorrelatedRows>(model_.grid, model_.boundaries, g);
    return *rows;
  }
  /// Numerical integration error bound of the last row computed (correlated noise only).
  Real row_error = 0;

 private:
  void discrete(const DiscreteNoise& noise, const Real* m, Real threshold, std::vector<Entry>& out,
                Real& dropped, Index& dropped_entries) {
    const Index d = model_.grid.dimension();
    std::vector<Real> y(static_cast<std::size_t>(d));
    for (Eigen::Index k = 0; k < noise.points.rows(); ++k) {
      for (Index j = 0; j < d; ++j)
        y[static_cast<std::size_t>(j)] = m[j] + noise.points(k, j);
      if (!model_.apply_boundaries(y.data())) continue;  // absorbed
      Index cell = model_.locate(y.data());
      if (cell >= 0) out.emplace_back(cell, noise.probabilities(k));
    }
    sort_and_merge(out);
    std::size_t kept = 0;
    for (const auto& e : out) {
      if (e.second >= threshold) {
        out[kept++] = e;
      } else {
        dropped += e.second;
        ++dropped_entries;
      }
    }
    out.resize(kept);
  }

  const GridModel& model_;
  std::vector<std::vector<Entry>> per_axis_;   // scratch lists
  std::vector<std::span<const Entry>> lists_;  // this row's: in a table, the cache or scratch
  detail::AxisDistributionCache cache_;
  std::vector<Real> max_suffix_, sum_suffix_;
  std::map<const CorrelatedGaussianNoise*, std::unique_ptr<detail::CorrelatedRows>> correlated_;
};

}  // namespace reach::detail
