// SPDX-License-Identifier: Apache-2.0
// Standard normal probabilities computed without cancellation in the tails.
#pragma once

#include <cmath>
#include <span>

#include "reach/core/types.h"

namespace reach {

/// P(Z <= z) for Z ~ N(0, 1).
inline Real normal_cdf(Real z) {
  return 0.5 * std::erfc(-z * M_SQRT1_2);
}

/// P(a <= Z < b) for Z ~ N(0, 1), a <= b; infinite bounds allowed. Uses the upper tail when both
/// bounds are positive (and the lower tail when both are negative), so tiny far-tail cell
/// probabilities keep their relative accuracy instead of cancelling to 0.
inline Real normal_interval(Real a, Real b) {
  if (!(a < b)) return 0.0;
  if (a >= 0) return 0.5 * (std::erfc(a * M_SQRT1_2) - std::erfc(b * M_SQRT1_2));
  if (b <= 0) return 0.5 * (std::erfc(-b * M_SQRT1_2) - std::erfc(-a * M_SQRT1_2));
  return 1.0 - 0.5 * (std::erfc(-a * M_SQRT1_2) + std::erfc(b * M_SQRT1_2));
}

/// z with P(Z <= z) = p, p in (0, 1) (Boost.Math's inverse complementary error function).
Real normal_quantile(Real p);

/// normal_quantile of every p[i] into z[i] (equal sizes; z may be p), for batches of draws:
/// Wichura's algorithm AS 241, PPND16 (Applied Statistics 37 (1988) 477-484), rational
/// approximations accurate to about 1e-16 relative. Its central branch (0.075 <= p <= 0.925, 85% of
/// uniform draws) is straight-line arithmetic that the compiler vectorises across the batch; the
/// tails take a logarithm each. Where normal_quantile's calls and branches are most of the time
/// (the evader sampler, issue 9) this is 3-4x faster. It agrees with normal_quantile to a few ulp
/// (tests/model/test_noise.cpp), so results that depend on the draws only through
/// comparisons, such as histograms, are the same but for a draw within ulps of an edge.
void normal_quantiles(std::span<const Real> p, std::span<Real> z);

/// P(X > h, Y > k) for standard normals X, Y with correlation rho in [-1, 1]; h, k may be
/// infinite. Genz's algorithm (A. Genz, "Numerical computation of rectangular bivariate and
/// trivariate normal and t probabilities", Statistics and Computing 14 (2004) 251-260): the
/// Drezner-Wesolowsky integral over the correlation by 6-, 12- or 20-point Gauss-Legendre for
/// |rho| < 0.925, and for |rho| near 1 the integral around the singular point with its leading
/// terms taken out. Its absolute error is below kBivariateNormalError.
Real bivariate_normal_upper(Real h, Real k, Real rho);

/// Bound on the absolute error of bivariate_normal_upper. Genz reports double-precision accuracy
/// (about 1e-15); tests/model/test_noise.cpp measures it against an independent long-double
/// adaptive integration over rho up to +-0.9999 and finds at most 2e-15.
inline constexpr Real kBivariateNormalError = 1e-14;

}  // namespace reach
