#include "reach/core/normal.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <boost/math/quadrature/gauss.hpp>
#include <boost/math/special_functions/erf.hpp>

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
