// SPDX-License-Identifier: Apache-2.0
#include "reach/core/threads.h"

#include <sys/resource.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <string>

#include "reach/core/error.h"

#ifdef REACH_HAVE_OPENMP
#include <omp.h>
#endif

namespace reach {

namespace {

// The stack libgomp gives a worker: OMP_STACKSIZE (a number, K by default, or B/K/M/G), else the
// pthread default, which glibc takes from RLIMIT_STACK (8 MiB when unlimited).
double worker_stack_bytes() {
  if (const char* env = std::getenv("OMP_STACKSIZE")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end != env && v > 0) {
      const std::string unit(end);
      const char u = unit.empty() ? 'K' : static_cast<char>(std::toupper(unit[0]));
      return v * (u == 'B' ? 1 : u == 'M' ? 1 << 20 : u == 'G' ? 1 << 30 : 1 << 10);
    }
  }
  rlimit r{};
  if (getrlimit(RLIMIT_STACK, &r) == 0 && r.rlim_cur != RLIM_INFINITY)
    return static_cast<double>(r.rlim_cur);
  return 8.0 * (1 << 20);
}

// The calling thread's default team size (OMP_NUM_THREADS, or the hardware threads), which every
// region without num_threads uses (Eigen's among them), brought under the cap. libgomp creates
// its workers, with OMP_STACKSIZE stacks, at the first region: issue 30, OMP_NUM_THREADS=1000
// under a 3 GB RLIMIT_AS aborted in libgomp before any capped count was asked for.
int cap_default_team() {
#ifdef REACH_HAVE_OPENMP
  const int cap = address_space_thread_cap();
  if (omp_get_max_threads() > cap) omp_set_num_threads(cap);
  return omp_get_max_threads();
#else
  return 1;
#endif
}

// At load, on the thread that loads libreach (before any parallel region of libreach's).
[[maybe_unused]] const int kDefaultTeamAtLoad = cap_default_team();

}  // namespace

int address_space_thread_cap() {
  rlimit r{};
  if (getrlimit(RLIMIT_AS, &r) != 0 || r.rlim_cur == RLIM_INFINITY) return kMaxWorkerThreads;
  // Each worker reserves its stack, and may get a malloc arena (64 MiB of address space); a
  // quarter of the limit for them leaves the rest to the data (issue 30: "threads": 1000 failed
  // in libgomp under a 6 GB cap, the stacks exceeding it).
  const double per_thread = worker_stack_bytes() + 64.0 * (1 << 20);
  const double cap = 0.25 * static_cast<double>(r.rlim_cur) / per_thread;
  return static_cast<int>(std::clamp<double>(cap, 1, kMaxWorkerThreads));
}

int worker_threads(int requested) {
  // The one bound of every front end (spec, CLI, C, Python, C++): more is refused here, not
  // handed to OpenMP (threads = 100000 crashed in GOMP; issue 29).
  REACH_THROW_UNLESS(requested <= kMaxWorkerThreads, ArgumentError,
                     "threads = " << requested << ": at most " << kMaxWorkerThreads
                                  << " (0: all hardware threads)");
#ifdef REACH_HAVE_OPENMP
  // Fewer threads than asked under an address-space limit: the result does not depend on the
  // count, and a thread libgomp cannot create aborts the process.
  // The default is capped on this thread too (threads other than the loader's start from
  // OMP_NUM_THREADS), so that a region without num_threads gets no more.
  const int fallback = cap_default_team();
  return std::min(requested > 0 ? requested : fallback, address_space_thread_cap());
#else
  (void)requested;
  return 1;
#endif
}

int worker_thread_id() {
#ifdef REACH_HAVE_OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

}  // namespace reach
