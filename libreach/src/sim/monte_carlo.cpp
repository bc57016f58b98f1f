// SPDX-License-Identifier: Apache-2.0
#include "reach/sim/monte_carlo.h"

#include <cmath>
#include <random>

#include "../core/first_error.h"
#include "episode.h"
#include "reach/core/error.h"
#include "reach/core/threads.h"

namespace reach {

namespace {

bool run_episode(const ReachAvoidProblem& problem, const RowGroups& groups, const Policy& policy,
                 Index x, std::mt19937_64& g, RowBuffer& buffer) {
  const KernelOperator& kernel = problem.kernel();
  for (Index k = 0;; ++k) {
    // One uniform per step decides membership of both sets, so K_k stays inside K'_k.
    const Real u = detail::uniform01(g);
    const auto in = membership(u < problem.target().at(k)[x], u < problem.safe().at(k)[x],
                               terminal_set(problem.objective()));
    switch (detail::judge(in, k, problem.horizon())) {
      case detail::Verdict::Success:
        return true;
      case detail::Verdict::Failure:
        return false;
      case detail::Verdict::Continue:
        break;
    }
    x = detail::draw_successor(kernel, groups.find(x, policy(k, x)), detail::uniform01(g), buffer);
    if (x < 0) return false;  // left the modelled domain
  }
}

}  // namespace

SimulationResult simulate(const ReachAvoidProblem& problem, const Policy& policy,
                          Index initial_state, const SimulationSettings& settings) {
  REACH_THROW_UNLESS(!problem.unbounded(), UnsupportedError,
                     "simulation needs a finite horizon (episodes of N steps); this problem's "
                     "horizon is unbounded");
  const Index n = problem.num_states();
  const Index N = problem.horizon();
  REACH_THROW_UNLESS(
      initial_state >= 0 && initial_state < n, ModelError,
      "simulation: initial state " << initial_state << " out of range [0, " << n << ")");
  REACH_THROW_UNLESS(settings.episodes >= 1, ModelError,
                     "simulation: episodes must be >= 1, got " << settings.episodes);
  REACH_THROW_UNLESS(policy.num_states() == n && policy.horizon() == N &&
                         static_cast<Index>(policy.data().size()) == n * N,
                     ModelError, "simulation: policy shape does not match the problem");
  const RowGroups groups = problem.kernel().row_groups();
  for (Index k = 0; k < N; ++k)
    for (Index s = 0; s < n; ++s)
      REACH_THROW_UNLESS(groups.find(s, policy(k, s)) >= 0, ModelError,
                         "simulation: mu_" << k << "(" << s << ") = action " << policy(k, s)
                                           << " is not enabled in state " << s);
  Index successes = 0;
  detail::FirstError error;  // a computed row can fail to allocate: nothing leaves the region
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel reduction(+ : successes) num_threads(worker_threads(0))
#endif
  {
    RowBuffer buffer;  // one per thread: rows an operator computes (a factored kernel's)
#ifdef REACH_HAVE_OPENMP
#pragma omp for schedule(static)
#endif
    for (Index e = 0; e < settings.episodes; ++e)
      error.run(e, [&] {
        std::mt19937_64 g = detail::episode_generator(settings.seed, e);
        if (run_episode(problem, groups, policy, initial_state, g, buffer)) ++successes;
      });
  }
  error.rethrow();
  return detail::frequency(successes, settings.episodes);
}

}  // namespace reach
