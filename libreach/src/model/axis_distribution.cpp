// SPDX-License-Identifier: Apache-2.0
#include "axis_distribution.h"

#include <algorithm>
#include <bit>
#include <cmath>

namespace reach::detail {

namespace {

Index wrap(Index i, Index n) {
  Index r = i % n;
  return r < 0 ? r + n : r;
}

}  // namespace

void sort_and_merge(std::vector<Entry>& list) {
  std::sort(list.begin(), list.end(),
            [](const Entry& a, const Entry& b) { return a.first < b.first; });
  std::size_t out = 0;
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (out > 0 && list[out - 1].first == list[i].first)
      list[out - 1].second += list[i].second;
    else
      list[out++] = list[i];
  }
  list.resize(out);
}

// P(m + w_axis in cell i) for every cell the noise reaches, with the axis's boundary.
void axis_distribution(const Axis& ax, Boundary b, const Noise& noise, Index axis, Real m,
                       std::vector<Entry>& out) {
  out.clear();
  const Real h = ax.step(), lo = ax.domain_lo();
  const Index n = ax.size();
  const Real R = separable_support(noise, axis);
  // A periodic axis sees the mean modulo its period (so a huge mean stays near the grid).
  if (b == Boundary::Periodic) {
    const Real L = ax.domain_hi() - lo;
    m = lo + std::fmod(std::fmod(m - lo, L) + L, L);
  }
  // Cell indices of points far off the grid are clamped before the conversion to an integer
  // (a double beyond the integer range would be undefined behaviour); such cells hold no mass.
  auto virtual_cell = [&](Real x) {
    const Real c = std::floor((x - lo) / h);
    return static_cast<Index>(
        std::clamp<Real>(c, -1.0 - static_cast<Real>(n), 2.0 * static_cast<Real>(n)));
  };
  Index i0 = virtual_cell(m - R), i1 = virtual_cell(m + R);
  // The upper edge itself belongs to the last cell (see the absorbing case below).
  if (i0 == n && m - R <= lo + static_cast<Real>(n) * h) i0 = n - 1;
  auto cell_prob = [&](Index i, bool open_below, bool open_above) {
    Real a = open_below ? -INFINITY : lo + static_cast<Real>(i) * h;
    Real c = open_above ? INFINITY : lo + static_cast<Real>(i + 1) * h;
    return separable_interval_probability(noise, axis, m, a, c);
  };
  switch (b) {
    case Boundary::Absorb:
      for (Index i = std::max<Index>(i0, 0); i <= std::min<Index>(i1, n - 1); ++i) {
        Real p = cell_prob(i, false, false);
        // The grid's upper edge belongs to the last cell, as in Axis::cell_of (which simulation
        // uses): a point mass exactly on it stays in the grid.
        if (i == n - 1) {
          const Real top = lo + static_cast<Real>(n) * h;
          p += separable_interval_probability(noise, axis, m, top, std::nextafter(top, INFINITY));
        }
        if (p > 0) out.emplace_back(i, p);
      }
      return;
    case Boundary::Saturate:
      i0 = std::clamp<Index>(i0, 0, n - 1);
      i1 = std::clamp<Index>(i1, 0, n - 1);
      for (Index i = i0; i <= i1; ++i) {
        Real p = cell_prob(i, i == 0, i == n - 1);
        if (p > 0) out.emplace_back(i, p);
      }
      return;
    case Boundary::Periodic:
      for (Index i = i0; i <= i1; ++i) {
        Real p = cell_prob(i, false, false);
        if (p > 0) out.emplace_back(wrap(i, n), p);
      }
      sort_and_merge(out);
      return;
  }
}

std::size_t AxisDistributionCache::KeyHash::operator()(const Key& k) const {
  // splitmix64's finaliser over the three fields: means differ in their low bits.
  std::uint64_t h = k.mean_bits ^ (static_cast<std::uint64_t>(k.axis) << 56) ^
                    (static_cast<std::uint64_t>(k.boundary) << 52) ^
                    static_cast<std::uint64_t>(reinterpret_cast<std::uintptr_t>(k.noise)) ^
                    (static_cast<std::uint64_t>(reinterpret_cast<std::uintptr_t>(k.ax)) << 1);
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ULL;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebULL;
  return static_cast<std::size_t>(h ^ (h >> 31));
}

const std::vector<Entry>& AxisDistributionCache::get(const Axis& ax, Boundary b, const Noise& noise,
                                                     Index axis, Real m,
                                                     std::vector<Entry>& scratch) {
  constexpr std::int64_t kTrial = 4096;
  constexpr std::size_t kMaxLists = std::size_t{1} << 16;
  if (stats_.size() <= static_cast<std::size_t>(axis))
    stats_.resize(static_cast<std::size_t>(axis) + 1);
  AxisStats& st = stats_[static_cast<std::size_t>(axis)];
  if (!st.off) {
    const Key key{&noise, &ax, axis, b, std::bit_cast<std::uint64_t>(m)};
    ++st.lookups;
    if (auto it = lists_.find(key); it != lists_.end()) {
      ++st.hits;
      return it->second;
    }
    if (st.lookups >= kTrial && 2 * st.hits < st.lookups) st.off = true;
    axis_distribution(ax, b, noise, axis, m, scratch);
    if (!st.off && lists_.size() < kMaxLists) return lists_.emplace(key, scratch).first->second;
    return scratch;
  }
  axis_distribution(ax, b, noise, axis, m, scratch);
  return scratch;
}

}  // namespace reach::detail
