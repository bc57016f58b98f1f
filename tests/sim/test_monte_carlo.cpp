// SPDX-License-Identifier: Apache-2.0
#include <catch2/catch.hpp>

#include "../support/random_models.h"
#include "reach/core/error.h"
#include "reach/sim/monte_carlo.h"
#include "reach/solve/backward_recursion.h"

using namespace reach;
using Catch::Matchers::Contains;

TEST_CASE("Simulated success frequency matches V_0 within 4 standard errors", "[sim][property]") {
  // Independent method: sampling paths of the finite model. With 20000 episodes a correct V_0
  // lies within 4 s.e. with probability 0.99994 per check; the seeds are fixed, so the test is
  // deterministic.
  for (std::uint64_t seed = 500; seed < 512; ++seed) {
    std::mt19937_64 g(seed);
    test::RandomModelOptions o;
    o.stochastic = seed % 2 == 0;
    auto k = test::random_kernel(g, o);
    auto [t, s] = test::random_pair(g, k->num_states());
    for (bool safety : {false, true}) {
      auto p = safety
                   ? ReachAvoidProblem::safety(k, CoveringSequence::constant(s), 5, Direction::Sup)
                   : ReachAvoidProblem(k, CoveringSequence::constant(t),
                                       CoveringSequence::constant(s), 5, Direction::Sup);
      auto r = solve(p);
      for (Index x0 = 0; x0 < std::min<Index>(3, k->num_states()); ++x0) {
        auto sim = simulate(p, r.policy, x0, {20000, seed});
        Real v0 = r.value(0, x0);
        INFO("seed " << seed << " safety " << safety << " x0 " << x0 << " V0 " << v0 << " sim "
                     << sim.frequency << " +- " << sim.standard_error);
        // When V_0 is 0 or 1 the estimate is exact; otherwise allow 4 s.e. (plus 1e-3 floor for
        // values so close to 0/1 that the sample s.e. collapses).
        REQUIRE(std::abs(sim.frequency - v0) <= 4 * sim.standard_error + 1e-3);
      }
    }
  }
}

TEST_CASE("Simulation is reproducible and validates its inputs", "[sim]") {
  KernelBuilder b(2, 1);
  b.add(0, 0, 1, 0.5);
  b.add(0, 0, 0, 0.5);
  b.add(1, 0, 1, 1);
  auto k = std::make_shared<const TransitionKernel>(b.build());
  auto p = ReachAvoidProblem::reach(k, CoveringSequence::constant(CoveringFunction::dense({0, 1})),
                                    1, Direction::Sup);
  auto r = solve(p);
  auto a = simulate(p, r.policy, 0, {1000, 42});
  auto c = simulate(p, r.policy, 0, {1000, 42});
  CHECK(a.successes == c.successes);
  CHECK(a.standard_error == Approx(std::sqrt(a.frequency * (1 - a.frequency) / 1000)));
  CHECK_THROWS_WITH(simulate(p, r.policy, 2, {10, 1}), Contains("initial state 2 out of range"));
  CHECK_THROWS_WITH(simulate(p, r.policy, 0, {0, 1}), Contains("episodes must be >= 1"));
  CHECK_THROWS_WITH(simulate(p, Policy(2, 3), 0, {10, 1}), Contains("policy shape"));
}
