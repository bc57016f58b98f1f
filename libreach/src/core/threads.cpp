// SPDX-License-Identifier: Apache-2.0
#include "reach/core/threads.h"

#include "reach/core/error.h"

#ifdef REACH_HAVE_OPENMP
#include <omp.h>
#endif

namespace reach {

int worker_threads(int requested) {
  // The one bound of every front end (spec, CLI, C, Python, C++): more is refused here, not
  // handed to OpenMP (threads = 100000 crashed in GOMP; issue 29).
  REACH_THROW_UNLESS(requested <= kMaxWorkerThreads, ArgumentError,
                     "threads = " << requested << ": at most " << kMaxWorkerThreads
                                  << " (0: all hardware threads)");
#ifdef REACH_HAVE_OPENMP
  return requested > 0 ? requested : omp_get_max_threads();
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
