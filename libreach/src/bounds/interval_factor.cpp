// SPDX-License-Identifier: Apache-2.0
#include "reach/bounds/interval_factor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "reach/core/error.h"
#include "reach/core/normal.h"

namespace reach {

namespace {

constexpr Real kInf = std::numeric_limits<Real>::infinity();

// The noise on one axis as the factor sees it: its mode (the centre of symmetry), its support
// (the half-width around the mean holding its mass) and whether it is a point mass (no noise
// on the axis: a zero-width uniform sits at its mode).
struct AxisNoise {
  const Noise& noise;
  Index axis;
  Real mode = 0;
  Real support = 0;
  Real sigma = 0;  // a Gaussian's standard deviation (0 for the other noises)
  bool point_mass = false;
  const ProductNoise* product = nullptr;
};

AxisNoise describe(const Noise& noise, Index axis) {
  AxisNoise n{noise, axis};
  n.support = interval_support(noise, axis);
  if (const auto* g = std::get_if<GaussianNoise>(&noise)) {
    n.point_mass = g->sigma(axis) == 0;
    n.sigma = g->sigma(axis);
  } else if (const auto* u = std::get_if<UniformNoise>(&noise)) {
    n.mode = u->lo(axis) + (u->hi(axis) - u->lo(axis)) / 2;
    n.point_mass = u->lo(axis) == u->hi(axis);
  } else if (const auto* p = std::get_if<std::shared_ptr<const ProductNoise>>(&noise)) {
    n.product = p->get();
  }
  return n;
}

// {min, max} over m in [m_lo, m_hi] of P(a <= m + w < b) (a may be -inf, b +inf). With
// `closed_top` b is one ulp above the grid's upper edge, which belongs to the last cell
// (Axis::cell_of): continuous noise integrates up to b, a point mass is in the cell up to and
// including the edge itself.
std::pair<Real, Real> cell_extremes(const AxisNoise& n, Real m_lo, Real m_hi, Real a, Real b,
                                    bool closed_top = false) {
  if (n.point_mass) {
    // x' = m + the point's offset: the cell holds all of the range, some of it, or none.
    const Real lo = n.mode == 0 ? m_lo : std::nextafter(m_lo + n.mode, -kInf);
    const Real hi = n.mode == 0 ? m_hi : std::nextafter(m_hi + n.mode, kInf);
    const Real top = closed_top ? std::nextafter(b, -kInf) : b;
    const bool below_top = closed_top ? hi <= top : hi < top;
    const bool all = lo >= a && below_top;
    const bool some = (closed_top ? lo <= top : lo < top) && hi >= a;
    return {all ? 1.0 : 0.0, some ? 1.0 : 0.0};
  }
  if (n.product != nullptr) {
    const auto r = n.product->interval_probability_bounds(n.axis, m_lo, m_hi, a, b);
    REACH_THROW_UNLESS(
        r.has_value(), UnsupportedError,
        "the product noise on axis " << n.axis << " gives no interval_probability_bounds");
    return {std::clamp<Real>(r->first, 0, 1), std::clamp<Real>(r->second, 0, 1)};
  }
  const Real pa = separable_interval_probability(n.noise, n.axis, m_lo, a, b);
  const Real pb = separable_interval_probability(n.noise, n.axis, m_hi, a, b);
  Real top = std::max(pa, pb);
  if (std::isfinite(a) && std::isfinite(b)) {
    const Real peak = a + (b - a) / 2 - n.mode;
    if (peak > m_lo && peak < m_hi)
      top = std::max(top, separable_interval_probability(n.noise, n.axis, peak, a, b));
  }
  return {std::min(pa, pb), top};
}

// Virtual cell index of x (cells continue beyond the grid), clamped to a range that keeps the
// conversion defined; such far cells hold no mass.
Index virtual_cell(const Axis& ax, Real x) {
  const Real c = std::floor((x - ax.domain_lo()) / ax.step());
  const auto n = static_cast<Real>(ax.size());
  return static_cast<Index>(std::clamp<Real>(c, -1.0 - 2 * n, 3.0 * n));
}

// Gaussian cells i0..i1 with their edges' CDFs computed once for each end of the range of means
// (a cell's probability at m is the difference of its edges' CDFs), and the peak only for the
// few cells whose centering mean lies inside the range. Differences of CDFs near 1 lose
// relative accuracy in the far upper tail, not absolute accuracy (below 1e-16), which is what
// the margin covers.
void gaussian_cells(const Axis& ax, bool saturate, Real sigma, Real m_lo, Real m_hi, Index i0,
                    Index i1, IntervalFactor& out) {
  const Index cells = ax.size();
  const Real lo_edge = ax.domain_lo(), h = ax.step();
  auto cdf = [sigma](Real x, Real m) { return normal_cdf((x - m) / sigma); };
  auto edge = [&](Index i) { return lo_edge + static_cast<Real>(i) * h; };
  Real a_lo = saturate && i0 == 0 ? 0.0 : cdf(edge(i0), m_lo);
  Real a_hi = saturate && i0 == 0 ? 0.0 : cdf(edge(i0), m_hi);
  for (Index i = i0; i <= i1; ++i) {
    const bool open_top = saturate && i == cells - 1;
    // The grid's upper edge belongs to the last cell (Axis::cell_of): its cell ends one ulp above.
    const Real b = i == cells - 1 ? std::nextafter(edge(i + 1), kInf) : edge(i + 1);
    const Real b_lo = open_top ? 1.0 : cdf(b, m_lo);
    const Real b_hi = open_top ? 1.0 : cdf(b, m_hi);
    const Real p_lo = std::max<Real>(0, b_lo - a_lo), p_hi = std::max<Real>(0, b_hi - a_hi);
    Real top = std::max(p_lo, p_hi);
    const bool closed = !(saturate && (i == 0 || i == cells - 1));
    const Real peak = edge(i) + h / 2;
    if (closed && peak > m_lo && peak < m_hi)
      top = std::max(top, normal_interval((edge(i) - peak) / sigma, (edge(i + 1) - peak) / sigma));
    out.lo.push_back(std::min(p_lo, p_hi));
    out.hi.push_back(top);
    a_lo = b_lo;
    a_hi = b_hi;
  }
}

void absorb_or_saturate(const Axis& ax, Boundary boundary, const AxisNoise& n, Real m_lo, Real m_hi,
                        IntervalFactor& out) {
  const Index cells = ax.size();
  const Real lo_edge = ax.domain_lo(), top = ax.domain_hi(), h = ax.step();
  const Index i0 = std::clamp<Index>(virtual_cell(ax, m_lo - n.support), 0, cells - 1);
  const Index i1 = std::clamp<Index>(virtual_cell(ax, m_hi + n.support), 0, cells - 1);
  const bool saturate = boundary == Boundary::Saturate;
  out.first = i0;
  if (n.sigma > 0) {
    gaussian_cells(ax, saturate, n.sigma, m_lo, m_hi, i0, i1, out);
  } else {
    for (Index i = i0; i <= i1; ++i) {
      const Real a = saturate && i == 0 ? -kInf : lo_edge + static_cast<Real>(i) * h;
      const bool last = i == cells - 1;
      const Real b = saturate && last ? kInf
                                      : (last ? std::nextafter(top, kInf)
                                              : lo_edge + static_cast<Real>(i + 1) * h);
      const auto [lo, hi] = cell_extremes(n, m_lo, m_hi, a, b, last);
      out.lo.push_back(lo);
      out.hi.push_back(hi);
    }
  }
  if (!saturate) {
    // Leaving the grid is the complement of staying in [lo_edge, top], itself unimodal.
    const auto [in_lo, in_hi] =
        cell_extremes(n, m_lo, m_hi, lo_edge, std::nextafter(top, kInf), true);
    out.out_lo = 1 - in_hi;
    out.out_hi = 1 - in_lo;
  }
}

void periodic(const Axis& ax, const AxisNoise& n, Real m_lo, Real m_hi, IntervalFactor& out) {
  const Index cells = ax.size();
  const Real lo_edge = ax.domain_lo(), h = ax.step(), L = ax.domain_hi() - lo_edge;
  // The model wraps a point in floating point (GridModel::apply_boundaries), which moves it by
  // up to an ulp of the period: the range is widened by a few.
  const Real wrap = 4 * std::numeric_limits<Real>::epsilon() *
                    (std::abs(lo_edge) + L + std::max(std::abs(m_lo), std::abs(m_hi)));
  m_lo -= wrap;
  m_hi += wrap;
  // The same shift of both ends keeps the range; it brings m_lo into the first period.
  const Real shift = std::floor((m_lo - lo_edge) / L) * L;
  m_lo -= shift;
  m_hi -= shift;
  const Index i0 = virtual_cell(ax, m_lo - n.support);
  const Index i1 = virtual_cell(ax, m_hi + n.support);
  std::vector<Real> lo(static_cast<std::size_t>(cells), 0.0), hi(lo);
  std::vector<bool> reached(static_cast<std::size_t>(cells), false);
  for (Index i = i0; i <= i1; ++i) {
    const auto w = static_cast<std::size_t>(((i % cells) + cells) % cells);
    const auto [a, b] = cell_extremes(n, m_lo, m_hi, lo_edge + static_cast<Real>(i) * h,
                                      lo_edge + static_cast<Real>(i + 1) * h);
    lo[w] += a;  // the sum of the images' minima is at most the minimum of their sum
    hi[w] += b;
    reached[w] = true;
  }
  // List the reached cells as one band: from the first reached to the last, unless they wrap
  // (then the whole axis).
  Index first = 0, last = cells - 1;
  if (i1 - i0 + 1 < cells) {
    first = ((i0 % cells) + cells) % cells;
    last = ((i1 % cells) + cells) % cells;
    if (last < first) first = 0, last = cells - 1;
  }
  out.first = first;
  out.lo.assign(lo.begin() + first, lo.begin() + last + 1);
  out.hi.assign(hi.begin() + first, hi.begin() + last + 1);
}

// Discrete noise on a 1-D grid: each point moves the whole range of means.
void discrete(const Axis& ax, Boundary boundary, const DiscreteNoise& noise, Real m_lo, Real m_hi,
              IntervalFactor& out) {
  const Index cells = ax.size();
  const Real lo_edge = ax.domain_lo(), top = ax.domain_hi(), L = top - lo_edge;
  std::vector<Real> lo(static_cast<std::size_t>(cells), 0.0), hi(lo);
  auto mark = [&](Real a, Real b, Real p, bool whole) {  // cells meeting [a, b] inside the grid
    const Index c0 = ax.cell_of(a), c1 = ax.cell_of(b);
    for (Index c = c0; c <= c1; ++c)
      hi[static_cast<std::size_t>(c)] += p;
    if (whole && c0 == c1) lo[static_cast<std::size_t>(c0)] += p;
  };
  for (Index j = 0; j < noise.points.rows(); ++j) {
    const Real p = noise.probabilities(j);
    // The sums m + w_j rounded outward by one step each.
    Real a = std::nextafter(m_lo + noise.points(j, 0), -kInf);
    Real b = std::nextafter(m_hi + noise.points(j, 0), kInf);
    switch (boundary) {
      case Boundary::Absorb:
        if (b < lo_edge || a > top) {
          out.out_lo += p;
          out.out_hi += p;
          break;
        }
        if (a < lo_edge || b > top) out.out_hi += p;
        mark(std::max(a, lo_edge), std::min(b, top), p, a >= lo_edge && b <= top);
        break;
      case Boundary::Saturate:
        mark(std::clamp(a, lo_edge, top), std::clamp(b, lo_edge, top), p, true);
        break;
      case Boundary::Periodic: {
        if (b - a >= L) {
          mark(lo_edge, top, p, false);
          break;
        }
        const Real s = std::floor((a - lo_edge) / L) * L;
        a -= s;
        b -= s;
        if (b < lo_edge + L) {
          mark(a, b, p, true);
        } else {
          mark(a, top, p, false);
          mark(lo_edge, b - L, p, false);
        }
        break;
      }
    }
  }
  Index first = 0, last = cells - 1;
  while (first <= last && hi[static_cast<std::size_t>(first)] == 0)
    ++first;
  while (last >= first && hi[static_cast<std::size_t>(last)] == 0)
    --last;
  out.first = first <= last ? first : 0;
  if (first <= last) {
    out.lo.assign(lo.begin() + first, lo.begin() + last + 1);
    out.hi.assign(hi.begin() + first, hi.begin() + last + 1);
  }
}

// Drops cells at either end whose upper bound is below the truncation (their mass joins
// `rest`), then widens every end by the margin.
void finish(Real truncation, Real tail, IntervalFactor& out) {
  std::size_t begin = 0, end = out.hi.size();
  while (begin < end && out.hi[begin] < truncation)
    out.rest += out.hi[begin++] + kFactorMargin;
  while (end > begin && out.hi[end - 1] < truncation)
    out.rest += out.hi[--end] + kFactorMargin;
  out.first += static_cast<Index>(begin);
  out.lo.erase(out.lo.begin() + static_cast<std::ptrdiff_t>(end), out.lo.end());
  out.hi.erase(out.hi.begin() + static_cast<std::ptrdiff_t>(end), out.hi.end());
  out.lo.erase(out.lo.begin(), out.lo.begin() + static_cast<std::ptrdiff_t>(begin));
  out.hi.erase(out.hi.begin(), out.hi.begin() + static_cast<std::ptrdiff_t>(begin));
  for (Real& v : out.lo)
    v = std::max<Real>(0, v - kFactorMargin);
  for (Real& v : out.hi)
    v = std::min<Real>(1, v + kFactorMargin);
  out.out_lo = std::max<Real>(0, out.out_lo - kFactorMargin);
  out.out_hi = out.out_hi > 0 ? std::min<Real>(1, out.out_hi + kFactorMargin) : 0;
  out.rest = std::min<Real>(1, out.rest + tail);
}

}  // namespace

Real IntervalFactor::lower_mass() const {
  Real s = out_lo;
  for (Real v : lo)
    s += v;
  return s;
}

Real IntervalFactor::upper_mass() const {
  Real s = out_hi + rest;
  for (Real v : hi)
    s += v;
  return s;
}

Real interval_support(const Noise& noise, Index axis) {
  if (const auto* d = std::get_if<DiscreteNoise>(&noise))
    return d->points.size() == 0 ? 0 : d->points.col(axis).cwiseAbs().maxCoeff();
  return separable_support(noise, axis);
}

std::string explain_no_interval_factor(const Noise& noise, Index axis, Index grid_dimension) {
  if (std::holds_alternative<CorrelatedGaussianNoise>(noise))
    return "correlated Gaussian noise couples the axes; the interval abstraction needs noise "
           "independent across axes (a diagonal covariance)";
  if (std::holds_alternative<DiscreteNoise>(noise) && grid_dimension > 1)
    return "discrete noise points couple the axes; the interval abstraction takes discrete "
           "noise on 1-D grids only";
  if (const auto* p = std::get_if<std::shared_ptr<const ProductNoise>>(&noise)) {
    if (!(*p)->interval_probability_bounds(axis, 0, 0, 0, 1))
      return "this product noise gives no interval_probability_bounds (see model/noise.h)";
  }
  return {};
}

void interval_factor(const Axis& ax, Boundary boundary, const Noise& noise, Index axis, Real m_lo,
                     Real m_hi, Real truncation, IntervalFactor& out) {
  // Reset, keeping the vectors' capacity (one factor per table row is computed in a loop).
  out.first = 0;
  out.lo.clear();
  out.hi.clear();
  out.out_lo = out.out_hi = out.rest = 0;
  REACH_THROW_UNLESS(std::isfinite(m_lo) && std::isfinite(m_hi) && m_lo <= m_hi, ModelError,
                     "interval factor of axis " << ax.name() << ": the range of means [" << m_lo
                                                << ", " << m_hi << "] is not a finite range");
  if (const auto* d = std::get_if<DiscreteNoise>(&noise)) {
    REACH_THROW_UNLESS(d->points.cols() == 1, UnsupportedError,
                       explain_no_interval_factor(noise, axis, d->points.cols()));
    discrete(ax, boundary, *d, m_lo, m_hi, out);
    finish(truncation, 0, out);
    return;
  }
  if (auto why = explain_no_interval_factor(noise, axis, 1); !why.empty())
    throw UnsupportedError(why);
  const AxisNoise n = describe(noise, axis);
  if (boundary == Boundary::Periodic)
    periodic(ax, n, m_lo, m_hi, out);
  else
    absorb_or_saturate(ax, boundary, n, m_lo, m_hi, out);
  finish(truncation, n.point_mass ? 0 : separable_tail_mass(noise, axis), out);
}

}  // namespace reach
