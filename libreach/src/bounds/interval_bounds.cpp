// SPDX-License-Identifier: Apache-2.0
#include "reach/bounds/interval_bounds.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "reach/bounds/covering_bounds.h"
#include "reach/bounds/interval_abstraction.h"
#include "reach/bounds/plain_intervals.h"
#include "reach/core/error.h"
#include "reach/solve/backward_recursion.h"
#include "reach/solve/unbounded.h"

namespace reach {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// `a` with a[k](x) replaced by min (or max) with b[k](x) where they disagree in the wrong order:
// lowering the target of the lower problem, or raising the safe set of the upper one, keeps the
// bound sound (the value is increasing in both) and makes the problem well posed (p_K <= p_K').
CoveringSequence order_pointwise(CoveringSequence a, const CoveringSequence& b, bool take_min,
                                 Index horizon) {
  const Index steps = a.is_constant() && b.is_constant() ? 1 : horizon + 1;
  bool violated = false;
  for (Index k = 0; k < steps && !violated; ++k)
    violated = take_min ? a.at(k).first_violation_of_subset(b.at(k)) >= 0
                        : b.at(k).first_violation_of_subset(a.at(k)) >= 0;
  if (!violated) return a;
  std::vector<CoveringFunction> out;
  for (Index k = 0; k < steps; ++k) {
    std::vector<Real> v = a.at(k).to_vector();
    for (std::size_t x = 0; x < v.size(); ++x) {
      const Real other = b.at(k)[static_cast<Index>(x)];
      v[x] = take_min ? std::min(v[x], other) : std::max(v[x], other);
    }
    out.push_back(CoveringFunction::dense(std::move(v)));
  }
  return steps == 1 ? CoveringSequence::constant(std::move(out.front()))
                    : CoveringSequence::time_indexed(std::move(out));
}

struct BoundSolve {
  SolveResult lower, upper;
  Index iterations = 0;
  Real last_change = 0;
};

// Interval iteration on the two bounds: the lower from 0 up, the upper from 1 down. Every iterate
// is sound (the true value is a fixed point of an operator between the two views'), and the
// running max (min) keeps them monotone.
BoundSolve iterate_unbounded(const BoundingProblems& b, const SolverSettings& settings) {
  const ReachAvoidProblem& lo = *b.lower;
  const ReachAvoidProblem& hi = *b.upper;
  const Index n = lo.num_states();
  BoundSolve out;
  std::vector<Real> L(static_cast<std::size_t>(n), 0.0), U(static_cast<std::size_t>(n), 1.0);
  std::vector<Real> next(L.size()), best(L.size());
  std::vector<ActionId> arg(L.size()), pol_lo(L.size()), pol_hi(L.size());
  const auto wl = lo.kernel().make_workspace(), wu = hi.kernel().make_workspace();
  const int threads = sweep_threads(settings.threads);
  ClampStats clamps;
  for (Index it = 1; it <= settings.max_iterations; ++it) {
    Real change = 0;
    lo.kernel().stage(lo.coefficients(0), lo.direction(), L.data(), next.data(), pol_lo.data(),
                      wl.get(), threads, best, arg, clamps);
    for (std::size_t x = 0; x < L.size(); ++x) {
      const Real v = std::max(L[x], next[x]);
      change = std::max(change, v - L[x]);
      L[x] = v;
    }
    hi.kernel().stage(hi.coefficients(0), hi.direction(), U.data(), next.data(), pol_hi.data(),
                      wu.get(), threads, best, arg, clamps);
    for (std::size_t x = 0; x < U.size(); ++x) {
      const Real v = std::min(U[x], next[x]);
      change = std::max(change, U[x] - v);
      U[x] = v;
    }
    out.iterations = it;
    out.last_change = change;
    if (change <= settings.precision) break;
  }
  for (auto* r : {&out.lower, &out.upper}) {
    r->value = ValueFunction(n, 0, true);
    if (settings.store_policy) r->policy = Policy(n, 1);
  }
  std::copy(L.begin(), L.end(), out.lower.value.stage(0).begin());
  std::copy(U.begin(), U.end(), out.upper.value.stage(0).begin());
  if (settings.store_policy)
    for (Index x = 0; x < n; ++x) {
      out.lower.policy(0, x) = pol_lo[static_cast<std::size_t>(x)];
      out.upper.policy(0, x) = pol_hi[static_cast<std::size_t>(x)];
    }
  return out;
}

}  // namespace

