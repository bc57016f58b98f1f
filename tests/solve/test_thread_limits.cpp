// SPDX-License-Identifier: Apache-2.0
// Issue 29, item 6: a thread count beyond the one bound (SolverSettings::kMaxThreads, 1024) is
// refused wherever it enters, the C++ API included; 100000 crashed in GOMP.
#include <catch2/catch.hpp>

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "../../libreach/src/core/first_error.h"
#include "../support/load.h"
#include "reach/core/error.h"
#include "reach/core/threads.h"
#include "reach/pipeline.h"
#include "reach/solve/solver_settings.h"

using namespace reach;

TEST_CASE("A thread count beyond the bound is refused, not passed to OpenMP",
          "[solve][threads][regression]") {
  auto loaded = test::load_file(test::source_path("examples/grid/double_integrator.json"));
  SolverSettings s = loaded.spec.settings;
  s.threads = 100000;
  CHECK_THROWS_WITH(solve(loaded, s), Catch::Contains("at most 1024"));
  CHECK_THROWS_AS(worker_threads(SolverSettings::kMaxThreads + 1), ArgumentError);
  CHECK(worker_threads(1) == 1);
  s.threads = 2;
  CHECK_NOTHROW(solve(loaded, s));
}

// Issue 30, item 12: "threads": 1000 failed in libgomp under a 6 GB RLIMIT_AS, the workers'
// stacks exceeding it. Each worker counts its stack and a 64 MiB malloc arena against a quarter
// of the limit: with OMP_STACKSIZE = 4M and 6 GiB, 0.25 * 6144 / (4 + 64) = 22.6 -> 22 threads.
TEST_CASE("Worker threads are capped under an address-space limit",
          "[solve][threads][regression]") {
  const char* old_stack = std::getenv("OMP_STACKSIZE");
  const std::string saved = old_stack ? old_stack : "";
  ::setenv("OMP_STACKSIZE", "4M", 1);
  rlimit before{};
  REQUIRE(getrlimit(RLIMIT_AS, &before) == 0);
  rlimit capped = before;
  capped.rlim_cur = rlim_t{6} << 30;
  const bool lowered = before.rlim_max == RLIM_INFINITY || before.rlim_max >= capped.rlim_cur;
  int cap = 0, threads = 0;
  // Only reads limits while the address space is capped: nothing is allocated in between.
  if (lowered && setrlimit(RLIMIT_AS, &capped) == 0) {
    cap = address_space_thread_cap();
    threads = worker_threads(1000);
    setrlimit(RLIMIT_AS, &before);
  }
  if (old_stack)
    ::setenv("OMP_STACKSIZE", saved.c_str(), 1);
  else
    ::unsetenv("OMP_STACKSIZE");
  if (before.rlim_cur != RLIM_INFINITY) {
    WARN("RLIMIT_AS is already set: not checked");
    return;
  }
  CHECK(cap == 22);
  CHECK(threads == std::min(22, worker_threads(1000)));
  CHECK(threads <= 22);
  CHECK(address_space_thread_cap() == kMaxWorkerThreads);  // no limit: only the one bound
}

// Issue 30, item 6: the factored kernel's builder kept one exception per action; when memory ran
// out, 100 000 kept bad_allocs exhausted the exception emergency pool and libstdc++ called
// std::terminate ("terminate called without an active exception"). A parallel loop now keeps
// only the failure with the lowest index (the one a sequential loop reports) and skips the
// iterations after it; nothing leaves the OpenMP region.
TEST_CASE("A parallel loop rethrows its first failure in index order after the region",
          "[solve][threads][regression]") {
  constexpr Index kIterations = 100000;
  detail::FirstError error;
  std::atomic<Index> ran{0};
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for schedule(dynamic, 64) num_threads(worker_threads(2))
#endif
  for (Index i = 0; i < kIterations; ++i)
    error.run(i, [&] {
      ++ran;
      if (i >= 500) throw std::runtime_error("iteration " + std::to_string(i));
    });
  CHECK(error.failed());
  CHECK_THROWS_WITH(error.rethrow(), "iteration 500");
  CHECK(ran.load() < kIterations);  // the iterations after a failure were skipped
  detail::FirstError none;
  none.run(0, [] {});
  CHECK_FALSE(none.failed());
  CHECK_NOTHROW(none.rethrow());
}
