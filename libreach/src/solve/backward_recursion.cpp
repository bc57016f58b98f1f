#include "reach/solve/backward_recursion.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <utility>
#include <vector>

#include "../core/stopwatch.h"
#include "reach/core/error.h"
#include "reach/core/probability.h"
#include "reach/core/threads.h"
#include "reach/model/factored_kernel.h"

namespace reach {

int sweep_threads(int requested) {
  return worker_threads(requested);
}

namespace {

struct ClampStats {
  Real largest = 0;
  Index count = 0;
};

// One stage of eq. (4)/(7): out = a_k + b_k * H(action chosen by `choose`, V_{k+1}).
// `choose(s)` returns {H value, action}; it is called only where b_k(s) > 0, elsewhere the
// action is `first_action(s)` (the state's first enabled one).
// Every state is computed independently, so the result does not depend on the thread count.
template <class Choose, class FirstAction>
void sweep_stage(const ReachAvoidProblem& problem, Index k, Real* out, ActionId* policy_out,
                 int threads, ClampStats& stats, Choose choose, FirstAction first_action) {
  const CoveringFunction& target = problem.target().at(k);
  const CoveringFunction& safe = problem.safe().at(k);
  const bool safety = problem.objective() == Objective::Safety;
  const Index n = problem.num_states();
  Real largest = 0;
  Index count = 0;
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for schedule(static) num_threads(threads) reduction(max : largest) \
    reduction(+ : count)
#endif
  for (Index s = 0; s < n; ++s) {
    const Real a = safety ? 0.0 : target[s];
    const Real b = safety ? safe[s] : safe[s] - target[s];
    ActionId action;
    Real h = 0;
    if (b > 0) {
      auto chosen = choose(s);
      h = chosen.first;
      action = chosen.second;
    } else {
      action = first_action(s);
    }
    Real v = a + b * h;
    Real excess = 0;
    v = clamp_probability(v, excess);
    if (excess > 0) {
      ++count;
      if (excess > largest) largest = excess;
    }
    out[s] = v;
    if (policy_out) policy_out[s] = action;
  }
  (void)threads;
  if (largest > stats.largest) stats.largest = largest;
  stats.count += count;
}

// p(x) read with the kind fixed at compile time (no switch per state in the hot loop).
template <CoveringFunction::Kind K>
struct CoverAt {
  Real c;
  const std::uint8_t* member;
  const Real* dense;
  explicit CoverAt(const CoveringFunction& f)
      : c(f.constant_value()), member(f.indicator_data()), dense(f.dense_data()) {}
  Real operator[](Index s) const {
    if constexpr (K == CoveringFunction::Kind::Constant)
      return c;
    else if constexpr (K == CoveringFunction::Kind::Indicator)
      return member[s] ? 1.0 : 0.0;
    else
      return dense[s];
  }
};

// The optimum over the rows [first, end) of one state: each row's expectation, the first row as
// the incumbent and only a strict improvement replacing it (ties go to the lowest action id).
// RowLength > 0 says every row of the kernel has exactly that many entries, so row r starts at
// entry RowLength * r: no row offsets are read and the entry loop is unrolled (with the selects
// below, 1.2-1.5x the plain loop on both MDPs of bench/, docs/performance.md). Either way every
// sum is the same terms added in the same order as TransitionKernel::expectation (rows of 16 or
// more in the four lanes of detail::row_dot), so the values are the same bit for bit.
template <int RowLength>
[[gnu::always_inline]] inline Real row_expectation(Index r, const Index* row, const StateId* col,
                                                   const Real* val, const Real* next) {
  Real h = 0;
  if constexpr (RowLength > 0) {
    const Index e = r * RowLength;
    for (int i = 0; i < RowLength; ++i)
      h += val[e + i] * next[col[e + i]];
  } else {
    h = detail::row_dot(val, col, row[r], row[r + 1], next);
  }
  return h;
}

template <int RowLength, bool Sup>
[[gnu::always_inline]] inline Index best_row_of(Index first, Index end, const Index* row,
                                                const StateId* col, const Real* val,
                                                const Real* next, Real& best) {
  Index best_row = first;
  best = row_expectation<RowLength>(first, row, col, val, next);
  for (Index r = first + 1; r < end; ++r) {
    const Real h = row_expectation<RowLength>(r, row, col, val, next);
    // Selects, not a branch: which row wins is data-dependent and mispredicts.
    const bool better = Sup ? h > best : h < best;
    best = better ? h : best;
    best_row = better ? r : best_row;
  }
  return best_row;
}

// Row lengths with an unrolled loop (1 to 8 successors per row covers the usual fixed-branching
// models); any other kernel takes the general loop.
template <bool Sup>
[[gnu::always_inline]] inline Index best_row_dispatch(Index row_length, Index first, Index end,
                                                      const Index* row, const StateId* col,
                                                      const Real* val, const Real* next,
                                                      Real& best) {
  switch (row_length) {
    case 1:
      return best_row_of<1, Sup>(first, end, row, col, val, next, best);
    case 2:
      return best_row_of<2, Sup>(first, end, row, col, val, next, best);
    case 3:
      return best_row_of<3, Sup>(first, end, row, col, val, next, best);
    case 4:
      return best_row_of<4, Sup>(first, end, row, col, val, next, best);
    case 5:
      return best_row_of<5, Sup>(first, end, row, col, val, next, best);
    case 6:
      return best_row_of<6, Sup>(first, end, row, col, val, next, best);
    case 7:
      return best_row_of<7, Sup>(first, end, row, col, val, next, best);
    case 8:
      return best_row_of<8, Sup>(first, end, row, col, val, next, best);
    default:
      return best_row_of<0, Sup>(first, end, row, col, val, next, best);
  }
}

// The fused stage on an explicit matrix: per state, every row's expectation, the optimum, its
// action and V_k in one pass over the row group. (Software prefetching of the successors a few
// states ahead was measured slower on both MDPs of bench/, docs/performance.md.) Same arithmetic
// in the same order as BackwardRecursion's reference loop (sweep_stage + expectation): the
// values are bit for bit the same.
template <CoveringFunction::Kind KT, CoveringFunction::Kind KS, bool Safety, bool Sup>
void sparse_stage_kinds(const ReachAvoidProblem& problem, Index k, const Real* next, Real* out,
                        ActionId* policy_out, int threads, ClampStats& stats) {
  const TransitionKernel& kernel = problem.kernel();
  const CoverAt<KT> target(problem.target().at(k));
  const CoverAt<KS> safe(problem.safe().at(k));
  const Index* group = kernel.row_group_start().data();
  const Index* row = kernel.row_start().data();
  const ActionId* action = kernel.row_actions().data();
  const StateId* col = kernel.columns().data();
  const Real* val = kernel.values().data();
  const Index n = kernel.num_states();
  const Index row_length = kernel.uniform_row_length();
  Real largest = 0;
  Index count = 0;
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for schedule(static) num_threads(threads) reduction(max : largest) \
    reduction(+ : count)
#endif
  for (Index s = 0; s < n; ++s) {
    const Real a = Safety ? 0.0 : target[s];
    const Real b = Safety ? safe[s] : safe[s] - target[s];
    Index best_row = group[s];
    Real best = 0;
    if (b > 0)
      best_row =
          best_row_dispatch<Sup>(row_length, group[s], group[s + 1], row, col, val, next, best);
    Real excess = 0;
    const Real v = clamp_probability(a + b * best, excess);
    if (excess > 0) {
      ++count;
      if (excess > largest) largest = excess;
    }
    out[s] = v;
    if (policy_out) policy_out[s] = action[best_row];
  }
  (void)threads;
  if (largest > stats.largest) stats.largest = largest;
  stats.count += count;
}

template <CoveringFunction::Kind KT, CoveringFunction::Kind KS>
void sparse_stage_dir(const ReachAvoidProblem& problem, Index k, const Real* next, Real* out,
                      ActionId* policy_out, int threads, ClampStats& stats) {
  const bool safety = problem.objective() == Objective::Safety;
  const bool sup = problem.direction() == Direction::Sup;
  if (safety && sup)
    sparse_stage_kinds<KT, KS, true, true>(problem, k, next, out, policy_out, threads, stats);
  else if (safety)
    sparse_stage_kinds<KT, KS, true, false>(problem, k, next, out, policy_out, threads, stats);
  else if (sup)
    sparse_stage_kinds<KT, KS, false, true>(problem, k, next, out, policy_out, threads, stats);
  else
    sparse_stage_kinds<KT, KS, false, false>(problem, k, next, out, policy_out, threads, stats);
}

template <CoveringFunction::Kind KT>
void sparse_stage_safe(const ReachAvoidProblem& problem, Index k, const Real* next, Real* out,
                       ActionId* policy_out, int threads, ClampStats& stats) {
  using Kind = CoveringFunction::Kind;
  switch (problem.safe().at(k).kind()) {
    case Kind::Constant:
      return sparse_stage_dir<KT, Kind::Constant>(problem, k, next, out, policy_out, threads,
                                                  stats);
    case Kind::Indicator:
      return sparse_stage_dir<KT, Kind::Indicator>(problem, k, next, out, policy_out, threads,
                                                   stats);
    case Kind::Dense:
      return sparse_stage_dir<KT, Kind::Dense>(problem, k, next, out, policy_out, threads, stats);
  }
}

void sparse_stage(const ReachAvoidProblem& problem, Index k, const Real* next, Real* out,
                  ActionId* policy_out, int threads, ClampStats& stats) {
  using Kind = CoveringFunction::Kind;
  switch (problem.target().at(k).kind()) {
    case Kind::Constant:
      return sparse_stage_safe<Kind::Constant>(problem, k, next, out, policy_out, threads, stats);
    case Kind::Indicator:
      return sparse_stage_safe<Kind::Indicator>(problem, k, next, out, policy_out, threads, stats);
    case Kind::Dense:
      return sparse_stage_safe<Kind::Dense>(problem, k, next, out, policy_out, threads, stats);
  }
}

// The matrix-free stage: each action's expectations over all states, then the optimum and the
// lowest optimal action per state (actions in increasing id, strict improvement only: the same
// tie-break as the row loop).
struct FactoredSweep {
  const FactoredKernel& kernel;
  FactoredKernel::Workspace work;
  std::vector<Real> h, best;
  std::vector<ActionId> arg;

