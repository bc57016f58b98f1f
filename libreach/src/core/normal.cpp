// SPDX-License-Identifier: Apache-2.0
#include "reach/core/normal.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <boost/math/quadrature/gauss.hpp>
#include <boost/math/special_functions/erf.hpp>

#include "reach/core/error.h"

namespace reach {

Real normal_quantile(Real p) {
  if (p <= 0) return -INFINITY;
  if (p >= 1) return INFINITY;
  // In double precision: Boost's default policy evaluates erfc_inv in long double, which made
  // it most of the cost of sampling an evader (issue 9); its double rational approximations
  // are accurate to a few ulp.
  using DoublePolicy = boost::math::policies::policy<boost::math::policies::promote_double<false>>;
  return -M_SQRT2 * boost::math::erfc_inv(2 * p, DoublePolicy());
}

namespace {

// AS 241's three rational approximations, its coefficients as published (checked against
// Boost's erfc_inv by tests/model/test_noise.cpp, which a mistyped digit would fail).
inline Real as241_central(Real q) {  // |q| <= 0.425, q = p - 0.5
  const Real r = 0.180625 - q * q;
  return q *
         (((((((r * 2509.0809287301226727 + 33430.575583588128105) * r + 67265.770927008700853) *
                  r +
              45921.953931549871457) *
                 r +
             13731.693765509461125) *
                r +
            1971.5909503065514427) *
               r +
           133.14166789178437745) *
              r +
          3.387132872796366608) /
         (((((((r * 5226.495278852854561 + 28729.085735721942674) * r + 39307.89580009271061) * r +
              21213.794301586595867) *
                 r +
             5394.1960214247511077) *
                r +
            687.1870074920579083) *
               r +
           42.313330701600911252) *
              r +
          1.0);
}

Real as241_tail(Real p) {  // |p - 0.5| > 0.425, or NaN
  if (p <= 0) return -INFINITY;
  if (p >= 1) return INFINITY;
  const Real q = p - 0.5;
  Real r = std::sqrt(-std::log(q < 0 ? p : 1 - p));
  Real v;
  if (r <= 5) {
    r -= 1.6;
    v = (((((((r * 7.7454501427834140764e-4 + 0.0227238449892691845833) * r +
              0.24178072517745061177) *
                 r +
             1.27045825245236838258) *
                r +
            3.64784832476320460504) *
               r +
           5.7694972214606914055) *
              r +
          4.6303378461565452959) *
             r +
         1.42343711074968357734) /
        (((((((r * 1.05075007164441684324e-9 + 5.475938084995344946e-4) * r +
              0.0151986665636164571966) *
                 r +
             0.14810397642748007459) *
                r +
            0.68976733498510000455) *
               r +
           1.6763848301838038494) *
              r +
          2.05319162663775882187) *
             r +
         1.0);
  } else {
    r -= 5;
    v = (((((((r * 2.01033439929228813265e-7 + 2.71155556874348757815e-5) * r +
              0.0012426609473880784386) *
                 r +
             0.026532189526576123093) *
                r +
            0.29656057182850489123) *
               r +
           1.7848265399172913358) *
              r +
          5.4637849111641143699) *
             r +
         6.6579046435011037772) /
        (((((((r * 2.04426310338993978564e-15 + 1.4215117583164458887e-7) * r +
              1.8463183175100546818e-5) *
                 r +
             7.868691311456132591e-4) *
                r +
            0.0148753612908506148525) *
               r +
           0.13692988092273580531) *
              r +
          0.59983220655588793769) *
             r +
         1.0);
  }
  return q < 0 ? -v : v;
}

}  // namespace

void normal_quantiles(std::span<const Real> p, std::span<Real> z) {
  REACH_THROW_UNLESS(
      p.size() == z.size(), ArgumentError,
      "normal_quantiles: " << p.size() << " probabilities for " << z.size() << " results");
  // In chunks of 64 (z may be p itself): every lane through the central branch first (a plain
  // loop, vectorised), then the few outside it again through the tails.
  constexpr std::size_t kChunk = 64;
  std::array<Real, kChunk> in{};
  for (std::size_t first = 0; first < p.size(); first += kChunk) {
    const std::size_t n = std::min(kChunk, p.size() - first);
    std::copy_n(p.begin() + static_cast<std::ptrdiff_t>(first), n, in.begin());
    Real* out = z.data() + first;
    for (std::size_t i = 0; i < n; ++i)
      out[i] = as241_central(in[i] - 0.5);
    for (std::size_t i = 0; i < n; ++i)
      if (!(std::fabs(in[i] - 0.5) <= 0.425)) out[i] = as241_tail(in[i]);
  }
}

namespace {

// Gauss-Legendre nodes and weights mapped from [-1, 1] to [0, 2] (both halves), for the
// integrals of bivariate_normal_upper.
template <unsigned N>
struct MappedRule {
  std::array<double, N> x{}, w{};
  MappedRule() {
    using Rule = boost::math::quadrature::gauss<double, N>;
    const auto& a = Rule::abscissa();
    const auto& wt = Rule::weights();
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i] == 0) continue;  // N is even: no node at 0
      x[n] = 1 - a[i];
      w[n++] = wt[i];
      x[n] = 1 + a[i];
      w[n++] = wt[i];
    }
  }
};

