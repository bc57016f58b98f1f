// SPDX-License-Identifier: Apache-2.0
#include "reach/core/threads.h"

#ifdef REACH_HAVE_OPENMP
#include <omp.h>
#endif

namespace reach {

int worker_threads(int requested) {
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
