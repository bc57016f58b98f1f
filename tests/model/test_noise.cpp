// SPDX-License-Identifier: Apache-2.0
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "../support/gaussian_reference.h"
#include "reach/core/error.h"
#include "reach/core/normal.h"
#include "reach/model/noise.h"

using namespace reach;
using Catch::Matchers::Contains;

TEST_CASE("normal_interval keeps relative accuracy in the far tails", "[model][noise]") {
  // Closed forms: P(Z >= 0) = 1/2; P(-1.96 <= Z < 1.96) = 0.9500042097 (tables).
  CHECK(normal_interval(0, INFINITY) == Approx(0.5).epsilon(1e-15));
  CHECK(normal_interval(-1.96, 1.96) == Approx(0.9500042097).epsilon(1e-9));
  // P(Z >= 10) = 7.6198530241605e-24 (erfc(10/sqrt 2)/2): a 1 - Phi formula would give 0.
  CHECK(normal_interval(10, INFINITY) == Approx(7.6198530241605e-24).epsilon(1e-10));
  CHECK(normal_interval(-INFINITY, -10) == Approx(7.6198530241605e-24).epsilon(1e-10));
  CHECK(normal_interval(1, 1) == 0);
  CHECK(normal_quantile(0.975) == Approx(1.959963984540054).epsilon(1e-13));
  CHECK(normal_quantile(1e-20) == Approx(-9.262340089798408).epsilon(1e-10));
}

TEST_CASE("normal_quantiles (AS 241, in batches) agrees with normal_quantile", "[model][noise]") {
  // Boost's erfc_inv (normal_quantile) and AS 241 are independent approximations, each accurate
  // to a few ulp: they must agree to a few ulp everywhere, and both invert erfc (normal_cdf).
  std::vector<Real> p = {1e-300,    1e-100, 1e-20,     1.3e-11, 1.4e-11,  1e-5,       0.01,
                         0.0749999, 0.075,  0.0750001, 0.2,     0.4999,   0.5,        0.5001,
                         0.7,       0.925,  0.9250001, 0.99,    1 - 1e-9, 1 - 0x1p-53};
  std::mt19937_64 rng(7);
  for (int i = 0; i < 100000; ++i)
    p.push_back((static_cast<Real>(rng() >> 11) + 0.5) * 0x1p-53);
  for (int e = 1; e <= 1000; ++e)
    p.push_back(std::pow(10.0, -0.3 * e));  // down to 1e-300: both tail branches
  std::vector<Real> z(p.size());
  normal_quantiles(p, z);
  double worst_ulp = 0, worst_cdf = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Real ref = normal_quantile(p[i]);
    const Real ulp = std::nextafter(std::abs(ref), INFINITY) - std::abs(ref);
    worst_ulp = std::max(worst_ulp, std::abs(z[i] - ref) / ulp);
    if (p[i] < 1e-300 || p[i] > 1 - 1e-15) continue;
    worst_cdf = std::max(worst_cdf, std::abs(normal_cdf(z[i]) / p[i] - 1));
  }
  CHECK(worst_ulp <= 8);
  CHECK(worst_cdf < 1e-12);  // d log Phi / dz is up to 37 at p = 1e-300: 1e-12 allows 10 ulp of z
  CHECK(z[12] == 0);         // p = 0.5
  std::vector<Real> edge = {0, 1, NAN}, out(3);
  normal_quantiles(edge, out);
  CHECK(out[0] == -INFINITY);
  CHECK(out[1] == INFINITY);
  CHECK(std::isnan(out[2]));
  CHECK_THROWS_AS(normal_quantiles(edge, std::span<Real>(out).first(2)), Error);
}

using namespace reach::test;

TEST_CASE("Bivariate normal: Genz's algorithm against an independent integral", "[model][noise]") {
  // The reference itself against the orthant closed form P(X > 0, Y > 0) = 1/4 + asin(r)/(2 pi).
  for (Real r : {-0.9999, -0.5, 0.3, 0.999})
    CHECK(std::abs(standard_box_reference(0, INFINITY, 0, INFINITY, r) -
                   (0.25L + std::asin(static_cast<Long>(r)) /
                                (2 * boost::math::constants::pi<Long>()))) < 1e-17L);
  double worst = 0;
  for (Real rho : {-0.9999, -0.999, -0.99, -0.93, -0.8, -0.5, -0.1, 0.1, 0.29, 0.31, 0.5, 0.74,
                   0.76, 0.9, 0.924, 0.926, 0.99, 0.999, 0.9999})
    for (Real h : {-4.0, -1.5, -0.2, 0.0, 0.5, 2.0, 3.7})
      for (Real k : {-3.0, -0.7, 0.0, 0.4, 1.9, 5.0}) {
        const Long ref = standard_box_reference(h, INFINITY, k, INFINITY, rho);
        const double err = static_cast<double>(std::abs(bivariate_normal_upper(h, k, rho) - ref));
        worst = std::max(worst, err);
        INFO("h " << h << " k " << k << " rho " << rho);
        REQUIRE(err <= kBivariateNormalError);
      }
  // The documented figure (core/normal.h): the largest error seen here.
  CHECK(worst <= 2e-15);
  CHECK(bivariate_normal_upper(-INFINITY, 1.0, 0.7) == Approx(normal_interval(1.0, INFINITY)));
  CHECK(bivariate_normal_upper(INFINITY, 1.0, 0.7) == 0);
}

