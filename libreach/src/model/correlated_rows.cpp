// SPDX-License-Identifier: Apache-2.0
#include "correlated_rows.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "reach/core/normal.h"

namespace reach::detail {

namespace {
constexpr Real kSnap = 0x1.0p40;  // means are snapped to 2^-40 of a cell
constexpr Real kWidth = 9.0;      // standard deviations visited around the mean
constexpr std::size_t kCacheEntries = std::size_t{1} << 21;  // about 32 MiB of patterns
}  // namespace

CorrelatedRows::CorrelatedRows(const Grid& grid, const std::vector<Boundary>& boundaries,
                               const CorrelatedGaussianNoise& noise)
    : grid_(grid), boundaries_(boundaries), noise_(noise) {
  for (Index j = 0; j < grid.dimension(); ++j)
    sigma_.push_back(std::sqrt(noise.covariance(j, j)));
  w_.resize(static_cast<std::size_t>(grid.dimension()));
}

bool CorrelatedRows::window(const Real* mean, std::vector<AxisWindow>& w, Real& shift_error) const {
  const Index d = grid_.dimension();
  Eigen::VectorXd delta(d);
  bool any = true;
  for (Index j = 0; j < d; ++j) {
    const Axis& ax = grid_.axis(j);
    const Real n = static_cast<Real>(ax.size()),
               reach = kWidth * sigma_[static_cast<std::size_t>(j)] / ax.step();
    // Clamped before any cast: a mean far off the grid behaves as one just beyond the window
    // (the shift is part of the reported error below, through delta).
    const Real far = 2 * n + 2 + std::min<Real>(reach, 1e15);
    const Real exact = (mean[j] - ax.domain_lo()) / ax.step();
    const Real u = std::clamp(exact, -far, far);
    AxisWindow& a = w[static_cast<std::size_t>(j)];
    Real base = std::floor(u);
    Real offset = std::round((u - base) * kSnap) / kSnap;
    if (offset >= 1) {
      base += 1;
      offset = 0;
    }
    a.base = static_cast<Index>(base);
    a.offset = offset;
    delta(j) = (base + offset - exact) * ax.step();
    const Real centre = base + offset;
    Index first = static_cast<Index>(std::clamp<Real>(std::floor(centre - reach), -1, n));
    Index last = static_cast<Index>(std::clamp<Real>(std::floor(centre + reach), -1, n));
    const bool saturate = boundaries_[static_cast<std::size_t>(j)] == Boundary::Saturate;
    if (saturate) {
      first = std::clamp<Index>(first, 0, ax.size() - 1);
      last = std::clamp<Index>(last, 0, ax.size() - 1);
    } else {
      first = std::max<Index>(first, 0);
      last = std::min<Index>(last, ax.size() - 1);
    }
    a.first = first;
    a.last = last;
    a.open_lo = saturate && first == 0;
    a.open_hi = saturate && last == ax.size() - 1;
    any = any && first <= last;
  }
  const Eigen::VectorXd y = noise_.cholesky.triangularView<Eigen::Lower>().solve(delta);
  shift_error = std::min<Real>(1, y.norm() / std::sqrt(2 * M_PI));  // a distance in TV is <= 1
  return any;
}

Real CorrelatedRows::edge(Index j, const AxisWindow& w, Index i) const {
  const Axis& ax = grid_.axis(j);
  if (i == 0 && w.open_lo) return -INFINITY;
  if (i == ax.size() && w.open_hi) return INFINITY;
  return (static_cast<Real>(i - w.base) - w.offset) * ax.step();
}

void CorrelatedRows::compute(const Real* mean, Real threshold, std::vector<Entry>& out,
                             Real& dropped, Index& dropped_entries, Real& error) {
  out.clear();
  Real shift_error = 0;
  if (!window(mean, w_, shift_error)) return;  // all mass leaves the grid
  const Index d = grid_.dimension();
  Index base_index = 0;
  std::vector<long long> key;
  key.reserve(static_cast<std::size_t>(5 * d + 1));
  key.push_back(static_cast<long long>(std::llround(threshold * 0x1.0p60)));
  for (Index j = 0; j < d; ++j) {
    const AxisWindow& a = w_[static_cast<std::size_t>(j)];
    base_index += a.base * grid_.layout().stride(j);
    key.push_back(static_cast<long long>(a.offset * kSnap));
    key.push_back(a.first - a.base);
    key.push_back(a.last - a.base);
    key.push_back(a.open_lo);
    key.push_back(a.open_hi);
  }
  const Pattern* pattern = nullptr;
  if (auto it = cache_.find(key); it != cache_.end()) {
    pattern = &it->second;
  } else {
    compute_pattern(w_, threshold, scratch_);
    if (cached_entries_ + scratch_.entries.size() <= kCacheEntries) {
      cached_entries_ += scratch_.entries.size();
      pattern = &cache_.emplace(std::move(key), scratch_).first->second;
    } else {
      pattern = &scratch_;
    }
  }
  out.reserve(pattern->entries.size());
  for (const auto& [relative, p] : pattern->entries)
    out.emplace_back(base_index + relative, p);
  dropped += pattern->dropped;
  dropped_entries += pattern->dropped_entries;
  error += pattern->error + shift_error;
}

double CorrelatedRows::candidate_cells(const Real* mean) {
  Real shift_error = 0;
  if (!window(mean, w_, shift_error)) return 0;
  double cells = 1;
  for (const auto& a : w_)
    cells *= static_cast<double>(a.last - a.first + 1);
  if (grid_.dimension() == 2) {
    // Only the band around the regression line is evaluated (see bivariate()).
    const Real r = noise_.covariance(0, 1) / (sigma_[0] * sigma_[1]);
    const Real band =
        2 * kWidth * std::sqrt(1 - r * r) * sigma_[1] / grid_.axis(1).step() +
        std::abs(r) * sigma_[1] / sigma_[0] * grid_.axis(0).step() / grid_.axis(1).step() + 2;
    cells = static_cast<double>(w_[0].last - w_[0].first + 1) *
            std::min<double>(band, static_cast<double>(w_[1].last - w_[1].first + 1));
  }
  return cells;
}

void CorrelatedRows::compute_pattern(const std::vector<AxisWindow>& w, Real threshold, Pattern& p) {
  p.entries.clear();
  p.dropped = 0;
  p.error = 0;
  p.dropped_entries = 0;
  if (grid_.dimension() == 2)
    bivariate(w, threshold, p);
  else
    general(w, threshold, p);
  std::sort(p.entries.begin(), p.entries.end(),
            [](const auto& x, const auto& y) { return x.first < y.first; });
}

void CorrelatedRows::bivariate(const std::vector<AxisWindow>& w, Real threshold, Pattern& p) {
  const AxisWindow &wx = w[0], &wy = w[1];
  const Real r = noise_.covariance(0, 1) / (sigma_[0] * sigma_[1]);
  const Real conditional = std::sqrt(1 - r * r);
  const Index sx = grid_.layout().stride(0), sy = grid_.layout().stride(1);
  const Real hy = grid_.axis(1).step();
  const auto span = static_cast<std::size_t>(wy.last - wy.first + 2);
  left_.assign(span, 0);
  right_.assign(span, 0);
  Index valid_lo = 1, valid_hi = 0;  // corner rows of right_ that hold the previous line
  auto y_edge = [&](Index j) { return edge(1, wy, j) / sigma_[1]; };
  for (Index i = wx.first; i <= wx.last; ++i) {
    const Real xa = edge(0, wx, i) / sigma_[0], xb = edge(0, wx, i + 1) / sigma_[0];
    // The band of cells holding the column's mass: Y | X = x ~ N(r x, 1 - r^2).
    const Real ca = std::max(xa, -kWidth), cb = std::min(xb, kWidth);
    const Real y_lo = std::min(r * ca, r * cb) - kWidth * conditional;
    const Real y_hi = std::max(r * ca, r * cb) + kWidth * conditional;
    auto cell_of = [&](Real y) {
      const Real c = static_cast<Real>(wy.base) + wy.offset + y * sigma_[1] / hy;
      return static_cast<Index>(std::clamp(std::floor(c), static_cast<Real>(wy.first - 1),
                                           static_cast<Real>(wy.last + 1)));
    };
    Index j0 = cell_of(y_lo), j1 = cell_of(y_hi);
    // A saturating edge cell holds all the mass beyond it, so a band past the edge ends there.
    if (wy.open_lo) j1 = std::max(j1, wy.first);
    if (wy.open_hi) j0 = std::min(j0, wy.last);
    j0 = std::max(j0, wy.first);
    j1 = std::min(j1, wy.last);
    if (j0 > j1) {
      valid_lo = 1;
      valid_hi = 0;
      continue;
    }
    for (Index j = j0; j <= j1 + 1; ++j) {
      const auto k = static_cast<std::size_t>(j - wy.first);
      left_[k] =
          (j >= valid_lo && j <= valid_hi) ? right_[k] : bivariate_normal_upper(xa, y_edge(j), r);
    }
    for (Index j = j0; j <= j1 + 1; ++j)
      right_[static_cast<std::size_t>(j - wy.first)] = bivariate_normal_upper(xb, y_edge(j), r);
    valid_lo = j0;
    valid_hi = j1 + 1;
    for (Index j = j0; j <= j1; ++j) {
      const auto k = static_cast<std::size_t>(j - wy.first);
      const Real q = std::max<Real>(left_[k] - right_[k] - left_[k + 1] + right_[k + 1], 0);
      p.error += 4 * kBivariateNormalError;
      if (q >= threshold && q > 0) {
        p.entries.emplace_back((i - wx.base) * sx + (j - wy.base) * sy, q);
      } else if (q > 0) {
        p.dropped += q;
        ++p.dropped_entries;
      }
    }
  }
}

void CorrelatedRows::general(const std::vector<AxisWindow>& w, Real threshold, Pattern& p) {
  const Index d = grid_.dimension();
  std::vector<Index> cell(static_cast<std::size_t>(d));
  for (Index j = 0; j < d; ++j)
    cell[static_cast<std::size_t>(j)] = w[static_cast<std::size_t>(j)].first;
  Eigen::VectorXd a(d), b(d);
  while (true) {
    Index relative = 0;
    Real bound = 1;
    for (Index j = 0; j < d; ++j) {
      const AxisWindow& aw = w[static_cast<std::size_t>(j)];
      const Index i = cell[static_cast<std::size_t>(j)];
      a(j) = edge(j, aw, i);
      b(j) = edge(j, aw, i + 1);
      const Real s = sigma_[static_cast<std::size_t>(j)];
      bound = std::min(bound, normal_interval(a(j) / s, b(j) / s));
      relative += (i - aw.base) * grid_.layout().stride(j);
    }
    if (bound < threshold) {
      // The smallest marginal probability bounds the cell's: counted as dropped unevaluated.
      p.dropped += bound;
      p.dropped_entries += bound > 0;
    } else {
      const BoxProbability q =
          gaussian_box_probability(noise_, a, b, std::max<Real>(1e-9, 1e-6 * bound));
      p.error += q.error;
      if (q.value >= threshold && q.value > 0) {
        p.entries.emplace_back(relative, q.value);
      } else if (q.value > 0) {
        p.dropped += q.value;
        ++p.dropped_entries;
      }
    }
    Index j = d - 1;
    for (; j >= 0; --j) {
      auto& c = cell[static_cast<std::size_t>(j)];
      if (++c <= w[static_cast<std::size_t>(j)].last) break;
      c = w[static_cast<std::size_t>(j)].first;
    }
    if (j < 0) break;
  }
}

}  // namespace reach::detail
