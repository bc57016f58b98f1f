// SPDX-License-Identifier: Apache-2.0
// Issue 29, item 6: a thread count beyond the one bound (SolverSettings::kMaxThreads, 1024) is
// refused wherever it enters, the C++ API included; 100000 crashed in GOMP.
#include <catch2/catch.hpp>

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
