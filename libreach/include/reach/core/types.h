// SPDX-License-Identifier: Apache-2.0
// Basic scalar and index types shared by every part of libreach.
//
// `Real` is the type of probabilities and values. `Index` counts states, rows and nonzeros
// (64-bit: kernels of 10^8 states x 9 actions x ~10 successors exceed 2^32 nonzeros).
// `StateId` and `ActionId` are the compact 32-bit ids stored per nonzero and per row, so a
// kernel entry costs 12 bytes (8 value + 4 column).
#pragma once

#include <cstdint>
#include <limits>

namespace reach {

using Real = double;
using Index = std::int64_t;
using StateId = std::uint32_t;
using ActionId = std::uint32_t;

/// Largest number of states a kernel can address with 32-bit column ids.
inline constexpr Index kMaxStates = static_cast<Index>(std::numeric_limits<StateId>::max());

/// Tolerance on row sums: a row may sum to at most 1 + kRowSumTolerance.
inline constexpr Real kRowSumTolerance = 1e-9;
/// Slack of the check p_K <= p_K' (a few ulps of 1): covering functions computed two ways, such
/// as a union's 1 - (1 - p) and p, differ in the last bits.
inline constexpr Real kSubsetTolerance = 4 * 2.220446049250313e-16;

}  // namespace reach