std::shared_ptr<const BoundingProblems> make_bounding_problems(
    const GridModel& model, const StateSet& target, const StateSet& safe, Objective objective,
    std::optional<Index> horizon, Direction direction, const BoundsOptions& options) {
  const auto t0 = Clock::now();
  const bool plain = options.abstraction == BoundsAbstraction::Plain;
  IntervalOptions io;
  io.truncation = options.truncation.value_or(model.truncation);
  io.threads = options.threads;
  const auto abstraction = IntervalAbstraction::build(model, io);
  auto out = std::make_shared<BoundingProblems>();
  std::shared_ptr<const KernelOperator> lower_op, upper_op;
  if (plain) {
    const auto rows = PlainIntervals::build(*abstraction, options.memory_limit_bytes);
    lower_op = rows->view(BoundSide::Lower);
    upper_op = rows->view(BoundSide::Upper);
    out->bytes = rows->bytes();
  } else {
    lower_op = abstraction->view(BoundSide::Lower);
    upper_op = abstraction->view(BoundSide::Upper);
    out->bytes = abstraction->report().table_bytes;
  }
  const Index N = horizon.value_or(0);
  std::optional<CoveringBounds> t, s;
  if (has_target(objective)) t = covering_bounds_on_grid(target, model, N);
  if (has_safe_set(objective)) s = covering_bounds_on_grid(safe, model, N);
  if (t && s) {
    t->min = order_pointwise(std::move(t->min), s->min, true, N);
    s->max = order_pointwise(std::move(s->max), t->max, false, N);
  }
  auto pose = [&](std::shared_ptr<const KernelOperator> op, bool lower) {
    std::optional<CoveringSequence> ts, ss;
    if (t) ts = lower ? t->min : t->max;
    if (s) ss = lower ? s->min : s->max;
    return std::make_shared<const ReachAvoidProblem>(
        make_problem(std::move(op), objective, std::move(ts), std::move(ss), horizon, direction));
  };
  out->lower = pose(lower_op, true);
  out->upper = pose(upper_op, false);
  out->abstraction = std::string(to_string(options.abstraction));
  const IntervalReport& r = abstraction->report();
  out->order = r.order;
  out->factor_margin = r.factor_margin;
  out->largest_row_margin = r.largest_row_margin;
  out->largest_rest = r.largest_rest;
  out->truncation = r.truncation;
  out->build_seconds = seconds_since(t0);
  return out;
}

std::string IntervalBoundsSolver::explain_unsupported(const ReachAvoidProblem& problem) const {
  if (problem.bounds() == nullptr)
    return "this problem carries no interval abstraction: bounds need a grid model, built with "
           "\"solver\": {\"type\": \"interval_bounds\"} or `reach solve --bounds`";
  if (problem.unbounded()) return IntervalIteration().explain_unsupported(problem);
  return BackwardRecursion().explain_unsupported(problem);
}

SolveResult IntervalBoundsSolver::solve(const ReachAvoidProblem& problem,
                                        const SolverSettings& settings,
                                        const ProgressObserver& observer) const {
  if (auto why = explain_unsupported(problem); !why.empty()) throw UnsupportedError(why);
  const auto t0 = Clock::now();
  SolverSettings s = settings;
  s.reference_sweep = false;  // the views' own stages round outward
  SolveResult result = problem.unbounded() ? IntervalIteration().solve(problem, s, observer)
                                           : BackwardRecursion().solve(problem, s, observer);
  if (result.status != SolveStatus::Solved) return result;
  const BoundingProblems& b = *problem.bounds();
  const bool sup = problem.direction() == Direction::Sup;
  const auto t1 = Clock::now();
  BoundSolve bs;
  if (problem.unbounded()) {
    bs = iterate_unbounded(b, s);
  } else {
    // Only the certified side's policy is kept.
    SolverSettings lo = s, hi = s;
    lo.store_policy = s.store_policy && sup;
    hi.store_policy = s.store_policy && !sup;
    bs.lower = BackwardRecursion().solve(*b.lower, lo);
    bs.upper = BackwardRecursion().solve(*b.upper, hi);
  }
  ValueBounds v;
  v.solve_seconds = seconds_since(t1);
  v.lower = std::move(bs.lower.value);
  v.upper = std::move(bs.upper.value);
  v.abstraction = b.abstraction;
  v.order = b.order;
  v.certified = sup ? "lower" : "upper";
  v.factor_margin = b.factor_margin;
  v.largest_row_margin = b.largest_row_margin;
  v.largest_rest = b.largest_rest;
  v.truncation = b.truncation;
  v.build_seconds = b.build_seconds;
  v.bytes = b.bytes;
  v.iterations = bs.iterations;
  v.last_change = bs.last_change;
  if (s.store_policy) result.policy = std::move(sup ? bs.lower.policy : bs.upper.policy);
  result.bounds = std::move(v);
  result.solver = name();
  result.timings.total_seconds = seconds_since(t0);
  return result;
}

}  // namespace reach
