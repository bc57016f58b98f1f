// SPDX-License-Identifier: Apache-2.0
// Portable random variates: the same numbers from the same seed with every standard library.
// (std::normal_distribution and std::uniform_real_distribution are implementation-defined, so
// seeded results would differ between libstdc++, libc++ and MSVC; std::mt19937_64 itself is
// fully specified by the standard.) Each variate consumes exactly one 64-bit draw.
#pragma once

#include <random>

#include "reach/core/normal.h"
#include "reach/core/types.h"

namespace reach {

/// Uniform in [0, 1) from the top 53 bits of one draw.
inline Real uniform01(std::mt19937_64& g) {
  return static_cast<Real>(g() >> 11) * 0x1.0p-53;
}

/// Uniform in (0, 1): the midpoint of one of 2^53 equal cells (never 0 or 1).
inline Real uniform_open01(std::mt19937_64& g) {
  return (static_cast<Real>(g() >> 11) + 0.5) * 0x1.0p-53;
}

/// Standard normal by inversion of one open uniform (normal_quantile, Boost.Math's erfc_inv):
/// |z| <= 8.3 since the uniform stays 2^-54 away from 0 and 1.
inline Real standard_normal(std::mt19937_64& g) {
  return normal_quantile(uniform_open01(g));
}

}  // namespace reach
