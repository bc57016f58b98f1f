// SPDX-License-Identifier: Apache-2.0
// The per-axis factors of the interval abstraction (bounds/interval_factor.h) against a dense
// brute force: the exact factor at 2001 means spread over [m_lo, m_hi] (ends included), from the
// grid builder's own per-point function (detail::axis_distribution). Every sampled probability
// must lie within the factor's interval (soundness), and each interval end within the sampling
// error of the sampled extreme (tightness: the unimodal rule finds the true extremes). Also the
// rounding the factor margin covers, measured against 80-bit evaluation.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <random>

#include "../../libreach/src/model/axis_distribution.h"
#include "reach/bounds/interval_factor.h"
#include "reach/core/normal.h"

using namespace reach;

namespace {

struct Case {
  const char* name;
  Noise noise;
  Real slope;         // a bound on |dP/dm| for one cell (the sampling error of the brute force)
  bool tight = true;  // discrete noise: the sum of the points' extremes is sound, not tight
};

// The exact factor at mean m: the grid builder's, or for discrete noise the points moved
// through the boundary as the continuous model moves them (GridModel::apply_boundaries).
void point_factor(const Axis& ax, Boundary b, const Noise& noise, Real m,
                  std::vector<detail::Entry>& out) {
  const auto* d = std::get_if<DiscreteNoise>(&noise);
  if (d == nullptr) return detail::axis_distribution(ax, b, noise, 0, m, out);
  out.clear();
  const Real L = ax.domain_hi() - ax.domain_lo();
  for (Index j = 0; j < d->points.rows(); ++j) {
    Real x = m + d->points(j, 0);
    if (b == Boundary::Saturate) x = std::clamp(x, ax.bound_lo(), ax.bound_hi());
    if (b == Boundary::Periodic)
      x = ax.domain_lo() + std::fmod(std::fmod(x - ax.domain_lo(), L) + L, L);
    const Index c = ax.cell_of(x);
    if (c >= 0) out.emplace_back(c, d->probabilities(j));
  }
  detail::sort_and_merge(out);
}

void check_factor(const Axis& ax, Boundary b, const Case& c, Real m_lo, Real m_hi) {
  INFO(c.name << " boundary " << static_cast<int>(b) << std::setprecision(17) << " means [" << m_lo
              << ", " << m_hi << "]");
  IntervalFactor f;
  interval_factor(ax, b, c.noise, 0, m_lo, m_hi, 0.0, f);
  const Index n = ax.size();
  std::vector<Real> smin(static_cast<std::size_t>(n), 2), smax(static_cast<std::size_t>(n), -1);
  Real out_min = 2, out_max = -1, unlisted_max = 0;
  std::vector<detail::Entry> dist;
  constexpr int kSamples = 2001;
  for (int s = 0; s < kSamples; ++s) {
    const Real m = m_lo + (m_hi - m_lo) * s / (kSamples - 1);
    point_factor(ax, b, c.noise, m, dist);
    std::vector<Real> p(static_cast<std::size_t>(n), 0.0);
    Real in = 0;
    for (const auto& [cell, v] : dist) {
      p[static_cast<std::size_t>(cell)] = v;
      in += v;
    }
    Real unlisted = 0;
    for (Index i = 0; i < n; ++i) {
      smin[static_cast<std::size_t>(i)] =
          std::min(smin[static_cast<std::size_t>(i)], p[static_cast<std::size_t>(i)]);
      smax[static_cast<std::size_t>(i)] =
          std::max(smax[static_cast<std::size_t>(i)], p[static_cast<std::size_t>(i)]);
      if (i < f.first || i >= f.first + f.size()) unlisted += p[static_cast<std::size_t>(i)];
    }
    unlisted_max = std::max(unlisted_max, unlisted);
    out_min = std::min(out_min, 1 - in);
    out_max = std::max(out_max, 1 - in);
  }
  const Real sampling = c.slope * (m_hi - m_lo) / (kSamples - 1) + 1e-13;
  for (Index i = 0; i < n; ++i) {
    const bool listed = i >= f.first && i < f.first + f.size();
    const Real lo = listed ? f.lo[static_cast<std::size_t>(i - f.first)] : 0;
    const Real hi = listed ? f.hi[static_cast<std::size_t>(i - f.first)] : 0;
    INFO("cell " << i << ": factor [" << lo << ", " << hi << "], sampled ["
                 << smin[static_cast<std::size_t>(i)] << ", " << smax[static_cast<std::size_t>(i)]
                 << "]");
    REQUIRE(lo <= smin[static_cast<std::size_t>(i)]);
    if (listed) {
      REQUIRE(hi >= smax[static_cast<std::size_t>(i)]);
    }
    // A point mass on a periodic axis: the factor widens the means by the wrap's rounding
    // (interval_factor.cpp), so a range ending on a cell edge also reaches the next cell.
    const bool tight = c.tight && !(c.slope == 0 && b == Boundary::Periodic);
    if (listed && tight) {
      REQUIRE(lo >= smin[static_cast<std::size_t>(i)] - sampling - 1e-14);
      REQUIRE(hi <= smax[static_cast<std::size_t>(i)] + sampling + 1e-14);
    }
  }
  REQUIRE(unlisted_max <= f.rest + 1e-18);
  if (b == Boundary::Absorb) {
    REQUIRE(f.out_lo <= out_min + 1e-15);
    REQUIRE(f.out_hi >= out_max - 1e-15);
  } else {
    REQUIRE(f.out_hi == 0);
  }
  // The ends leave room for a distribution: sum lo <= 1 <= sum hi.
  REQUIRE(f.lower_mass() <= 1 + 1e-12);
  REQUIRE(f.upper_mass() >= 1 - 1e-12);
}

}  // namespace

