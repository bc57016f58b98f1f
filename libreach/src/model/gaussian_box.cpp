// SPDX-License-Identifier: Apache-2.0
// Box probabilities of correlated Gaussian noise (see noise.h for the methods and their errors).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/LU>
#include <boost/math/quadrature/gauss_kronrod.hpp>

#include "reach/core/error.h"
#include "reach/core/normal.h"
#include "reach/model/noise.h"

namespace reach {

namespace {

// Richtmyer generators: fractional parts of the square roots of the first primes.
constexpr std::array<int, 25> kPrimes = {2,  3,  5,  7,  11, 13, 17, 19, 23, 29, 31, 37, 41,
                                         43, 47, 53, 59, 61, 67, 71, 73, 79, 83, 89, 97};
constexpr int kShifts = 10;
constexpr double kErrorFactor = 3.5;  // standard errors in the reported estimate
constexpr long kMaxEvaluations = 1L << 20;

BoxProbability bivariate_box(const Eigen::MatrixXd& cov, const Eigen::VectorXd& a,
                             const Eigen::VectorXd& b) {
  const double s1 = std::sqrt(cov(0, 0)), s2 = std::sqrt(cov(1, 1));
  double rho = cov(0, 1) / (s1 * s2);
  double a1 = a(0) / s1, b1 = b(0) / s1, a2 = a(1) / s2, b2 = b(1) / s2;
  // Reflect an axis whose box lies mostly below the mean: the corner values are then small tail
  // probabilities rather than numbers near 1 whose differences cancel.
  auto reflect = [&rho](double& lo, double& hi) {
    if (lo + hi >= 0 || (lo == -INFINITY && hi == INFINITY)) return;
    const double t = lo;
    lo = -hi;
    hi = -t;
    rho = -rho;
  };
  reflect(a1, b1);
  reflect(a2, b2);
  if (!(a1 < b1) || !(a2 < b2)) return {};
  const double p = bivariate_normal_upper(a1, a2, rho) - bivariate_normal_upper(b1, a2, rho) -
                   bivariate_normal_upper(a1, b2, rho) + bivariate_normal_upper(b1, b2, rho);
  return {std::clamp(p, 0.0, 1.0), 4 * kBivariateNormalError};
}

// d = 3: the outer variable (the one with the smallest interval probability, as in Genz's
// reordering) by adaptive Gauss-Kronrod quadrature, the other two given it by the bivariate box.
BoxProbability trivariate_box(const Eigen::MatrixXd& cov, const Eigen::VectorXd& a,
                              const Eigen::VectorXd& b, Real tolerance) {
  int outer = 0;
  double smallest = INFINITY;
  for (int i = 0; i < 3; ++i) {
    const double s = std::sqrt(cov(i, i)), p = normal_interval(a(i) / s, b(i) / s);
    if (p < smallest) {
      smallest = p;
      outer = i;
    }
  }
  if (smallest == 0) return {};
  const int i1 = outer == 0 ? 1 : 0, i2 = outer == 2 ? 1 : 2;
  const double s = std::sqrt(cov(outer, outer));
  // (X_i1, X_i2) | X_outer = s t ~ N(beta t, C).
  const Eigen::Vector2d beta(cov(i1, outer) / s, cov(i2, outer) / s);
  Eigen::Matrix2d conditional;
  conditional << cov(i1, i1), cov(i1, i2), cov(i2, i1), cov(i2, i2);
  conditional -= beta * beta.transpose();
  REACH_THROW_UNLESS(
      conditional(0, 0) > 0 && conditional(1, 1) > 0 && conditional.determinant() > 0, ModelError,
      "correlated noise: covariance is numerically singular");
  const Eigen::Vector2d lo(a(i1), a(i2)), hi(b(i1), b(i2));
  auto f = [&](double t) {
    const Eigen::Vector2d m = beta * t;
    return std::exp(-0.5 * t * t) / std::sqrt(2 * M_PI) *
           bivariate_box(conditional, lo - m, hi - m).value;
  };
  // Beyond 38 standard deviations the density is below 1e-314.
  const double t0 = std::max(a(outer) / s, -38.0), t1 = std::min(b(outer) / s, 38.0);
  double estimate = 0;
  const double value = boost::math::quadrature::gauss_kronrod<double, 31>::integrate(
      f, t0, t1, 15, std::max(tolerance, 1e-15), &estimate);
  // The inner boxes' errors integrate to at most their bound times the outer mass.
  return {std::clamp(value, 0.0, 1.0), estimate + 4 * kBivariateNormalError * smallest};
}

// Genz's separation of variables after reordering: the variables are taken in the order that
// puts the smallest expected conditional interval probability first (Genz and Bretz 2009,
// sec. 4.1.3), which makes the integrand flattest in the remaining coordinates.
class SeparatedIntegrand {
 public:
  SeparatedIntegrand(const Eigen::MatrixXd& cov, Eigen::VectorXd a, Eigen::VectorXd b)
      : d_(static_cast<int>(cov.rows())), a_(std::move(a)), b_(std::move(b)) {
    Eigen::MatrixXd S = cov;
    L_ = Eigen::MatrixXd::Zero(d_, d_);
    std::vector<double> y(static_cast<std::size_t>(d_), 0.0);
    for (int i = 0; i < d_; ++i) {
      int best = i;
      double best_p = INFINITY, best_sd = 0, best_s = 0;
      for (int j = i; j < d_; ++j) {
        double v = S(j, j), s = 0;
        for (int k = 0; k < i; ++k) {
          v -= L_(j, k) * L_(j, k);
          s += L_(j, k) * y[static_cast<std::size_t>(k)];
        }
        const double sd = std::sqrt(std::max(v, 0.0));
        const double p = sd > 0 ? normal_interval((a_(j) - s) / sd, (b_(j) - s) / sd)
                                : (a_(j) <= s && s < b_(j) ? 1.0 : 0.0);
        if (p < best_p) {
          best = j;
          best_p = p;
          best_sd = sd;
          best_s = s;
        }
      }
      if (best != i) {
        S.row(i).swap(S.row(best));
        S.col(i).swap(S.col(best));
        L_.row(i).swap(L_.row(best));
        std::swap(a_(i), a_(best));
        std::swap(b_(i), b_(best));
      }
      REACH_THROW_UNLESS(best_sd > 0, ModelError,
                         "correlated noise: covariance is numerically singular");
      L_(i, i) = best_sd;
      for (int j = i + 1; j < d_; ++j) {
        double v = S(j, i);
        for (int k = 0; k < i; ++k)
          v -= L_(j, k) * L_(i, k);
        L_(j, i) = v / best_sd;
      }
      // The conditional mean of the truncated standard normal of variable i.
      const double lo = (a_(i) - best_s) / best_sd, hi = (b_(i) - best_s) / best_sd;
      const double mass = normal_interval(lo, hi);
      auto density = [](double z) { return std::isfinite(z) ? std::exp(-0.5 * z * z) : 0.0; };
      y[static_cast<std::size_t>(i)] =
          mass > 0 ? (density(lo) - density(hi)) / (std::sqrt(2 * M_PI) * mass)
                   : (std::isfinite(lo) ? lo : (std::isfinite(hi) ? hi : 0.0));
    }
    z_.resize(static_cast<std::size_t>(d_));
  }

