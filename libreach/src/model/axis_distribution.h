// SPDX-License-Identifier: Apache-2.0
// The probabilities of one grid axis's cells for a mean and a separable noise, with the axis's
// boundary (absorb, saturate, periodic): the factor P_i(y_i | m_i) that the sparse builder
// multiplies across axes and the factored kernel contracts axis by axis. One function for both,
// so the two kernels agree to rounding.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "reach/model/grid_model.h"

namespace reach::detail {

using Entry = std::pair<Index, Real>;  // (cell or state, probability)

/// Sorts by index and sums repeated indices.
void sort_and_merge(std::vector<Entry>& list);

/// P(m + w_axis in cell i) for every cell the noise reaches (ascending cells, p > 0).
void axis_distribution(const Axis& ax, Boundary b, const Noise& noise, Index axis, Real m,
                       std::vector<Entry>& out);

/// axis_distribution remembered per (noise, axis, boundary, mean): with dynamics that move each
/// axis on its own, an axis sees a few hundred distinct means over all rows (the camera kernel: 21
/// 060 rows, 180 pan means), so most rows cost lookups instead of normal-CDF differences. The lists
/// are the function's own, so kernels do not change. An axis where fewer than half of the first
/// 4096 lookups hit is not looked up again; at most 2^16 lists are kept.
class AxisDistributionCache {
 public:
  /// The list for (noise, axis, m): a remembered one, or `scratch` filled by axis_distribution.
  /// A returned reference stays valid as long as the cache.
  const std::vector<Entry>& get(const Axis& ax, Boundary b, const Noise& noise, Index axis, Real m,
                                std::vector<Entry>& scratch);

 private:
  struct Key {
    const Noise* noise;
    const Axis* ax;
    Index axis;
    Boundary boundary;
    std::uint64_t mean_bits;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const;
  };
  struct AxisStats {
    std::int64_t lookups = 0, hits = 0;
    bool off = false;
  };
  std::unordered_map<Key, std::vector<Entry>, KeyHash> lists_;
  std::vector<AxisStats> stats_;
};

}  // namespace reach::detail
