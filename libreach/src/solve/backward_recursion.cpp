#include "reach/solve/backward_recursion.h"

#include <chrono>
#include <utility>
#include <vector>

#ifdef REACH_HAVE_OPENMP
#include <omp.h>
#endif

#include "reach/core/error.h"
#include "reach/core/probability.h"

namespace reach {

int sweep_threads(int requested) {
#ifdef REACH_HAVE_OPENMP
  return requested > 0 ? requested : omp_get_max_threads();
#else
  (void)requested;
  return 1;
#endif
}

namespace {

int thread_count(int requested) {
  return sweep_threads(requested);
}

struct ClampStats {
  Real largest = 0;
  Index count = 0;
};

// One stage of eq. (4)/(7): out = a_k + b_k * H(row chosen by `choose`, V_{k+1}).
// `choose(s)` returns {H value, row}; it is called only where b_k(s) > 0.
// Every state is computed independently, so the result does not depend on the thread count.
template <class Choose>
void sweep_stage(const ReachAvoidProblem& problem, Index k, Real* out, ActionId* policy_out,
                 int threads, ClampStats& stats, Choose choose) {
  const TransitionKernel& kernel = problem.kernel();
  const CoveringFunction& target = problem.target().at(k);
  const CoveringFunction& safe = problem.safe().at(k);
  const bool safety = problem.objective() == Objective::Safety;
  const Index n = kernel.num_states();
  Real largest = 0;
  Index count = 0;
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for schedule(static) num_threads(threads) reduction(max : largest) \
    reduction(+ : count)
#endif
  for (Index s = 0; s < n; ++s) {
    const Real a = safety ? 0.0 : target[s];
    const Real b = safety ? safe[s] : safe[s] - target[s];
    Index row = kernel.group_begin(s);
    Real h = 0;
    if (b > 0) {
      auto chosen = choose(s);
      h = chosen.first;
      row = chosen.second;
    }
    Real v = a + b * h;
    Real excess = 0;
    v = clamp_probability(v, excess);
    if (excess > 0) {
      ++count;
      if (excess > largest) largest = excess;
    }
    out[s] = v;
    if (policy_out) policy_out[s] = kernel.row_action(row);
  }
  (void)threads;
  if (largest > stats.largest) stats.largest = largest;
  stats.count += count;
}

void write_terminal(const ReachAvoidProblem& problem, Real* out) {
  for (Index s = 0; s < problem.num_states(); ++s)
    out[s] = problem.terminal_value(s);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::string BackwardRecursion::explain_unsupported(const ReachAvoidProblem& problem) const {
  // Every finite ReachAvoidProblem is solvable by the recursion.
  if (problem.unbounded())
    return "the horizon is unbounded; dynamic programming needs a finite N (use solver "
           "policy_iteration or interval_iteration)";
  return {};
}

SolveResult BackwardRecursion::solve(const ReachAvoidProblem& problem,
                                     const SolverSettings& settings,
                                     const ProgressObserver& observer) const {
  if (auto why = explain_unsupported(problem); !why.empty()) throw UnsupportedError(why);
  const auto t_start = std::chrono::steady_clock::now();
  const TransitionKernel& kernel = problem.kernel();
  const Index n = problem.num_states();
  const Index N = problem.horizon();
  const bool sup = problem.direction() == Direction::Sup;
  const int threads = thread_count(settings.threads);

  SolveResult result;
  result.solver = name();
  result.value = ValueFunction(n, N, settings.store_all_values);
  if (settings.store_policy) result.policy = Policy(n, N);
  result.diagnostics.kernel_deficit = kernel.deficit();
  result.timings.stage_seconds.assign(static_cast<std::size_t>(N + 1), 0.0);

  // Work vectors only when intermediate stages are not kept: V_{k+1} and V_k.
  std::vector<Real> work_next, work_current;
  auto stage_ptr = [&](Index k) -> Real* {
    if (settings.store_all_values) return result.value.stage(k).data();
    if (k == 0) return result.value.stage(0).data();
    return (k % 2 == 0 ? work_current : work_next).data();
  };
  if (!settings.store_all_values && N > 0) {
    work_next.resize(static_cast<std::size_t>(n));
    work_current.resize(static_cast<std::size_t>(n));
  }

  auto t_stage = std::chrono::steady_clock::now();
  write_terminal(problem, stage_ptr(N));
  result.timings.stage_seconds[static_cast<std::size_t>(N)] = seconds_since(t_stage);

  ClampStats clamps;
  for (Index k = N - 1; k >= 0; --k) {
    t_stage = std::chrono::steady_clock::now();
    const Real* next = stage_ptr(k + 1);
    Real* out = stage_ptr(k);
    ActionId* pol = settings.store_policy ? &result.policy(k, 0) : nullptr;
    sweep_stage(problem, k, out, pol, threads, clamps, [&](Index s) {
      // Rows come in increasing action id and only a strict improvement replaces the incumbent:
      // ties go to the lowest action id.
      Index best_row = kernel.group_begin(s);
      Real best = kernel.expectation(best_row, next);
      for (Index r = best_row + 1; r < kernel.group_end(s); ++r) {
        Real h = kernel.expectation(r, next);
        if (sup ? h > best : h < best) {
          best = h;
          best_row = r;
        }
      }
      return std::make_pair(best, best_row);
    });
    result.timings.stage_seconds[static_cast<std::size_t>(k)] = seconds_since(t_stage);
    if (observer && !observer(StageProgress{k, N})) {
      result.status = k == 0 ? SolveStatus::Solved : SolveStatus::Cancelled;
      break;
    }
  }
  result.diagnostics.largest_clamp = clamps.largest;
  result.diagnostics.clamped_values = clamps.count;
  result.timings.total_seconds = seconds_since(t_start);
  return result;
}

SolveResult solve(const ReachAvoidProblem& problem, const SolverSettings& settings) {
  return BackwardRecursion{}.solve(problem, settings);
}

ValueFunction evaluate_policy(const ReachAvoidProblem& problem, const Policy& policy) {
  REACH_THROW_UNLESS(!problem.unbounded(), UnsupportedError,
                     "evaluate_policy: the horizon is unbounded (a finite N is needed)");
  const TransitionKernel& kernel = problem.kernel();
  const Index n = problem.num_states();
  const Index N = problem.horizon();
  REACH_THROW_UNLESS(policy.num_states() == n && policy.horizon() == N &&
                         static_cast<Index>(policy.data().size()) == n * N,
                     ModelError,
                     "policy evaluation: policy has shape ("
                         << policy.horizon() << ", " << policy.num_states()
                         << "), expected (N, #states) = (" << N << ", " << n << ")");
  // Resolve mu_k(x) to rows once, checking that every action is enabled.
  std::vector<Index> rows(static_cast<std::size_t>(n * N));
  for (Index k = 0; k < N; ++k)
    for (Index s = 0; s < n; ++s) {
      Index r = kernel.find_row(s, policy(k, s));
      REACH_THROW_UNLESS(r >= 0, ModelError,
                         "policy evaluation: mu_" << k << "(" << s << ") = action " << policy(k, s)
                                                  << " is not enabled in state " << s);
      rows[static_cast<std::size_t>(k * n + s)] = r;
    }
  ValueFunction value(n, N, true);
  write_terminal(problem, value.stage(N).data());
  ClampStats clamps;
  for (Index k = N - 1; k >= 0; --k) {
    const Real* next = value.stage(k + 1).data();
    const Index* stage_rows = rows.data() + k * n;
    sweep_stage(problem, k, value.stage(k).data(), nullptr, 1, clamps, [&](Index s) {
      Index r = stage_rows[s];
      return std::make_pair(kernel.expectation(r, next), r);
    });
  }
  return value;
}

}  // namespace reach
