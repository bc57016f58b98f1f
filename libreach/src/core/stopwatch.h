// SPDX-License-Identifier: Apache-2.0
// Wall time for the timings that results report (internal to the library).
#pragma once

#include <chrono>

namespace reach::detail {

using Clock = std::chrono::steady_clock;

/// Seconds elapsed since t0 on the steady clock.
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace reach::detail
