// SPDX-License-Identifier: Apache-2.0
// Internal to libreach (and its tests): the covering probability of a ball with a Gaussian
// center, P(|x - c| <= r) for c ~ N(m, s^2 I_d) and |x - m| = dist, for every distance, radius
// and sigma. Boost's noncentral chi-square series throws once lambda = (dist / s)^2 exceeds
// 2 * 2^31 (it rounds lambda / 2 to an int), and is slow long before.
#pragma once

#include <algorithm>
#include <cmath>

#include <boost/math/distributions/non_central_chi_squared.hpp>
#include <boost/math/quadrature/gauss_kronrod.hpp>
#include <boost/math/special_functions/gamma.hpp>

#include "reach/core/types.h"

namespace reach::detail {

// Q(z) = 1 - Phi(z), accurate in the upper tail.
inline Real normal_tail(Real z) {
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

// Phi(hi) - Phi(lo) for lo <= hi, as a difference of tails on the side away from 0, so that
// neither end cancels (absolute error a few 1e-17).
inline Real normal_mass(Real lo, Real hi) {
  if (lo >= 0) return std::max<Real>(0, normal_tail(lo) - normal_tail(hi));
  if (hi <= 0) return std::max<Real>(0, normal_tail(-hi) - normal_tail(-lo));
  return std::clamp<Real>(1 - normal_tail(-lo) - normal_tail(hi), 0, 1);
}

// Above this lambda the series is replaced by the integral below (Boost needs O(sqrt(lambda))
// terms and fails beyond 2^32).
inline constexpr Real kNoncentralSeriesLimit = 1e6;

// P(|x - c| <= r), decreasing in dist, for s > 0. Error bound (absolute), all paths < 1e-14,
// inside the 1e-13 slack that covering_range adds:
// - d = 1: exactly Phi((dist + r) / s) - Phi((dist - r) / s). dist - r is exact when the two are
//   within a factor 2 (Sterbenz), so each argument has a relative error <= 2 eps and the mass an
//   error <= 2 eps * max |z phi(z)| < 1e-16.
// - d >= 2, lambda <= 1e6: Boost's series (relative error ~ eps).
// - d >= 2 beyond: condition on the d - 1 transverse coordinates, whose norm u is chi(d - 1):
//   P = E[Phi(g(u)) - Phi(-sqrt(rho^2 - u^2) - delta)], g(u) = sqrt(rho^2 - u^2) - delta
//   = (a b - u^2) / (sqrt(rho^2 - u^2) + delta), rho = r / s, delta = dist / s, a = rho - delta
//   and b = rho + delta computed without cancellation as above. Truncating u at
//   sqrt(d - 1) + 38 drops < e^-722 (Gaussian concentration of the 1-Lipschitz |z|); the
//   Gauss-Kronrod tolerance is 1e-15 on a smooth integrand of total mass <= 1.
inline Real ball_probability(Index d, Real dist, Real r, Real s) {
  const Real a = (r - dist) / s, b = (r + dist) / s;
  if (d == 1) return normal_mass(-a, b);
  // s negligible beside the lengths: a flat boundary at signed distance a (limit of the
  // formula below as rho, delta -> infinity with a fixed).
  if (!std::isfinite(b)) return std::isnan(a) ? (dist <= r ? 1.0 : 0.0) : 1 - normal_tail(a);
  // g(u) <= a, and Phi(-40) underflows to 0.
  if (a < -40) return 0;
  const Real delta = dist / s, rho = r / s, lambda = delta * delta, t = rho * rho;
  if (lambda <= kNoncentralSeriesLimit && std::isfinite(t)) {
    if (lambda == 0) {
      boost::math::chi_squared_distribution<Real> chi(static_cast<Real>(d));
      return std::clamp<Real>(boost::math::cdf(chi, t), 0.0, 1.0);
    }
    boost::math::non_central_chi_squared_distribution<Real> nc(static_cast<Real>(d), lambda);
    return std::clamp<Real>(boost::math::cdf(nc, t), 0.0, 1.0);
  }
  const Real k = static_cast<Real>(d - 1);
  const Real log_norm = (k / 2 - 1) * std::log(2.0) + std::lgamma(k / 2);
  const Real ab = a * b;
  auto integrand = [&](Real u) -> Real {
    if (u >= rho) return 0;
    const Real w = std::sqrt((rho - u) * (rho + u));
    const Real g = (ab - u * u) / (w + delta);
    const Real h = std::max<Real>(0, (1 - normal_tail(g)) - normal_tail(w + delta));
    const Real log_density = (d == 2 ? 0 : (k - 1) * std::log(u)) - u * u / 2 - log_norm;
    return h * std::exp(log_density);
  };
  const Real upper = std::min(rho, std::sqrt(k) + 38);
  Real error = 0;
  const Real p = boost::math::quadrature::gauss_kronrod<Real, 61>::integrate(integrand, 0.0, upper,
                                                                             15, 1e-15, &error);
  return std::clamp<Real>(p, 0.0, 1.0);
}

}  // namespace reach::detail
