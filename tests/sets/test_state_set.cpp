// SPDX-License-Identifier: Apache-2.0
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include <boost/math/distributions/non_central_chi_squared.hpp>

#include "reach/core/error.h"
#include "reach/model/grid_covering.h"
#include "reach/sets/state_set.h"

using namespace reach;
using Catch::Matchers::Contains;

TEST_CASE("Deterministic shapes", "[sets][geometry]") {
  SetDraw none;
  auto box = make_box({0}, {-1}, {1});
  Real in[2] = {0.5, 100}, out[2] = {1.5, 0};
  CHECK(box->contains(in, 0, 0, none));
  CHECK_FALSE(box->contains(out, 0, 0, none));
  auto ball = make_ball({0, 1}, {0, 0}, 1);
  Real p[2] = {0.6, 0.8}, q[2] = {0.6, 0.81};
  CHECK(ball->covering(p, 0, 0) == 1);  // on the sphere: closed ball
  CHECK(ball->covering(q, 0, 0) == 0);
  Eigen::MatrixXd A(1, 2);
  A << 1, 1;
  auto half = make_polytope({0, 1}, A, Eigen::VectorXd::Constant(1, 1.0));
  CHECK(half->covering(p, 0, 0) == 0);  // 0.6 + 0.8 > 1
  auto e = std::make_shared<const Expression>("x*x + y*y < 1 && k >= 2",
                                              std::vector<std::string>{"x", "y", "k"});
  auto pred = make_predicate(e, 2);
  Real z[2] = {0, 0};
  CHECK(pred->covering(z, 0, 1) == 0);
  CHECK(pred->covering(z, 0, 2) == 1);
  CHECK(pred->depends_on_step());
  CHECK_FALSE(box->depends_on_step());
  CHECK(make_modes({1})->covering(z, 1, 0) == 1);
  CHECK(make_modes({1})->covering(z, 0, 0) == 0);
}

TEST_CASE("Random ball covering: exact formula against sampling", "[sets][random-sets]") {
  // Center ~ N((1, 0), 0.3^2 I), radius 0.5. Brute force: draw centers, count hits.
  RandomCenter c{{{1.0, 0.0}}, {0.3}};
  auto exact = make_random_ball(0, {0, 1}, c, 0.5);
  std::mt19937_64 rng(11);
  std::normal_distribution<Real> z;
  const Index M = 200000;
  for (auto pt : {std::array<Real, 2>{1.0, 0.0}, {1.3, 0.2}, {0.4, -0.1}, {2.0, 1.0}}) {
    Index hits = 0;
    for (Index i = 0; i < M; ++i) {
      const Real cx = 1.0 + 0.3 * z(rng), cy = 0.3 * z(rng);
      hits += (pt[0] - cx) * (pt[0] - cx) + (pt[1] - cy) * (pt[1] - cy) <= 0.25;
    }
    const Real p = static_cast<Real>(hits) / M, se = std::sqrt(p * (1 - p) / M) + 1e-12;
    INFO("point " << pt[0] << ", " << pt[1] << ": exact " << exact->covering(pt.data(), 0, 0)
                  << ", sampled " << p);
    CHECK(std::abs(exact->covering(pt.data(), 0, 0) - p) <= 4 * se + 1e-5);
  }
  // At the mean: a central chi-square(2) CDF, 1 - exp(-r^2 / (2 s^2)) (closed form).
  Real m[2] = {1.0, 0.0};
  CHECK(exact->covering(m, 0, 0) == Approx(1 - std::exp(-0.25 / (2 * 0.09))).epsilon(1e-12));
  // The sampled covering function agrees with the exact one within its stated standard error.
  auto sampled = make_random_ball(1, {0, 1}, c, 0.5, 40000, 5);
  Real x[2] = {1.3, 0.2};
  CHECK(std::abs(sampled->covering(x, 0, 0) - exact->covering(x, 0, 0)) <=
        4 * sampled->covering_standard_error());
}

