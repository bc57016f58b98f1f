// SPDX-License-Identifier: Apache-2.0
// Internal to the interval abstraction (interval_abstraction.cpp, interval_contraction.cpp):
// its tables (laid out as model/contraction_layout.h says) and the O-maximisation of one factor
// row.
#pragma once

#include <bit>
#include <cstdint>
#include <vector>

#include "reach/bounds/interval_abstraction.h"
#include "reach/model/contraction_layout.h"

namespace reach::detail {

// The factor rows of one step and one action: per combination of the deps' cells, a band of
// cells [first, first + len) with lower and upper ends, and the row's out, rest, lower mass and
// rounding margin.
struct IntervalTable {
  std::vector<Index> first, len;
  std::vector<std::size_t> start;
  std::vector<Real> lo, hi;
  std::vector<Real> out_lo, out_hi, rest, lower_mass, margin;
};

struct IntervalLevel {
  ContractionStep shape;
  std::vector<IntervalTable> per_action;
};

struct IntervalModeTables {
  std::vector<IntervalLevel> levels;  // in contraction order
  bool indexed_by_cell = true;        // the last step's src is every axis
  std::vector<Index> final_stride;    // per axis: stride into the last src flat (broadcast)
  // Per action: cell-major bounds of P_{q->q'} (Q per cell); empty if no switch leaves q.
  std::vector<std::vector<Real>> w_lo, w_hi;
};

// A column of values sorted once: `by_rank[k]` is the cell of the k-th smallest value and
// `rank[y]` the rank of cell y (ties broken by cell, so the order is the same for any thread
// count).
struct SortedColumn {
  const Real* v;
  const std::int32_t* by_rank;
  const std::int32_t* rank;
  Index cells;
};

// Columns up to this many cells walk their band's ranks through a bitset (one word per 64
// ranks, on the stack); longer ones scan the sorted order.
inline constexpr Index kBitsetCells = 4096;

// The O-maximisation over one interval set {p : lo <= p <= hi, sum p = 1} of sum_y p(y) v(y),
// for a band of cells [first, first + len) plus the two virtual successors: leaving the grid
// (value 0, [out_lo, out_hi]) and the unlisted cells (values in [0, 1], mass at most `rest`:
// valued 0 by the lower bound and 1 by the upper). Every cell starts at its lower end; the mass
// left goes to the lowest values first (lower bound) or the highest (upper), each cell taking
// at most hi - lo. The band's cells are visited in value order through the bitset of their
// ranks, so a walk costs about len plus the cells it fills, whatever the column's length. The
// result is widened by `margin` and clamped to [0, 1].
template <BoundSide side>
inline Real o_walk(const Real* lo, const Real* hi, Index first, Index len, Real out_lo, Real out_hi,
                   Real rest, Real lower_mass, Real margin, const SortedColumn& col) {
  const Real* v = col.v;
  Real sum = 0;
  Real r = 1 - lower_mass;
  if constexpr (side == BoundSide::Lower) {
    r -= (out_hi - out_lo) + rest;  // the successors of value 0 first
  } else {
    (void)out_lo, (void)out_hi;  // leaving the grid (value 0) takes what is left at the end
    const Real to_rest = rest < r ? rest : r;  // the unlisted cells, valued 1, first
    sum += to_rest;
    r -= to_rest;
  }
  auto fill = [&](Index y) {
    const Index k = y - first;
    const Real cap = hi[k] - lo[k];
    const Real take = cap < r ? cap : r;
    sum += take * v[y];
    r -= take;
  };
  if (col.cells <= kBitsetCells) {
    std::uint64_t bits[kBitsetCells / 64];
    const Index words = (col.cells + 63) / 64;
    for (Index w = 0; w < words; ++w)
      bits[w] = 0;
    for (Index k = 0; k < len; ++k) {
      sum += lo[k] * v[first + k];
      const std::uint32_t rk = static_cast<std::uint32_t>(col.rank[first + k]);
      bits[rk >> 6] |= std::uint64_t{1} << (rk & 63);
    }
    if constexpr (side == BoundSide::Lower) {
      for (Index w = 0; w < words && r > 0; ++w)
        for (std::uint64_t b = bits[w]; b != 0 && r > 0; b &= b - 1)
          fill(col.by_rank[w * 64 + std::countr_zero(b)]);
    } else {
      for (Index w = words; w-- > 0 && r > 0;)
        for (std::uint64_t b = bits[w]; b != 0 && r > 0;) {
          const int top = 63 - std::countl_zero(b);
          b ^= std::uint64_t{1} << top;
          fill(col.by_rank[w * 64 + top]);
        }
    }
  } else {
    for (Index k = 0; k < len; ++k)
      sum += lo[k] * v[first + k];
    for (Index i = 0; i < col.cells && r > 0; ++i) {
      const Index y = col.by_rank[side == BoundSide::Lower ? i : col.cells - 1 - i];
      if (static_cast<std::uint64_t>(y - first) < static_cast<std::uint64_t>(len)) fill(y);
    }
  }
  if constexpr (side == BoundSide::Lower) {
    const Real out = sum - margin;
    return out > 0 ? out : 0;
  } else {
    const Real out = sum + margin;
    return out < 1 ? out : 1;
  }
}

// The a-priori rounding bound of one O-maximisation over `len` listed cells whose upper ends
// sum (with out and rest) to `upper_mass`: about 3 len + 6 roundings of quantities at most
// upper_mass each; twice that for safety.
inline Real o_margin(Index len, Real upper_mass) {
  constexpr Real u = 0x1p-53;
  return (6 * static_cast<Real>(len) + 16) * u * (upper_mass > 1 ? upper_mass : 1);
}

// One stage of a bound, V = a + b H (H the optimal bound of each state, `arg` its action),
// widened by 2^-50: more than the three roundings of b = (a + b) - a, b H and the sum, each at
// most 2^-53 of a quantity at most 1. Where b = 0 the action is the first (it changes nothing).
inline void combine_bound_stage(BoundSide side, const StageCoefficients& c, const Real* best,
                                const ActionId* arg, Real* out, ActionId* policy, Index n) {
  constexpr Real slack = 0x1p-50;
  const Real widen = side == BoundSide::Lower ? -slack : slack;
  for (Index s = 0; s < n; ++s) {
    const Real b = c.b(s);
    const Real v = b > 0 ? c.a(s) + b * best[s] + widen : c.a(s);
    out[s] = v < 0 ? 0 : (v > 1 ? 1 : v);
    if (policy != nullptr) policy[s] = b > 0 ? arg[s] : 0;
  }
}

}  // namespace reach::detail