  int dimension() const { return d_; }

  // The integrand at w in [0, 1]^(d-1).
  double operator()(const double* w) {
    double value = 1;
    for (int i = 0; i < d_; ++i) {
      double s = 0;
      for (int j = 0; j < i; ++j)
        s += L_(i, j) * z_[static_cast<std::size_t>(j)];
      const double lo = (a_(i) - s) / L_(i, i), hi = (b_(i) - s) / L_(i, i);
      const double e = normal_interval(lo, hi);
      value *= e;
      if (value == 0) return 0;
      if (i + 1 < d_) {
        const double t = w[i];
        const double p = normal_cdf(lo) + t * e;
        // Near 1, work from the upper tail to keep precision.
        z_[static_cast<std::size_t>(i)] =
            p < 0.5 ? normal_quantile(std::max(p, std::numeric_limits<double>::min()))
                    : -normal_quantile(std::max(0.5 * std::erfc(hi * M_SQRT1_2) + (1 - t) * e,
                                                std::numeric_limits<double>::min()));
      }
    }
    return value;
  }

 private:
  int d_;
  Eigen::VectorXd a_, b_;
  Eigen::MatrixXd L_;
  std::vector<double> z_;
};

BoxProbability lattice_box(const Eigen::MatrixXd& cov, const Eigen::VectorXd& a,
                           const Eigen::VectorXd& b, Real tolerance) {
  SeparatedIntegrand f(cov, a, b);
  const int m = f.dimension() - 1;
  std::array<double, kPrimes.size()> generator{};
  for (int j = 0; j < m; ++j)
    generator[static_cast<std::size_t>(j)] =
        std::fmod(std::sqrt(kPrimes[static_cast<std::size_t>(j)]), 1.0);
  // Fixed shifts: the result is deterministic.
  std::mt19937_64 rng(0x9e3779b97f4a7c15ULL);
  std::array<std::array<double, kPrimes.size()>, kShifts> shift{};
  for (auto& s : shift)
    for (int j = 0; j < m; ++j)
      s[static_cast<std::size_t>(j)] = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  std::array<double, kShifts> sums{};
  std::vector<double> w(static_cast<std::size_t>(std::max(m, 1)));
  long n = 0, next = 64;
  BoxProbability out;
  while (true) {
    for (; n < next; ++n)
      for (int r = 0; r < kShifts; ++r) {
        for (int j = 0; j < m; ++j) {
          const double x =
              std::fmod(static_cast<double>(n + 1) * generator[static_cast<std::size_t>(j)] +
                            shift[static_cast<std::size_t>(r)][static_cast<std::size_t>(j)],
                        1.0);
          w[static_cast<std::size_t>(j)] = std::abs(2 * x - 1);  // baker's transform
        }
        sums[static_cast<std::size_t>(r)] += f(w.data());
      }
    double mean = 0, var = 0;
    for (double s : sums)
      mean += s / static_cast<double>(n);
    mean /= kShifts;
    for (double s : sums)
      var += (s / static_cast<double>(n) - mean) * (s / static_cast<double>(n) - mean);
    var /= kShifts * (kShifts - 1);
    out = {std::clamp(mean, 0.0, 1.0), kErrorFactor * std::sqrt(var)};
    if (out.error <= tolerance || 2 * next * kShifts > kMaxEvaluations) break;
    next *= 2;
  }
  return out;
}

}  // namespace

BoxProbability gaussian_box_probability(const CorrelatedGaussianNoise& noise,
                                        const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                        Real tolerance) {
  const Eigen::MatrixXd& cov = noise.covariance;
  const auto d = cov.rows();
  REACH_THROW_UNLESS(
      a.size() == d && b.size() == d, ModelError,
      "gaussian_box_probability: box of dimension " << a.size() << " for noise of " << d);
  REACH_THROW_UNLESS(d >= 1 && d <= static_cast<Eigen::Index>(kPrimes.size()) + 1, UnsupportedError,
                     "correlated Gaussian noise on " << d << " axes (at most " << kPrimes.size() + 1
                                                     << " supported)");
  for (Eigen::Index i = 0; i < d; ++i)
    if (!(a(i) < b(i))) return {};
  if (d == 1) {
    const double s = std::sqrt(cov(0, 0));
    return {normal_interval(a(0) / s, b(0) / s), 0.0};
  }
  if (d == 2) return bivariate_box(cov, a, b);
  if (d == 3) return trivariate_box(cov, a, b, tolerance);
  return lattice_box(cov, a, b, tolerance);
}

}  // namespace reach