TEST_CASE("Correlated box probabilities against closed forms and independent integrals",
          "[model][noise]") {
  SECTION("d = 2 at rho = 0.999: the box [-5, 5] x [1.0, 1.3]") {
    // Issue 8's case: the former tensor rule gave 0.0613627; the true value is 0.0618548.
    Eigen::Matrix2d cov;
    cov << 1, 0.999, 0.999, 1;
    const auto n = CorrelatedGaussianNoise::make(cov);
    const Eigen::Vector2d a(-5, 1.0), b(5, 1.3);
    const BoxProbability p = gaussian_box_probability(n, a, b);
    const Long ref = box_reference(cov, a, b);
    CHECK(std::abs(p.value - 0.0618548) < 5e-8);
    CHECK(std::abs(p.value - ref) <= p.error);
    CHECK(p.error == 4 * kBivariateNormalError);
  }
  SECTION("d = 2, general covariances and boxes, every orientation") {
    double worst = 0;
    for (Real rho : {-0.999, -0.6, 0.2, 0.95, 0.999})
      for (Real x : {-3.0, -0.5, 0.25, 2.0})
        for (Real y : {-2.5, -0.1, 1.2}) {
          Eigen::Matrix2d cov;
          cov << 0.04, rho * 0.2 * 0.3, rho * 0.2 * 0.3, 0.09;
          const auto n = CorrelatedGaussianNoise::make(cov);
          const Eigen::Vector2d a(0.2 * x, 0.3 * y), b(0.2 * x + 0.05, 0.3 * y + 0.2);
          const BoxProbability p = gaussian_box_probability(n, a, b);
          const double err = static_cast<double>(std::abs(p.value - box_reference(cov, a, b)));
          worst = std::max(worst, err);
          INFO("rho " << rho << " box at " << a.transpose());
          REQUIRE(err <= p.error);
        }
    CHECK(worst < 1e-14);
  }
  SECTION("d = 3 diagonal: the product of the marginals") {
    CorrelatedGaussianNoise n;
    n.covariance = Eigen::Vector3d(0.25, 1.0, 4.0).asDiagonal();
    n = CorrelatedGaussianNoise::make(n.covariance);
    Eigen::Vector3d a(-0.3, 0.1, -INFINITY), b(0.2, 1.5, 1.0);
    const Real expected =
        normal_interval(-0.6, 0.4) * normal_interval(0.1, 1.5) * normal_interval(-INFINITY, 0.5);
    CHECK(gaussian_box_probability(n, a, b).value == Approx(expected).epsilon(1e-13));
  }
  SECTION("d = 3 orthant: 1/8 + (asin r12 + asin r13 + asin r23) / (4 pi)") {
    Eigen::Matrix3d cov;
    cov << 1, 0.5, 0.2, 0.5, 1, 0.3, 0.2, 0.3, 1;
    const auto n = CorrelatedGaussianNoise::make(cov);
    Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Constant(INFINITY);
    const Real expected = 0.125 + (std::asin(0.5) + std::asin(0.2) + std::asin(0.3)) / (4 * M_PI);
    const BoxProbability p = gaussian_box_probability(n, a, b);
    CHECK(std::abs(p.value - expected) <= p.error);
    CHECK(p.error <= 1e-12);
  }
  SECTION("d = 3 and 4 equicorrelated up to rho = 0.999, against the one-factor integral") {
    for (int d : {3, 4})
      for (Real rho : {0.3, 0.9, 0.99, 0.999}) {
        Eigen::MatrixXd cov = Eigen::MatrixXd::Constant(d, d, rho);
        cov.diagonal().setOnes();
        const auto n = CorrelatedGaussianNoise::make(cov);
        Eigen::VectorXd a(d), b(d);
        for (int i = 0; i < d; ++i) {
          a(i) = -0.4 + 0.3 * i;
          b(i) = a(i) + 0.5 + 0.1 * i;
        }
        const BoxProbability p = gaussian_box_probability(n, a, b);
        const Long ref = equicorrelated_reference(rho, a, b);
        INFO("d " << d << " rho " << rho << " p " << p.value << " error " << p.error);
        CHECK(std::abs(p.value - ref) <= p.error);
        // d = 3 by adaptive quadrature; d = 4 by the randomised lattice rule (an estimate).
        CHECK(p.error <= (d == 3 ? 1e-12 : 1e-6));
      }
  }
}

TEST_CASE("Noise parameters are validated", "[model][noise][errors]") {
  Eigen::Matrix2d not_pd;
  not_pd << 1, 2, 2, 1;
  CHECK_THROWS_WITH(CorrelatedGaussianNoise::make(not_pd), Contains("not positive definite"));
  Eigen::Matrix2d asym;
  asym << 1, 0.5, 0.1, 1;
  CHECK_THROWS_WITH(CorrelatedGaussianNoise::make(asym), Contains("symmetric"));
  CHECK_THROWS_WITH(CorrelatedGaussianNoise::make(Eigen::MatrixXd(2, 3)), Contains("square"));
  CHECK_THROWS_WITH(validate_noise(GaussianNoise{Eigen::Vector2d(0.1, -1)}, 2),
                    Contains("sigma[1] = -1"));
  CHECK_THROWS_WITH(validate_noise(GaussianNoise{Eigen::Vector2d(0.1, 1)}, 3),
                    Contains("acts on 2 axes, the state has 3"));
  DiscreteNoise d{Eigen::MatrixXd::Zero(2, 1), Eigen::Vector2d(0.5, 0.6)};
  CHECK_THROWS_WITH(validate_noise(d, 1), Contains("sum to 1.1, expected 1"));
}