TEST_CASE("Interval factors hold every probability over the range of means, and are tight",
          "[bounds][factor]") {
  const Axis ax = Axis::cells("x", 0.0, 1.0, 20);  // cells of 0.05
  const Real h = ax.step();
  const std::vector<Case> cases = {
      {"gaussian wide", GaussianNoise{Eigen::VectorXd::Constant(1, 2.5 * h)}, 0.8 / (2.5 * h)},
      {"gaussian narrow", GaussianNoise{Eigen::VectorXd::Constant(1, 0.3 * h)}, 0.8 / (0.3 * h)},
      {"uniform asymmetric",
       UniformNoise{Eigen::VectorXd::Constant(1, -0.7 * h), Eigen::VectorXd::Constant(1, 0.4 * h)},
       1 / (1.1 * h)},
      {"no noise", GaussianNoise{Eigen::VectorXd::Zero(1)}, 0},
      {"discrete",
       DiscreteNoise{(Eigen::MatrixXd(3, 1) << -1.3 * h, 0.0, 0.6 * h).finished(),
                     Eigen::Vector3d(0.25, 0.5, 0.25)},
       0, false}};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<Real> where(-0.2, 1.2), width(0, 3 * h);
  for (const Case& c : cases)
    for (Boundary b : {Boundary::Absorb, Boundary::Saturate, Boundary::Periodic})
      for (int t = 0; t < 60; ++t) {
        const Real m = where(rng);
        // Some ranges end exactly on cell edges and centres (the unimodal rule's special points).
        const Real w = t % 7 == 0 ? h : (t % 7 == 1 ? 0.0 : width(rng));
        const Real m0 = t % 5 == 0 ? std::round(m / h) * h : m;
        check_factor(ax, b, c, m0, m0 + w);
      }
}

TEST_CASE("The factor margin covers the rounding of normal CDF differences", "[bounds][factor]") {
  // Differences of two double-precision CDFs (shared edges) against the same difference in
  // 80-bit arithmetic: the largest absolute error must stay well below kFactorMargin.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> z(-12, 12), w(0, 3);
  long double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double a = z(rng), b = a + w(rng);
    const double got = normal_cdf(b) - normal_cdf(a);
    const long double ref = 0.5L * (std::erfcl(-static_cast<long double>(b) / std::sqrt(2.0L)) -
                                    std::erfcl(-static_cast<long double>(a) / std::sqrt(2.0L)));
    worst = std::max(worst, std::abs(static_cast<long double>(got) - ref));
    const double direct = normal_interval(a, b);
    worst = std::max(worst, std::abs(static_cast<long double>(direct) - ref));
  }
  INFO("largest error " << static_cast<double>(worst));
  REQUIRE(worst < kFactorMargin / 4);
}

TEST_CASE("Noise without an interval factor is refused, saying why", "[bounds][factor]") {
  const Axis ax = Axis::cells("x", 0.0, 1.0, 4);
  IntervalFactor f;
  const Noise correlated = CorrelatedGaussianNoise::make(Eigen::Matrix2d::Identity());
  REQUIRE_THROWS_WITH(interval_factor(ax, Boundary::Absorb, correlated, 0, 0.2, 0.3, 0, f),
                      Catch::Contains("correlated Gaussian noise couples the axes"));
  const Noise points = DiscreteNoise{Eigen::MatrixXd::Zero(1, 2), Eigen::VectorXd::Ones(1)};
  REQUIRE(explain_no_interval_factor(points, 0, 2).find("1-D grids only") != std::string::npos);
}