TEST_CASE("Random walk centers spread like sqrt(k)", "[sets][random-sets]") {
  auto c = RandomCenter::random_walk({0, 0}, {0.1, 0}, 0.2, 4);
  REQUIRE(c.mean.size() == 5);
  CHECK(c.mean[4][0] == Approx(0.4));
  CHECK(c.sigma[0] == 0);
  CHECK(c.sigma[4] == Approx(0.4));
  auto ball = make_random_ball(0, {0, 1}, c, 0.1);
  Real origin[2] = {0, 0};
  CHECK(ball->covering(origin, 0, 0) == 1);  // k = 0: deterministic center at the origin
  CHECK(ball->depends_on_step());
}

TEST_CASE("Set algebra of independent random sets", "[sets][random-sets]") {
  RandomCenter c1{{{0.0}}, {1.0}}, c2{{{0.5}}, {1.0}};
  auto a = make_random_ball(0, {0}, c1, 0.5);
  auto b = make_random_ball(1, {0}, c2, 0.5);
  Real x[1] = {0.2};
  const Real pa = a->covering(x, 0, 0), pb = b->covering(x, 0, 0);
  CHECK(make_union({a, b})->covering(x, 0, 0) == Approx(1 - (1 - pa) * (1 - pb)));
  CHECK(make_intersection({a, b})->covering(x, 0, 0) == Approx(pa * pb));
  CHECK(make_complement(a)->covering(x, 0, 0) == Approx(1 - pa));
  // 1-D ball = interval: P(|x - c| <= r) = Phi((x - m + r)/s) - Phi((x - m - r)/s).
  CHECK(pa == Approx(0.5 * (std::erfc(-(0.7) / std::sqrt(2)) - std::erfc(-(-0.3) / std::sqrt(2)))));
  std::vector<Index> leaves;
  make_union({a, make_complement(b)})->collect_random_leaves(leaves);
  CHECK(leaves == std::vector<Index>{0, 1});
}

TEST_CASE("A random ball whose sigma is negligible beside its radius covers as a fixed ball",
          "[sets][random-sets][regression]") {
  // Issue 30: r^2 / sigma^2 = 1e200 / 1e-600 overflows, and Boost's CDF threw on the infinite
  // argument. The limit sigma -> 0 is the fixed ball |x - m| <= r (by hand).
  RandomCenter c;
  c.mean = {{0.0}};
  c.sigma = {1e-300};
  auto ball = make_random_ball(0, {0}, c, 1e100);
  const Real inside[1] = {5e99}, outside[1] = {2e100};
  CHECK(ball->covering(inside, 0, 0) == 1.0);
  CHECK(ball->covering(outside, 0, 0) == 0.0);
}

namespace {

// 1-D reference, computed apart from the library: P(|x - c| <= r) for c ~ N(m, s^2) is
// Phi((x + r - m) / s) - Phi((x - r - m) / s) exactly; in long double, with each Phi as a tail
// (erfc) so that neither end cancels.
long double phi_mass(long double lo, long double hi) {
  const long double q = std::sqrt(2.0L);
  if (lo >= 0) return 0.5L * (std::erfc(lo / q) - std::erfc(hi / q));
  if (hi <= 0) return 0.5L * (std::erfc(-hi / q) - std::erfc(-lo / q));
  return 1 - 0.5L * std::erfc(-lo / q) - 0.5L * std::erfc(hi / q);
}

}  // namespace

