// SPDX-License-Identifier: Apache-2.0
// Independent references for Gaussian box probabilities: long-double adaptive Gauss-Kronrod
// quadrature of one-dimensional integrals (a different formula and precision from the library's).
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include <boost/math/constants/constants.hpp>
#include <boost/math/quadrature/gauss_kronrod.hpp>

namespace reach::test {

using Long = long double;
inline Long upper_tail_l(Long z) {
  return 0.5L * std::erfc(z / std::sqrt(2.0L));
}
inline Long interval_l(Long a, Long b) {  // P(a < Z < b), from the side that avoids cancellation
  if (a >= 0) return upper_tail_l(a) - upper_tail_l(b);
  if (b <= 0) return upper_tail_l(-b) - upper_tail_l(-a);
  return 1 - upper_tail_l(-a) - upper_tail_l(b);
}
template <class F>
Long integrate_l(F f, Long lo, Long hi) {
  return boost::math::quadrature::gauss_kronrod<Long, 61>::integrate(f, lo, hi, 12, 1e-16L);
}
inline Long clip(Long x) {
  return std::clamp<Long>(x, -40, 40);
}
// P(a1 < X < b1, a2 < Y < b2) for standard normals with correlation r:
// int_{a1}^{b1} phi(x) P(a2 < Y < b2 | X = x) dx, Y | X = x ~ N(r x, 1 - r^2).
inline Long standard_box_reference(Long a1, Long b1, Long a2, Long b2, Long r) {
  const Long s = std::sqrt(1 - r * r);
  auto f = [&](Long x) {
    return std::exp(-x * x / 2) / std::sqrt(2 * boost::math::constants::pi<Long>()) *
           interval_l((a2 - r * x) / s, (b2 - r * x) / s);
  };
  return integrate_l(f, clip(a1), clip(b1));
}
inline Long box_reference(const Eigen::Matrix2d& cov, const Eigen::Vector2d& a,
                          const Eigen::Vector2d& b) {
  const Long s1 = std::sqrt(static_cast<Long>(cov(0, 0))),
             s2 = std::sqrt(static_cast<Long>(cov(1, 1)));
  return standard_box_reference(a(0) / s1, b(0) / s1, a(1) / s2, b(1) / s2, cov(0, 1) / (s1 * s2));
}
// X_i = sqrt(rho) Z + sqrt(1 - rho) E_i (rho >= 0): P(a < X < b) = int phi(z) prod_i
// P(a_i < X_i < b_i | Z = z) dz.
inline Long equicorrelated_reference(Long rho, const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  auto f = [&](Long z) {
    Long p = std::exp(-z * z / 2) / std::sqrt(2 * boost::math::constants::pi<Long>());
    for (Eigen::Index i = 0; i < a.size(); ++i)
      p *= interval_l((a(i) - std::sqrt(rho) * z) / std::sqrt(1 - rho),
                      (b(i) - std::sqrt(rho) * z) / std::sqrt(1 - rho));
    return p;
  };
  return integrate_l(f, -40, 40);
}

}  // namespace reach::test