template <unsigned N>
const MappedRule<N>& mapped_rule() {
  static const MappedRule<N> rule;
  return rule;
}

// Sum of w_i f(x_i) over the rule chosen for |rho| (Genz: 6 points below 0.3, 12 below 0.75,
// 20 otherwise).
template <class F>
double legendre_sum(double abs_rho, F&& f) {
  auto sum = [&](const auto& rule) {
    double s = 0;
    for (std::size_t i = 0; i < rule.x.size(); ++i)
      s += rule.w[i] * f(rule.x[i]);
    return s;
  };
  if (abs_rho < 0.3) return sum(mapped_rule<6>());
  if (abs_rho < 0.75) return sum(mapped_rule<12>());
  return sum(mapped_rule<20>());
}

double upper_tail(double z) {
  return 0.5 * std::erfc(z * M_SQRT1_2);
}

}  // namespace

Real bivariate_normal_upper(Real h, Real k, Real rho) {
  if (std::isnan(h) || std::isnan(k) || std::isnan(rho)) return NAN;
  rho = std::clamp(rho, -1.0, 1.0);
  if (h == INFINITY || k == INFINITY) return 0;
  if (h == -INFINITY) return k == -INFINITY ? 1.0 : upper_tail(k);
  if (k == -INFINITY) return upper_tail(h);
  if (rho == 0) return upper_tail(h) * upper_tail(k);
  const double two_pi = 2 * M_PI;
  double hk = h * k;
  double p = 0;
  if (std::abs(rho) < 0.925) {
    // P = Phi(-h) Phi(-k) + 1/(2 pi) int_0^{asin rho} exp(-(h^2 + k^2 - 2 h k sin t) /
    // (2 cos^2 t)) dt, with t = (asin rho / 2) x for x in [0, 2].
    const double hs = (h * h + k * k) / 2, half_asin = std::asin(rho) / 2;
    const double integral = legendre_sum(std::abs(rho), [&](double x) {
      const double sn = std::sin(half_asin * x);
      return std::exp((sn * hk - hs) / (1 - sn * sn));
    });
    p = integral * half_asin / two_pi + upper_tail(h) * upper_tail(k);
  } else {
    // Near |rho| = 1 the integrand is singular at the end point; Genz integrates in
    // x = sqrt(1 - r^2) after subtracting the first terms of its expansion, which are
    // integrated in closed form (the terms with a and b below).
    if (rho < 0) {
      k = -k;
      hk = -hk;
    }
    if (std::abs(rho) < 1) {
      const double as = 1 - rho * rho;
      double a = std::sqrt(as);
      const double bs = (h - k) * (h - k);
      const double c = (4 - hk) / 8, d = (12 - hk) / 80;
      double asr = -(bs / as + hk) / 2;
      double leading = 0;
      if (asr > -100)
        leading = a * std::exp(asr) * (1 - c * (bs - as) * (1 - d * bs) / 3 + c * d * as * as);
      if (hk > -100) {
        const double b = std::sqrt(bs);
        const double sp = std::sqrt(two_pi) * upper_tail(b / a);
        leading -= std::exp(-hk / 2) * sp * b * (1 - c * bs * (1 - d * bs) / 3);
      }
      a /= 2;
      const double integral = legendre_sum(1.0, [&](double x) {
        const double xs = (a * x) * (a * x);
        const double e = -(bs / xs + hk) / 2;
        if (!(e > -100)) return 0.0;
        const double sp = 1 + c * xs * (1 + 5 * d * xs);
        const double rs = std::sqrt(1 - xs);
        const double ep = std::exp(-(hk / 2) * xs / ((1 + rs) * (1 + rs))) / rs;
        return std::exp(e) * (sp - ep);
      });
      p = (a * integral - leading) / two_pi;
    }
    if (rho > 0) {
      p += upper_tail(std::max(h, k));
    } else if (h >= k) {
      p = -p;
    } else {
      const double between =
          h < 0 ? upper_tail(-k) - upper_tail(-h) : upper_tail(h) - upper_tail(k);
      p = between - p;
    }
  }
  return std::clamp(p, 0.0, 1.0);
}

}  // namespace reach