  explicit FactoredSweep(const FactoredKernel& k)
      : kernel(k),
        work(k.make_workspace()),
        h(static_cast<std::size_t>(k.num_states())),
        best(h.size()),
        arg(h.size()) {}

  void optimise(const Real* next, bool sup, int threads) {
    const Index n = kernel.num_states();
    for (ActionId a = 0; a < static_cast<ActionId>(kernel.num_actions()); ++a) {
      Real* target = a == 0 ? best.data() : h.data();
      kernel.expectation(a, next, target, work, threads);
      if (a == 0) {
        std::fill(arg.begin(), arg.end(), 0);
        continue;
      }
#ifdef REACH_HAVE_OPENMP
#pragma omp parallel for schedule(static) num_threads(threads)
#endif
      for (Index s = 0; s < n; ++s) {
        const auto su = static_cast<std::size_t>(s);
        if (sup ? h[su] > best[su] : h[su] < best[su]) {
          best[su] = h[su];
          arg[su] = a;
        }
      }
    }
  }
};

void write_terminal(const ReachAvoidProblem& problem, Real* out) {
  for (Index s = 0; s < problem.num_states(); ++s)
    out[s] = problem.terminal_value(s);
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
  const FactoredKernel* factored = problem.factored_kernel();
  const TransitionKernel* sparse = factored ? nullptr : &problem.kernel();
  const Index n = problem.num_states();
  const Index N = problem.horizon();
  const bool sup = problem.direction() == Direction::Sup;
  const int threads = sweep_threads(settings.threads);

  SolveResult result;
  result.solver = name();
  result.value = ValueFunction(n, N, settings.store_all_values);
  if (settings.store_policy) result.policy = Policy(n, N);
  result.diagnostics.kernel_deficit = sparse ? sparse->deficit() : factored->deficit();
  std::unique_ptr<FactoredSweep> fsweep;
  if (factored) fsweep = std::make_unique<FactoredSweep>(*factored);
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
    if (fsweep) {
      fsweep->optimise(next, sup, threads);
      sweep_stage(
          problem, k, out, pol, threads, clamps,
          [&](Index s) {
            const auto su = static_cast<std::size_t>(s);
            return std::make_pair(fsweep->best[su], fsweep->arg[su]);
          },
          [](Index) { return ActionId{0}; });
    } else if (settings.reference_sweep) {
      const TransitionKernel& kernel = *sparse;
      sweep_stage(
          problem, k, out, pol, threads, clamps,
          [&](Index s) {
            // Rows come in increasing action id and only a strict improvement replaces the
            // incumbent: ties go to the lowest action id.
            Index best_row = kernel.group_begin(s);
            Real best = kernel.expectation(best_row, next);
            for (Index r = best_row + 1; r < kernel.group_end(s); ++r) {
              Real h = kernel.expectation(r, next);
              if (sup ? h > best : h < best) {
                best = h;
                best_row = r;
              }
            }
            return std::make_pair(best, kernel.row_action(best_row));
          },
          [&](Index s) { return kernel.row_action(kernel.group_begin(s)); });
    } else {
      sparse_stage(problem, k, next, out, pol, threads, clamps);
    }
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
  const Index n = problem.num_states();
  const Index N = problem.horizon();
  REACH_THROW_UNLESS(policy.num_states() == n && policy.horizon() == N &&
                         static_cast<Index>(policy.data().size()) == n * N,
                     ModelError,
                     "policy evaluation: policy has shape ("
                         << policy.horizon() << ", " << policy.num_states()
                         << "), expected (N, #states) = (" << N << ", " << n << ")");
  ValueFunction value(n, N, true);
  write_terminal(problem, value.stage(N).data());
  ClampStats clamps;
  if (const FactoredKernel* factored = problem.factored_kernel()) {
    // Every action is enabled in every state; each stage evaluates the actions mu_k uses.
    const auto m = static_cast<ActionId>(factored->num_actions());
    for (Index k = 0; k < N; ++k)
      for (Index s = 0; s < n; ++s)
        REACH_THROW_UNLESS(policy(k, s) < m, ModelError,
                           "policy evaluation: mu_" << k << "(" << s << ") = action "
                                                    << policy(k, s) << " is not enabled in state "
                                                    << s);
    FactoredKernel::Workspace work = factored->make_workspace();
    std::vector<Real> h(static_cast<std::size_t>(n)), chosen(h.size());
    for (Index k = N - 1; k >= 0; --k) {
      const Real* next = value.stage(k + 1).data();
      for (ActionId a = 0; a < m; ++a) {
        bool used = false;
        for (Index s = 0; s < n && !used; ++s)
          used = policy(k, s) == a;
        if (!used) continue;
        factored->expectation(a, next, h.data(), work, 0);
        for (Index s = 0; s < n; ++s)
          if (policy(k, s) == a)
            chosen[static_cast<std::size_t>(s)] = h[static_cast<std::size_t>(s)];
      }
      sweep_stage(
          problem, k, value.stage(k).data(), nullptr, 1, clamps,
          [&](Index s) {
            return std::make_pair(chosen[static_cast<std::size_t>(s)], policy(k, s));
          },
          [&](Index s) { return policy(k, s); });
    }
    return value;
  }
  const TransitionKernel& kernel = problem.kernel();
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
  for (Index k = N - 1; k >= 0; --k) {
    const Real* next = value.stage(k + 1).data();
    const Index* stage_rows = rows.data() + k * n;
    sweep_stage(
        problem, k, value.stage(k).data(), nullptr, 1, clamps,
        [&](Index s) {
          Index r = stage_rows[s];
          return std::make_pair(kernel.expectation(r, next), kernel.row_action(r));
        },
        [&](Index s) { return kernel.row_action(stage_rows[s]); });
  }
  return value;
}

}  // namespace reach
