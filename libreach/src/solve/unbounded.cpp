// SPDX-License-Identifier: Apache-2.0
// Unbounded-horizon reach-avoid and safety (solve/unbounded.h).
//
// Notation: b = target, a = region (may continue), T = the kernel's rows. The deficit of a row
// leads to a virtual sink that is failure, or the target when `sink_is_target` (safety is
// solved as 1 - the opposite optimum of reaching its complement, where leaving the model is
// reaching the complement).
#include "reach/solve/unbounded.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "../core/stopwatch.h"
#include "linear_system.h"
#include "reach/core/error.h"
#include "reach/model/row_copies.h"
#include "reverse_graph.h"

namespace reach {

namespace {

using detail::Clock;
using detail::ReverseGraph;
using detail::seconds_since;

// The numerical part, shared by both methods: x = 1 on One, 0 on Zero, opt over rows of
// q(r) = sum_y P(y|r) x(y) (+ the deficit if the sink is the target) on Maybe.
struct ReachSystem {
  const TransitionKernel& k;
  const ReachGraphAnalysis& ga;
  bool sup;
  bool sink_is_target;
  std::vector<Index> maybe;  // the Maybe states, ascending

  Real q(Index r, const std::vector<Real>& x) const {
    Real sum = 0, mass = 0;
    const auto cols = k.columns();
    const auto vals = k.values();
    for (Index e = k.row_begin(r); e < k.row_end(r); ++e) {
      sum += vals[static_cast<std::size_t>(e)] * x[cols[static_cast<std::size_t>(e)]];
      mass += vals[static_cast<std::size_t>(e)];
    }
    if (sink_is_target) sum += std::max<Real>(0, 1 - mass);
    return sum;
  }
  bool better(Real candidate, Real incumbent, Real eps) const {
    return sup ? candidate > incumbent + eps : candidate < incumbent - eps;
  }
  std::vector<Real> initial_values() const {
    std::vector<Real> x(static_cast<std::size_t>(k.num_states()), 0);
    for (Index s = 0; s < k.num_states(); ++s)
      if (ga.value_class[static_cast<std::size_t>(s)] == ReachValueClass::One)
        x[static_cast<std::size_t>(s)] = 1;
    return x;
  }
  Real residual(const std::vector<Real>& x) const {
    Real worst = 0;
    for (Index s : maybe) {
      Real best = sup ? -1 : 2;
      for (Index r = k.group_begin(s); r < k.group_end(s); ++r) {
        const Real v = q(r, x);
        best = sup ? std::max(best, v) : std::min(best, v);
      }
      worst = std::max(worst, std::abs(best - x[static_cast<std::size_t>(s)]));
    }
    return worst;
  }
};

// Solves (I - P_mu) x = b on the Maybe states (linear_system.h); x is updated there.
void evaluate(const ReachSystem& sys, const std::vector<Index>& row_of, std::vector<Real>& x) {
  const auto& k = sys.k;
  const Index m = static_cast<Index>(sys.maybe.size());
  std::vector<Index> local(static_cast<std::size_t>(k.num_states()), -1);
  for (Index i = 0; i < m; ++i)
    local[static_cast<std::size_t>(sys.maybe[static_cast<std::size_t>(i)])] = i;
  // Row i of A = I - P_mu, columns ascending with the diagonal in its place.
  detail::SparseRows a;
  a.size = m;
  a.start.push_back(0);
  std::vector<Real> rhs(static_cast<std::size_t>(m), 0);
  const auto cols = k.columns();
  const auto vals = k.values();
  for (Index i = 0; i < m; ++i) {
    const Index s = sys.maybe[static_cast<std::size_t>(i)];
    const Index r = row_of[static_cast<std::size_t>(s)];
    Real diagonal = 1, b = 0, mass = 0;
    bool placed = false;
    auto place_diagonal = [&] {
      a.column.push_back(i);
      a.value.push_back(0);  // filled below
      placed = true;
    };
    std::size_t diagonal_at = 0;
    for (Index e = k.row_begin(r); e < k.row_end(r); ++e) {
      const StateId y = cols[static_cast<std::size_t>(e)];
      const Real p = vals[static_cast<std::size_t>(e)];
      mass += p;
      const Index j = local[y];
      if (j < 0) {
        b += p * x[y];  // 1 on One, 0 on Zero
        continue;
      }
      if (!placed && j >= i) {
        diagonal_at = a.column.size();
        place_diagonal();
      }
      if (j == i) {
        diagonal -= p;
      } else {
        a.column.push_back(j);
        a.value.push_back(-p);
      }
    }
    if (!placed) {
      diagonal_at = a.column.size();
      place_diagonal();
    }
    a.value[diagonal_at] = diagonal;
    if (sys.sink_is_target) b += std::max<Real>(0, 1 - mass);
    rhs[static_cast<std::size_t>(i)] = b;
    a.start.push_back(static_cast<std::int64_t>(a.column.size()));
  }
  const std::vector<Real> solution = detail::solve_sparse_rows(a, rhs);
  for (Index i = 0; i < m; ++i)
    x[static_cast<std::size_t>(sys.maybe[static_cast<std::size_t>(i)])] =
        std::clamp(solution[static_cast<std::size_t>(i)], Real{0}, Real{1});
}

struct Prepared {
  std::shared_ptr<const TransitionKernel> augmented;  // random sets: the kernel with goal/fail
  const TransitionKernel* kernel;                     // the kernel solved on
  std::vector<char> target, region;
  Direction direction;
  bool sink_is_target;
  bool complement;  // safety: value = 1 - x, solved with the opposite direction
};

bool deterministic(const CoveringFunction& f) {
  for (Index x = 0; x < f.size(); ++x)
    if (f[x] != 0 && f[x] != 1) return false;
  return true;
}

// Random time-invariant sets, drawn afresh at every step: the kernel with two absorbing states,
// goal (n) and fail (n + 1). From x under a: goal with p_K(x), fail with 1 - p_K'(x) and the
// row's lost mass, y with (p_K'(x) - p_K(x)) Q(y | x, a) (safety: K = nothing, K' = S, and
// "goal" is never entered). The limit of V^N_0 is the unbounded reach of goal (docs/theory.md).
// States 0..n-1 keep their rows' indices, so the policy maps back as it is.
std::shared_ptr<const TransitionKernel> with_goal_and_fail(const ReachAvoidProblem& p) {
  const TransitionKernel& k = *p.explicit_kernel();
  const Index n = k.num_states();
  const bool safety = p.objective() == Objective::Safety;
  const auto& K = p.target().at(0);
  const auto& S = p.safe().at(0);
  std::vector<Index> group(k.row_group_start().begin(), k.row_group_start().end());
  std::vector<ActionId> action(k.row_actions().begin(), k.row_actions().end());
  std::vector<Index> row{0};
  std::vector<StateId> column;
  std::vector<Real> value;
  const StateId goal = static_cast<StateId>(n), fail = static_cast<StateId>(n + 1);
  for (Index x = 0; x < n; ++x) {
    const Real in_target = safety ? 0 : K[x];
    const Real go_on = std::max<Real>(0, S[x] - in_target);
    for (Index r = k.group_begin(x); r < k.group_end(x); ++r) {
      Real mass = 0;
      for (Index e = k.row_begin(r); e < k.row_end(r); ++e) {
        const Real q = k.values()[static_cast<std::size_t>(e)];
        mass += q;
        if (go_on * q > 0) {
          column.push_back(k.columns()[static_cast<std::size_t>(e)]);
          value.push_back(go_on * q);
        }
      }
      if (in_target > 0) column.push_back(goal), value.push_back(in_target);
      if (Real f = (1 - S[x]) + go_on * std::max<Real>(0, 1 - mass); f > 0)
        column.push_back(fail), value.push_back(f);
      row.push_back(static_cast<Index>(value.size()));
    }
  }
  for (StateId absorbing : {goal, fail}) {
    action.push_back(0);
    column.push_back(absorbing);
    value.push_back(1);
    row.push_back(static_cast<Index>(value.size()));
    group.push_back(static_cast<Index>(action.size()));
  }
  return std::make_shared<const TransitionKernel>(TransitionKernel::from_csr(
      n + 2, std::max<Index>(k.num_actions(), 1), std::move(group), std::move(action),
      std::move(row), std::move(column), std::move(value)));
}

Prepared prepare(const ReachAvoidProblem& p) {
  const Index n = p.num_states();
  const auto& K = p.target().at(0);
  const auto& S = p.safe().at(0);
  Prepared out{nullptr, p.explicit_kernel(), {}, {}, p.direction(), false, false};
  if (!deterministic(K) || !deterministic(S)) {
    out.augmented = with_goal_and_fail(p);
    out.kernel = out.augmented.get();
    out.target.assign(static_cast<std::size_t>(n) + 2, 0);
    out.region.assign(static_cast<std::size_t>(n) + 2, 1);
    out.region[static_cast<std::size_t>(n)] = out.region[static_cast<std::size_t>(n) + 1] = 0;
    if (p.objective() == Objective::Safety) {
      // P(G S) = 1 - (opposite) P(F fail).
      out.target[static_cast<std::size_t>(n) + 1] = 1;
      out.direction = p.direction() == Direction::Sup ? Direction::Inf : Direction::Sup;
      out.complement = true;
    } else {
      out.target[static_cast<std::size_t>(n)] = 1;
    }
    return out;
  }
  out.target.resize(static_cast<std::size_t>(n));
  out.region.resize(static_cast<std::size_t>(n));
  if (p.objective() == Objective::Safety) {
    // P(G S) = 1 - (opposite) P(F not S), where leaving the model is reaching not S.
    for (Index s = 0; s < n; ++s) {
      out.target[static_cast<std::size_t>(s)] = S[s] == 0;
      out.region[static_cast<std::size_t>(s)] = S[s] == 1;
    }
    out.direction = p.direction() == Direction::Sup ? Direction::Inf : Direction::Sup;
    out.sink_is_target = true;
    out.complement = true;
  } else {
    for (Index s = 0; s < n; ++s) {
      out.target[static_cast<std::size_t>(s)] = K[s] == 1;
      out.region[static_cast<std::size_t>(s)] = S[s] == 1 && K[s] != 1;
    }
  }
  return out;
}

// A problem prepared for both methods: the reach form, its reverse graph, the graph analysis.
struct Analysed {
  Prepared prep;
  ReverseGraph graph;
  ReachGraphAnalysis ga;