TEST_CASE("A narrow or distant random ball covers as the 1-D closed form says",
          "[sets][random-sets][regression]") {
  // Issue 30: (distance / sigma)^2 > 2^32 made Boost's noncentral chi-square series throw
  // (iround of lambda / 2), exit 1 on a 0.2 ball with sigma 5e-6 or a mean of 1e4.
  struct Case {
    Real m, s, r;
  };
  for (const Case cs : {Case{0.5, 5e-6, 0.2}, Case{0.5, 1e-6, 0.2}, Case{1e4, 0.1, 0.2},
                        Case{1e10, 1e-3, 0.2}, Case{-3e7, 2e-4, 1.5}}) {
    RandomCenter c;
    c.mean = {{cs.m}};
    c.sigma = {cs.s};
    auto ball = make_random_ball(0, {0}, c, cs.r);
    // Points within a few sigma of both ends, and at the mean and far out.
    for (Real side : {-1.0, 1.0})
      for (Real j : {-6.0, -2.5, -1.0, -0.3, 0.0, 0.4, 1.0, 3.0, 9.0}) {
        // x - m first: exact (Sterbenz), where x - r would round at ulp(m) >> s.
        const Real x[1] = {cs.m + side * (cs.r + j * cs.s)};
        const long double lo = (static_cast<long double>(x[0]) - cs.m - cs.r) / cs.s;
        const long double hi = (static_cast<long double>(x[0]) - cs.m + cs.r) / cs.s;
        INFO("m " << cs.m << " s " << cs.s << " x " << x[0]);
        CHECK(std::abs(ball->covering(x, 0, 0) - static_cast<Real>(phi_mass(lo, hi))) <= 1e-12);
      }
    const Real at_mean[1] = {cs.m};
    CHECK(std::abs(ball->covering(at_mean, 0, 0) -
                   static_cast<Real>(phi_mass(-cs.r / cs.s, cs.r / cs.s))) <= 1e-12);
  }
  // A random walk with a drift of 1e10 per step: mean k * 1e10, sigma 0.1 sqrt(k).
  auto walk = make_random_ball(0, {0}, RandomCenter::random_walk({0.0}, {1e10}, 0.1, 3), 0.2);
  const Real x[1] = {3e10 + 0.25};
  const long double s3 = 0.1L * std::sqrt(3.0L);
  CHECK(std::abs(walk->covering(x, 0, 3) - static_cast<Real>(phi_mass(0.05L / s3, 0.45L / s3))) <=
        1e-12);
}

TEST_CASE("A distant random ball in 2-D and 3-D agrees with Boost's series and sampling",
          "[sets][random-sets][regression]") {
  // Where Boost's series still holds (lambda = 1e8 < 2^32), it is the reference; beyond it
  // (lambda = 1e20), 200 000 sampled centers (4 standard errors).
  for (Index d : {2, 3}) {
    RandomCenter c;
    c.mean = {std::vector<Real>(static_cast<std::size_t>(d), 0.0)};
    c.sigma = {1.0};
    std::vector<Index> axes;
    for (Index i = 0; i < d; ++i)
      axes.push_back(i);
    for (Real r : {1e4 - 3.0, 1e4 - 0.5, 1e4, 1e4 + 0.25, 1e4 + 2.0}) {
      auto ball = make_random_ball(0, axes, c, r);
      Real x[3] = {1e4, 0, 0};  // lambda = 1e8, r^2 exact in double
      boost::math::non_central_chi_squared_distribution<Real> nc(static_cast<Real>(d), 1e8);
      INFO("d " << d << " r " << r);
      CHECK(std::abs(ball->covering(x, 0, 0) - boost::math::cdf(nc, r * r)) <= 1e-12);
    }
    c.sigma = {1e-10};
    for (Real r : {1.0 - 1e-10, 1.0 + 2e-10}) {
      auto ball = make_random_ball(0, axes, c, r);
      Real x[3] = {1.0, 0, 0};  // lambda = 1e20
      // In sigma units: |x - c|^2 <= r^2 iff z1^2 + ... + zd^2 - 2 delta z1 <= (rho - delta)(rho +
      // delta), with delta = 1e10 and rho - delta = (r - 1) / sigma exact (Sterbenz).
      const Real ab = ((r - 1.0) / 1e-10) * ((r + 1.0) / 1e-10);
      std::mt19937_64 rng(7);
      std::normal_distribution<Real> z;
      int hits = 0;
      const int n = 200000;
      for (int i = 0; i < n; ++i) {
        const Real z1 = z(rng);
        Real q = z1 * z1 - 2e10 * z1;
        for (Index a = 1; a < d; ++a) {
          const Real za = z(rng);
          q += za * za;
        }
        hits += q <= ab;
      }
      const Real p = static_cast<Real>(hits) / n;
      INFO("d " << d << " r " << r << " sampled " << p);
      CHECK(std::abs(ball->covering(x, 0, 0) - p) <= 4 * 0.5 / std::sqrt(n));
    }
  }
}
