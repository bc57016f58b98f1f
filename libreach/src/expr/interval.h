// SPDX-License-Identifier: Apache-2.0
// Internal to libreach (Boost stays a private dependency). Closed intervals of reals with outward
// rounding, for sound bounds of functions over boxes
// (docs/bounds.md): the dynamics over a grid cell, switching probabilities, predicate sets.
//
// Arithmetic (+ - * /, sqrt, integer powers, abs, min, max) is Boost.Interval's with directed
// rounding (the FPU rounds down for lower ends and up for upper ends): the exact result of the
// operation on any points of the operands lies in the result. The elementary functions (exp,
// log, sin, cos, tan, their inverses and hyperbolic forms) are Boost.Interval's evaluated through
// the C library in directed rounding, then widened by kTranscendentalUlps units in the last
// place on each side: glibc documents at most 2 ulps of error for each of them, and the widening
// covers that (an assumption on the C library, stated in docs/bounds.md).
#pragma once

#include <cmath>
#include <limits>

#include <boost/numeric/interval.hpp>

#include "reach/core/types.h"

namespace reach {

/// Widening applied to the elementary functions' ends.
inline constexpr int kTranscendentalUlps = 4;

namespace interval_detail {

using Arith = boost::numeric::interval_lib::rounded_arith_std<Real>;
using Transc = boost::numeric::interval_lib::rounded_transc_std<Real, Arith>;

inline Real widen_down(Real y) {
  for (int i = 0; i < kTranscendentalUlps; ++i)
    y = std::nextafter(y, -std::numeric_limits<Real>::infinity());
  return y;
}
inline Real widen_up(Real y) {
  for (int i = 0; i < kTranscendentalUlps; ++i)
    y = std::nextafter(y, std::numeric_limits<Real>::infinity());
  return y;
}

// Boost's directed evaluation of the elementary functions, widened outward.
struct WidenedTransc : Transc {
#define REACH_WIDENED(f)                    \
  Real f##_down(const Real& x) {            \
    return widen_down(Transc::f##_down(x)); \
  }                                         \
  Real f##_up(const Real& x) {              \
    return widen_up(Transc::f##_up(x));     \
  }
  REACH_WIDENED(exp)
  REACH_WIDENED(log)
  REACH_WIDENED(sin)
  REACH_WIDENED(cos)
  REACH_WIDENED(tan)
  REACH_WIDENED(asin)
  REACH_WIDENED(acos)
  REACH_WIDENED(atan)
  REACH_WIDENED(sinh)
  REACH_WIDENED(cosh)
  REACH_WIDENED(tanh)
  REACH_WIDENED(asinh)
  REACH_WIDENED(acosh)
  REACH_WIDENED(atanh)
#undef REACH_WIDENED
};

using Policies =
    boost::numeric::interval_lib::policies<boost::numeric::interval_lib::save_state<WidenedTransc>,
                                           boost::numeric::interval_lib::checking_base<Real>>;

}  // namespace interval_detail

using Interval = boost::numeric::interval<Real, interval_detail::Policies>;

/// The interval [x, x].
inline Interval point_interval(Real x) {
  return Interval(x, x);
}

}  // namespace reach
