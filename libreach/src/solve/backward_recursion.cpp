// SPDX-License-Identifier: Apache-2.0
#include "reach/solve/backward_recursion.h"

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <memory>
#include <sstream>
#include <utility>
#include <vector>

#include "../core/stopwatch.h"
#include "reach/core/error.h"
#include "reach/core/memory.h"
#include "reach/core/probability.h"
#include "reach/core/threads.h"
#include "reach/model/factored_kernel.h"

namespace reach {

int sweep_threads(int requested) {
  return worker_threads(requested);
}

namespace {

void write_terminal(const ReachAvoidProblem& problem, Real* out) {
  const CoveringFunction& terminal = problem.terminal();
  for (Index s = 0; s < problem.num_states(); ++s)
    out[s] = terminal[s];
}

using detail::seconds_since;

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
  const KernelOperator& kernel = problem.kernel();
  const Index n = problem.num_states();
  const Index N = problem.horizon();
  const int threads = sweep_threads(settings.threads);
  const bool all_stages = settings.stored_values == StoredValues::AllStages;

  // What the result will hold, checked before it is allocated: a horizon of 2^32 otherwise ended
  // in a bare std::bad_alloc (issue 29).
  {
    const double stages = all_stages ? static_cast<double>(N) + 1 : 3;
    const double bytes =
        stages * static_cast<double>(n) * sizeof(Real) +
        (settings.store_policy ? static_cast<double>(N) * static_cast<double>(n) * sizeof(ActionId)
                               : 0) +
        (all_stages ? (static_cast<double>(N) + 1) * sizeof(double) : 0);
    const MemoryBudget available = memory_budget();
    if (bytes > available.bytes) {
      std::ostringstream m;
      m << std::setprecision(3) << "the result of N = " << N << " stages over " << n
        << " states needs about " << bytes / (1 << 30) << " GiB (values"
        << (settings.store_policy ? " and policy" : "") << "), more than the "
        << describe_memory_limit(available) << "; keep only the first stage's values "
        << "(values first_stage) and no policy, or shorten the horizon";
      throw Error(ErrorCode::OutOfMemory, m.str());
    }
  }
  SolveResult result;
  result.solver = name();
  result.value = ValueFunction(n, N, all_stages);
  if (settings.store_policy) result.policy = Policy(n, N);
  result.diagnostics.kernel_deficit = kernel.deficit();
  const std::unique_ptr<OperatorWorkspace> work = kernel.make_workspace();
  // The operator's scratch for opt H and its action (the fused CSR stage leaves it unused).
  std::vector<Real> best(static_cast<std::size_t>(N > 0 ? n : 0));
  std::vector<ActionId> arg(best.size());
  std::vector<double>& stage_seconds = result.timings.stage_seconds;
  if (all_stages) stage_seconds.assign(static_cast<std::size_t>(N + 1), 0.0);

  // Work vectors only when intermediate stages are not kept: V_{k+1} and V_k.
  std::vector<Real> work_next, work_current;
  auto stage_ptr = [&](Index k) -> Real* {
    if (all_stages) return result.value.stage(k).data();
    if (k == 0) return result.value.stage(0).data();
    return (k % 2 == 0 ? work_current : work_next).data();
  };
  if (!all_stages && N > 0) {
    work_next.resize(static_cast<std::size_t>(n));
    work_current.resize(static_cast<std::size_t>(n));
  }

  auto t_stage = std::chrono::steady_clock::now();
  write_terminal(problem, stage_ptr(N));
  if (all_stages) stage_seconds[static_cast<std::size_t>(N)] = seconds_since(t_stage);

  ClampStats clamps;
  for (Index k = N - 1; k >= 0; --k) {
    t_stage = std::chrono::steady_clock::now();
    ActionId* pol = settings.store_policy ? &result.policy(k, 0) : nullptr;
    const StageCoefficients c = problem.coefficients(k);
    if (settings.reference_sweep)
      stage_by_optimise(kernel, c, problem.direction(), stage_ptr(k + 1), stage_ptr(k), pol,
                        work.get(), threads, best, arg, clamps);
    else
      kernel.stage(c, problem.direction(), stage_ptr(k + 1), stage_ptr(k), pol, work.get(), threads,
                   best, arg, clamps);
    if (all_stages) stage_seconds[static_cast<std::size_t>(k)] = seconds_since(t_stage);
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
  const Index n = problem.num_states();
  const Index N = problem.horizon();
  REACH_THROW_UNLESS(policy.num_states() == n && policy.horizon() == N &&
                         static_cast<Index>(policy.data().size()) == n * N,
                     ModelError,
                     "policy evaluation: policy has shape ("
                         << policy.horizon() << ", " << policy.num_states()
                         << "), expected (N, #states) = (" << N << ", " << n << ")");
  const KernelOperator& kernel = problem.kernel();
  const RowGroups groups = kernel.row_groups();
  for (Index k = 0; k < N; ++k)
    for (Index s = 0; s < n; ++s)
      REACH_THROW_UNLESS(groups.find(s, policy(k, s)) >= 0, ModelError,
                         "policy evaluation: mu_" << k << "(" << s << ") = action " << policy(k, s)
                                                  << " is not enabled in state " << s);
  ValueFunction value(n, N, true);
  write_terminal(problem, value.stage(N).data());
  const std::unique_ptr<OperatorWorkspace> work = kernel.make_workspace();
  std::vector<Real> h(static_cast<std::size_t>(n));
  ClampStats clamps;
  for (Index k = N - 1; k >= 0; --k) {
    const ActionId* mu = policy.stage(k).data();
    kernel.evaluate({0, n}, mu, value.stage(k + 1).data(), h.data(), work.get(), 1);
    // The policy's own action everywhere (also where b_k = 0 and it cannot matter).
    combine_stage(problem.coefficients(k), {0, n}, h.data(), mu, groups, value.stage(k).data(),
                  nullptr, clamps, 1);
  }
  return value;
}

}  // namespace reach
