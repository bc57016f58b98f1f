// SPDX-License-Identifier: Apache-2.0
// Internal: the first exception of a parallel loop, kept so that nothing leaves an OpenMP region
// (libgomp calls std::terminate) and rethrown after it.
#pragma once

#include <atomic>
#include <exception>
#include <limits>
#include <mutex>

#include "reach/core/types.h"

namespace reach::detail {

/// Iterations after the first failure are skipped, and only the failure with the lowest index is
/// kept (the one a sequential loop reports). One exception alive at a time matters: keeping one
/// per iteration exhausted the exception emergency pool when memory ran out, and libstdc++ then
/// called std::terminate (issue 30: 100 000 actions, "terminate called without an active
/// exception").
class FirstError {
 public:
  /// Runs f() for iteration i unless an earlier iteration failed; never throws.
  template <class F>
  void run(Index i, F&& f) noexcept {
    if (i > failed_at_.load(std::memory_order_relaxed)) return;
    try {
      f();
    } catch (...) {
      record(i);
    }
  }
  bool failed() const { return failed_at_.load(std::memory_order_relaxed) != kNone; }
  /// Rethrows the kept exception, if any (outside the parallel region).
  void rethrow() const {
    if (error_) std::rethrow_exception(error_);
  }

 private:
  static constexpr Index kNone = std::numeric_limits<Index>::max();
  void record(Index i) noexcept {
    std::lock_guard<std::mutex> lock(mutex_);
    if (i >= failed_at_.load(std::memory_order_relaxed)) return;
    failed_at_.store(i, std::memory_order_relaxed);
    error_ = std::current_exception();
  }
  std::atomic<Index> failed_at_{kNone};
  std::mutex mutex_;
  std::exception_ptr error_;
};

}  // namespace reach::detail