  explicit Analysed(const ReachAvoidProblem& p)
      : prep(prepare(p)),
        graph(*prep.kernel),
        ga(detail::analyse(*prep.kernel, graph, prep.target, prep.region, prep.direction,
                           prep.sink_is_target)) {}
  /// The numerical system on the Maybe states (refers to this object).
  ReachSystem system() const {
    ReachSystem sys{*prep.kernel, ga, prep.direction == Direction::Sup, prep.sink_is_target, {}};
    for (Index s = 0; s < prep.kernel->num_states(); ++s)
      if (ga.value_class[static_cast<std::size_t>(s)] == ReachValueClass::Maybe)
        sys.maybe.push_back(s);
    return sys;
  }
};

std::string check_unbounded(const ReachAvoidProblem& p) {
  if (!p.unbounded())
    return "the horizon is finite; use solver backward_recursion (unbounded solvers need "
           "\"horizon\": \"unbounded\")";
  if (p.explicit_kernel() == nullptr && p.kernel().materialized_bytes() <= 0)
    return "the unbounded solvers need the kernel's explicit rows (graph analysis, linear "
           "solves), and this problem's kernel is " +
           p.kernel().storage() + ", which cannot be multiplied out";
  return {};
}

// A kernel without explicit rows (a factored grid kernel) multiplied out for the graph analysis
// and the linear solves, after a memory check (issue 30: it ended in bad_alloc). The matrix is
// the model's at its truncation; its reverse graph and, for random sets, the copy with goal and
// fail are about as large again each: three matrices in all.
ReachAvoidProblem with_explicit_rows(const ReachAvoidProblem& p) {
  refuse_above_memory_limit(3 * p.kernel().materialized_bytes(),
                            "the unbounded solvers' graph analysis and linear solves (the " +
                                p.kernel().storage() +
                                " kernel multiplied out, its reverse graph and a copy)");
  const Objective o = p.objective();
  return make_problem(p.kernel().materialize(std::numeric_limits<double>::max()), o,
                      has_target(o) ? std::optional(p.target()) : std::nullopt,
                      has_safe_set(o) ? std::optional(p.safe()) : std::nullopt, std::nullopt,
                      p.direction());
}

// Fills values, policy and report from the final x and the per-state rows.
SolveResult finish(const ReachAvoidProblem& problem, const Prepared& prep, const ReachSystem& sys,
                   const std::vector<Real>& x, const std::vector<Index>& row_of,
                   const SolverSettings& settings, const char* method) {
  const auto& k = *prep.kernel;          // rows of states 0..n-1 are the problem's rows
  const Index n = problem.num_states();  // (random sets add goal and fail after them)
  SolveResult result;
  result.solver = method;
  result.value = ValueFunction(n, 0, true);
  auto v = result.value.stage(0);
  for (Index s = 0; s < n; ++s)
    v[static_cast<std::size_t>(s)] =
        prep.complement ? 1 - x[static_cast<std::size_t>(s)] : x[static_cast<std::size_t>(s)];
  if (settings.store_policy) {
    result.policy = Policy(n, 1);
    for (Index s = 0; s < n; ++s) {
      Index r = row_of[static_cast<std::size_t>(s)];
      if (r < 0) r = sys.ga.witness_row[static_cast<std::size_t>(s)];
      if (r < 0) r = k.group_begin(s);
      result.policy(0, s) = k.row_action(r);
    }
  }
  result.diagnostics.kernel_deficit = problem.kernel().deficit();
  result.unbounded.method = method;
  result.unbounded.states_zero = sys.ga.zero;
  result.unbounded.states_one = sys.ga.one;
  result.unbounded.states_maybe = sys.ga.maybe;
  return result;
}

}  // namespace

const char* PolicyIteration::linear_solver() {
  return detail::linear_solver_name();
}

std::string PolicyIteration::explain_unsupported(const ReachAvoidProblem& p) const {
  return check_unbounded(p);
}
std::string IntervalIteration::explain_unsupported(const ReachAvoidProblem& p) const {
  return check_unbounded(p);
}

SolveResult PolicyIteration::solve(const ReachAvoidProblem& problem, const SolverSettings& settings,
                                   const ProgressObserver& observer) const {
  if (auto why = explain_unsupported(problem); !why.empty()) throw UnsupportedError(why);
  if (problem.explicit_kernel() == nullptr)
    return solve(with_explicit_rows(problem), settings, observer);
  const auto t0 = Clock::now();
  const Analysed analysed(problem);
  const Prepared& prep = analysed.prep;
  const ReachGraphAnalysis& ga = analysed.ga;
  const auto& k = *prep.kernel;
  const Index n = k.num_states();
  ReachSystem sys = analysed.system();
  const double graph_seconds = seconds_since(t0);

  std::vector<Real> x = sys.initial_values();
  std::vector<Index> row_of(static_cast<std::size_t>(n), -1);
  // The first policy: sup, the attractor (positive probability of reaching the target from
  // every Maybe state, so I - P_mu is nonsingular); inf, greedy on x (every policy is proper).
  for (Index s : sys.maybe) {
    Index r = sys.sup ? ga.witness_row[static_cast<std::size_t>(s)] : -1;
    if (r < 0) {
      r = k.group_begin(s);
      Real best = sys.q(r, x);
      for (Index c = r + 1; c < k.group_end(s); ++c)
        if (Real v = sys.q(c, x); sys.better(v, best, 0)) best = v, r = c;
    }
    row_of[static_cast<std::size_t>(s)] = r;
  }
  // A switch must gain more than this: rounding must not make two equal rows alternate.
  constexpr Real kImprovement = 1e-12;
  Index iterations = 0;
  for (; !sys.maybe.empty();) {
    evaluate(sys, row_of, x);
    ++iterations;
    if (observer && !observer({0, 0})) {
      SolveResult r;
      r.status = SolveStatus::Cancelled;
      r.solver = name();
      return r;
    }
    bool changed = false;
    for (Index s : sys.maybe) {
      Index& current = row_of[static_cast<std::size_t>(s)];
      Real best = sys.q(current, x);
      for (Index r = k.group_begin(s); r < k.group_end(s); ++r)
        if (Real v = sys.q(r, x); sys.better(v, best, kImprovement)) {
          best = v;
          current = r;
          changed = true;
        }
    }
    if (!changed) break;
    REACH_THROW_UNLESS(iterations < settings.max_iterations, UnsupportedError,
                       "policy iteration: no fixed point after "
                           << iterations << " improvements (max_iterations)");
  }
  SolveResult result = finish(problem, prep, sys, x, row_of, settings, "policy_iteration");
  result.unbounded.precision_kind = UnboundedReport::Precision::BellmanResidual;
  result.unbounded.iterations = iterations;
  result.unbounded.precision = sys.residual(x);
  result.unbounded.graph_seconds = graph_seconds;
  result.timings.total_seconds = seconds_since(t0);
  return result;
}

namespace {

// Interval iteration's policy: inf, greedy on x; sup, greedy among the rows within `slack` of
// the best, chosen by a backward search from the target so that no state is left circling in an
// end component.
std::vector<Index> interval_policy(const Analysed& analysed, const ReachSystem& sys,
                                   const std::vector<Real>& x, Real slack) {
  const Prepared& prep = analysed.prep;
  const ReachGraphAnalysis& ga = analysed.ga;
  const ReverseGraph& g = analysed.graph;
  const auto& k = *prep.kernel;
  const Index n = k.num_states();
  std::vector<Index> row_of(static_cast<std::size_t>(n), -1);
  std::vector<Real> best(static_cast<std::size_t>(n), 0);
  for (Index s : sys.maybe) {
    Index arg = k.group_begin(s);
    Real b = sys.q(arg, x);
    for (Index r = arg + 1; r < k.group_end(s); ++r)
      if (Real v = sys.q(r, x); sys.better(v, b, 0)) b = v, arg = r;
    row_of[static_cast<std::size_t>(s)] = arg;
    best[static_cast<std::size_t>(s)] = b;
  }
  if (sys.sup && !sys.maybe.empty()) {
    std::vector<char> done(static_cast<std::size_t>(n), 0);
    std::deque<Index> queue;
    for (Index s = 0; s < n; ++s)
      if (ga.value_class[static_cast<std::size_t>(s)] == ReachValueClass::One) {
        done[static_cast<std::size_t>(s)] = 1;
        queue.push_back(s);
      }
    for (Index s : sys.maybe)
      if (prep.sink_is_target)
        for (Index r = k.group_begin(s); r < k.group_end(s); ++r)
          if (g.leaks[static_cast<std::size_t>(r)] &&
              sys.q(r, x) >= best[static_cast<std::size_t>(s)] - slack &&
              !done[static_cast<std::size_t>(s)]) {
            done[static_cast<std::size_t>(s)] = 1;
            row_of[static_cast<std::size_t>(s)] = r;
            queue.push_back(s);
          }
    g.search_backwards(queue, [&](Index r, Index s) {
      if (done[static_cast<std::size_t>(s)] ||
          ga.value_class[static_cast<std::size_t>(s)] != ReachValueClass::Maybe ||
          sys.q(r, x) < best[static_cast<std::size_t>(s)] - slack)
        return false;
      done[static_cast<std::size_t>(s)] = 1;
      row_of[static_cast<std::size_t>(s)] = r;
      return true;
    });
  }
  return row_of;
}

}  // namespace

SolveResult IntervalIteration::solve(const ReachAvoidProblem& problem,
                                     const SolverSettings& settings,
                                     const ProgressObserver& observer) const {
  if (auto why = explain_unsupported(problem); !why.empty()) throw UnsupportedError(why);
  if (problem.explicit_kernel() == nullptr)
    return solve(with_explicit_rows(problem), settings, observer);
  REACH_THROW_UNLESS(settings.precision > 0, ModelError,
                     "interval iteration: precision must be > 0, got " << settings.precision);
  const auto t0 = Clock::now();
  const Analysed analysed(problem);
  const Prepared& prep = analysed.prep;
  const auto& k = *prep.kernel;
  const Index n = k.num_states();
  ReachSystem sys = analysed.system();
  // For sup the upper bound converges only on the quotient by the maximal end components:
  // a component's value is the best of its rows that leave it.
  detail::EndComponents ec;
  if (sys.sup) {
    ec = detail::maximal_end_components(k, sys.maybe);
  } else {
    ec.component.assign(static_cast<std::size_t>(n), -1);
  }
  const double graph_seconds = seconds_since(t0);

  std::vector<Real> lower = sys.initial_values(), upper = lower;
  for (Index s : sys.maybe)
    upper[static_cast<std::size_t>(s)] = 1;
  std::vector<Real> component_best(static_cast<std::size_t>(ec.count));
  auto sweep = [&](std::vector<Real>& x) {
    std::fill(component_best.begin(), component_best.end(), sys.sup ? Real{0} : Real{1});
    for (Index s : sys.maybe) {
      const Index c = ec.component[static_cast<std::size_t>(s)];
      Real best = sys.sup ? 0 : 1;
      for (Index r = k.group_begin(s); r < k.group_end(s); ++r) {
        if (c >= 0 && ec.internal[static_cast<std::size_t>(r)]) continue;
        const Real v = sys.q(r, x);
        best = sys.sup ? std::max(best, v) : std::min(best, v);
      }
      if (c < 0)
        x[static_cast<std::size_t>(s)] = best;  // Gauss-Seidel: sound for both bounds
      else
        component_best[static_cast<std::size_t>(c)] =
            std::max(component_best[static_cast<std::size_t>(c)], best);
    }
    for (Index s : sys.maybe)
      if (const Index c = ec.component[static_cast<std::size_t>(s)]; c >= 0)
        x[static_cast<std::size_t>(s)] = component_best[static_cast<std::size_t>(c)];
  };
  Index iterations = 0;
  Real gap = sys.maybe.empty() ? 0 : 1;
  while (gap > 2 * settings.precision) {
    REACH_THROW_UNLESS(iterations < settings.max_iterations, UnsupportedError,
                       "interval iteration: the bounds are still "
                           << gap << " apart after " << iterations << " sweeps (max_iterations)");
    sweep(lower);
    sweep(upper);
    ++iterations;
    gap = 0;
    for (Index s : sys.maybe)
      gap = std::max(gap, upper[static_cast<std::size_t>(s)] - lower[static_cast<std::size_t>(s)]);
    if (observer && iterations % 64 == 0 && !observer({0, 0})) {
      SolveResult r;
      r.status = SolveStatus::Cancelled;
      r.solver = name();
      return r;
    }
  }
  std::vector<Real> x(static_cast<std::size_t>(n));
  for (Index s = 0; s < n; ++s)
    x[static_cast<std::size_t>(s)] =
        (lower[static_cast<std::size_t>(s)] + upper[static_cast<std::size_t>(s)]) / 2;

  const std::vector<Index> row_of =
      interval_policy(analysed, sys, x, 2 * settings.precision + 1e-12);
  SolveResult result = finish(problem, prep, sys, x, row_of, settings, "interval_iteration");
  result.unbounded.iterations = iterations;
  result.unbounded.precision = gap / 2;
  result.unbounded.end_components = ec.count;
  result.unbounded.graph_seconds = graph_seconds;
  result.timings.total_seconds = seconds_since(t0);
  return result;
}

}  // namespace reach
