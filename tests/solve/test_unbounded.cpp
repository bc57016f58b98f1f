// SPDX-License-Identifier: Apache-2.0
// Unbounded horizons: closed forms (gambler's ruin), models that need the graph analysis (end
// components, Prob0/Prob1), policy iteration against interval iteration on random models, and
// finite horizons converging to the unbounded value.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "../support/load.h"
#include "../support/random_models.h"
#include "reach/core/error.h"
#include "reach/model/kernel_builder.h"
#include "reach/solve/backward_recursion.h"
#include "reach/solve/unbounded.h"

using namespace reach;
using Catch::Matchers::Contains;

namespace {

CoveringSequence indicator(Index n, const std::vector<Index>& members) {
  std::vector<Real> v(static_cast<std::size_t>(n), 0);
  for (Index s : members)
    v[static_cast<std::size_t>(s)] = 1;
  return CoveringSequence::constant(CoveringFunction::dense(std::move(v)));
}

SolverSettings precise(Real precision = 1e-12) {
  SolverSettings s;
  s.precision = precision;
  return s;
}

// Gambler's ruin on 0..M: from 0 < i < M, action a wins (+1) with probability p[a], else -1;
// 0 and M absorb. P(reach M from i) = (1 - r^i) / (1 - r^M), r = (1 - p) / p (i / M if p = 1/2).
std::shared_ptr<const TransitionKernel> gambler(Index M, const std::vector<Real>& p) {
  KernelBuilder b(M + 1, static_cast<Index>(p.size()));
  b.add(0, 0, 0, 1);
  b.add(M, 0, M, 1);
  for (Index i = 1; i < M; ++i)
    for (std::size_t a = 0; a < p.size(); ++a) {
      b.add(i, static_cast<ActionId>(a), i + 1, p[a]);
      b.add(i, static_cast<ActionId>(a), i - 1, 1 - p[a]);
    }
  return std::make_shared<const TransitionKernel>(b.build());
}

Real ruin(Index i, Index M, Real p) {
  if (p == 0.5) return static_cast<Real>(i) / static_cast<Real>(M);
  const Real r = (1 - p) / p;
  return (1 - std::pow(r, static_cast<Real>(i))) / (1 - std::pow(r, static_cast<Real>(M)));
}

}  // namespace

TEST_CASE("Gambler's ruin: both methods give the closed form, max and min", "[solve][unbounded]") {
  const Index M = 20;
  auto k = gambler(M, {0.45, 0.55, 0.5});
  for (Direction d : {Direction::Sup, Direction::Inf}) {
    const Real p = d == Direction::Sup ? 0.55 : 0.45;  // a higher win probability is better
    auto problem = ReachAvoidProblem::reach(k, indicator(M + 1, {M}), 0, d).as_unbounded();
    auto pi = PolicyIteration().solve(problem, {});
    auto ii = IntervalIteration().solve(problem, precise(1e-11));
    CHECK(pi.unbounded.method == "policy_iteration");
    CHECK(pi.unbounded.states_maybe == M - 1);
    for (Index i = 0; i <= M; ++i) {
      INFO("direction " << (d == Direction::Sup ? "sup" : "inf") << ", i = " << i);
      CHECK(pi.value(0, i) == Approx(ruin(i, M, p)).margin(1e-13));
      CHECK(ii.value(0, i) == Approx(ruin(i, M, p)).margin(1e-11));
      if (i > 0 && i < M) {
        CHECK(pi.policy(0, i) == (d == Direction::Sup ? 1u : 0u));
        CHECK(ii.policy(0, i) == (d == Direction::Sup ? 1u : 0u));
      }
    }
    CHECK(pi.unbounded.precision < 1e-14);
    CHECK(ii.unbounded.precision <= 1e-11);
  }
  // A fair coin only: i / M.
  auto fair = ReachAvoidProblem::reach(gambler(M, {0.5}), indicator(M + 1, {M}), 0, Direction::Sup)
                  .as_unbounded();
  auto v = PolicyIteration().solve(fair, {});
  for (Index i = 0; i <= M; ++i)
    CHECK(v.value(0, i) == Approx(static_cast<Real>(i) / M).margin(1e-14));
}

TEST_CASE("A state that can wait forever: Prob0A gives min 0, max takes the gamble",
          "[solve][unbounded][graph]") {
  // 0: wait (self-loop) or gamble (goal 1/2, fail 1/2); 1 goal; 2 fail.
  KernelBuilder b(3, 2);
  b.add(0, 0, 0, 1);
  b.add(0, 1, 1, 0.5);
  b.add(0, 1, 2, 0.5);
  b.add(1, 0, 1, 1);
  b.add(2, 0, 2, 1);
  auto k = std::make_shared<const TransitionKernel>(b.build());
  for (Direction d : {Direction::Sup, Direction::Inf}) {
    auto problem = ReachAvoidProblem::reach(k, indicator(3, {1}), 0, d).as_unbounded();
    const Real expected = d == Direction::Sup ? 0.5 : 0.0;
    for (auto* solver :
         std::initializer_list<const Solver*>{new PolicyIteration, new IntervalIteration}) {
      auto r = solver->solve(problem, precise());
      INFO(solver->name());
      CHECK(r.value(0, 0) == Approx(expected).margin(1e-15));
      CHECK(r.policy(0, 0) == (d == Direction::Sup ? 1u : 0u));
      delete solver;
    }
  }
  // Graph analysis alone: min has state 0 among the zeros.
  std::vector<char> target{0, 1, 0}, region{1, 0, 0};
  auto ga = analyse_unbounded_reach(*k, target, region, Direction::Inf);
  CHECK(ga.value_class[0] == ReachValueClass::Zero);
  auto gs = analyse_unbounded_reach(*k, target, region, Direction::Sup);
  CHECK(gs.value_class[0] == ReachValueClass::Maybe);
}

TEST_CASE("An end component: sup leaves it by its best exit (interval iteration collapses it)",
          "[solve][unbounded][graph]") {
  // u <-> v by "swap"; u exits to goal 0.3 / fail 0.7, v to goal 0.6 / fail 0.4. States:
  // 0 u, 1 v, 2 goal, 3 fail. Pmax(u) = Pmax(v) = 0.6 (swap to v, exit); Pmin = 0 (swap forever).
  KernelBuilder b(4, 2);
  b.add(0, 0, 1, 1);
  b.add(0, 1, 2, 0.3);
  b.add(0, 1, 3, 0.7);
  b.add(1, 0, 0, 1);
  b.add(1, 1, 2, 0.6);
  b.add(1, 1, 3, 0.4);
  b.add(2, 0, 2, 1);
  b.add(3, 0, 3, 1);
  auto k = std::make_shared<const TransitionKernel>(b.build());
  auto sup = ReachAvoidProblem::reach(k, indicator(4, {2}), 0, Direction::Sup).as_unbounded();
  auto pi = PolicyIteration().solve(sup, {});
  auto ii = IntervalIteration().solve(sup, precise());
  for (Index s : {0, 1}) {
    CHECK(pi.value(0, s) == Approx(0.6).margin(1e-15));
    CHECK(ii.value(0, s) == Approx(0.6).margin(1e-12));
  }
  CHECK(ii.unbounded.end_components == 1);
  // The policies leave: u swaps to v, v exits.
  CHECK(pi.policy(0, 0) == 0u);
  CHECK(pi.policy(0, 1) == 1u);
  CHECK(ii.policy(0, 0) == 0u);
  CHECK(ii.policy(0, 1) == 1u);
  auto inf = ReachAvoidProblem::reach(k, indicator(4, {2}), 0, Direction::Inf).as_unbounded();
  CHECK(PolicyIteration().solve(inf, {}).value(0, 0) == 0);
  CHECK(IntervalIteration().solve(inf, precise()).value(0, 1) == 0);
}

TEST_CASE("Prob1E: retrying forever reaches the goal surely", "[solve][unbounded][graph]") {
  // 0: try (goal 1/2, back to 0 with 1/2) or quit (fail). Pmax = 1 by graph analysis alone.
  KernelBuilder b(3, 2);
  b.add(0, 0, 1, 0.5);
  b.add(0, 0, 0, 0.5);
  b.add(0, 1, 2, 1);
  b.add(1, 0, 1, 1);
  b.add(2, 0, 2, 1);
  auto k = std::make_shared<const TransitionKernel>(b.build());
  auto r = PolicyIteration().solve(
      ReachAvoidProblem::reach(k, indicator(3, {1}), 0, Direction::Sup).as_unbounded(), {});
  CHECK(r.value(0, 0) == 1);
  CHECK(r.unbounded.states_one == 2);
  CHECK(r.unbounded.states_maybe == 0);
  CHECK(r.policy(0, 0) == 0u);
}

TEST_CASE("Unbounded safety counts leaving the model as failure", "[solve][unbounded]") {
  // 0: stay (keeps 0.9, loses 0.1) or move to 1 (safe, absorbing). 2: unsafe.
  KernelBuilder b(3, 2);
  b.add(0, 0, 0, 0.9);
  b.add(0, 1, 1, 0.5);
  b.add(0, 1, 2, 0.5);
  b.add(1, 0, 1, 1);
  b.add(2, 0, 2, 1);
  auto k = std::make_shared<const TransitionKernel>(b.build());
  auto sup = ReachAvoidProblem::safety(k, indicator(3, {0, 1}), 0, Direction::Sup).as_unbounded();
  // Staying loses everything eventually (0.9^n -> 0); moving keeps 0.5.
  CHECK(PolicyIteration().solve(sup, {}).value(0, 0) == Approx(0.5).margin(1e-15));
  CHECK(IntervalIteration().solve(sup, precise()).value(0, 0) == Approx(0.5).margin(1e-12));
  auto inf = ReachAvoidProblem::safety(k, indicator(3, {0, 1}), 0, Direction::Inf).as_unbounded();
  CHECK(PolicyIteration().solve(inf, {}).value(0, 0) == 0);
  CHECK(PolicyIteration().solve(inf, {}).value(0, 1) == 1);
}

TEST_CASE(
    "Policy iteration and interval iteration agree on random models; finite horizons "
    "converge to them",
    "[solve][unbounded][random]") {
  std::mt19937_64 g(2026);
  std::uniform_real_distribution<Real> u(0, 1);
  for (int trial = 0; trial < 60; ++trial) {
    // Transition probabilities of at least about 0.05, so that N = 4000 steps are close to the
    // limit (test::random_kernel's can be 1e-4, whose chains approach it too slowly).
    std::uniform_int_distribution<Index> size(2, 30), actions(1, 3), succ(1, 4);
    const Index states = size(g), m = actions(g);
    KernelBuilder b(states, m);
    for (Index s = 0; s < states; ++s)
      for (ActionId a = 0; a < static_cast<ActionId>(m); ++a) {
        if (a > 0 && u(g) < 0.3) continue;
        const Index count = succ(g);
        std::vector<Real> w(static_cast<std::size_t>(count));
        Real total = 0;
        for (auto& x : w)
          total += (x = 0.2 + u(g));
        const Real mass = trial % 3 == 0 ? 0.9 + 0.1 * u(g) : 1.0;  // a third lose mass
        for (auto& x : w)
          b.add(s, a, static_cast<Index>(g() % static_cast<std::uint64_t>(states)),
                x / total * mass);
      }
    auto k = std::make_shared<const TransitionKernel>(b.build());
    const Index n = k->num_states();
    // Deterministic sets in two trials of three, random ones (time-invariant) in the third.
    const bool random_sets = trial % 3 == 1;
    std::vector<Real> target(static_cast<std::size_t>(n)), safe(static_cast<std::size_t>(n));
    for (Index s = 0; s < n; ++s) {
      auto& t = target[static_cast<std::size_t>(s)];
      auto& c = safe[static_cast<std::size_t>(s)];
      t = u(g) < 0.15 ? (random_sets ? u(g) : 1.0) : 0.0;
      c = u(g) < 0.8 ? (random_sets ? 0.7 + 0.3 * u(g) : 1.0) : 0.0;
      c = std::max(c, t);
    }
    for (Direction d : {Direction::Sup, Direction::Inf}) {
      for (bool safety : {false, true}) {
        INFO("trial " << trial << (random_sets ? " random sets" : "")
                      << (safety ? " safety" : " reach-avoid")
                      << (d == Direction::Sup ? " sup" : " inf"));
        auto make = [&](Index N) {
          auto set = [](const std::vector<Real>& v) {
            return CoveringSequence::constant(CoveringFunction::dense(v));
          };
          return safety ? ReachAvoidProblem::safety(k, set(safe), N, d)
                        : ReachAvoidProblem(k, set(target), set(safe), N, d);
        };
        auto unbounded = make(0).as_unbounded();
        auto pi = PolicyIteration().solve(unbounded, {});
        auto ii = IntervalIteration().solve(unbounded, precise(1e-9));
        SolverSettings finite;
        finite.stored_values = StoredValues::FirstStage;
        finite.store_policy = false;
        auto fin = reach::solve(make(4000), finite);
        for (Index s = 0; s < n; ++s) {
          CHECK(std::abs(pi.value(0, s) - ii.value(0, s)) <= 1e-9 + 1e-12);
          CHECK(pi.value(0, s) >= 0);
          CHECK(pi.value(0, s) <= 1);
          // Reach-avoid values grow with N, safety values shrink, towards the limit.
          if (safety)
            CHECK(fin.value(0, s) >= pi.value(0, s) - 1e-12);
          else
            CHECK(fin.value(0, s) <= pi.value(0, s) + 1e-12);
          CHECK(fin.value(0, s) == Approx(pi.value(0, s)).margin(1e-6));
        }
        CHECK(pi.unbounded.precision < 1e-12);
      }
    }
  }
}

TEST_CASE("Random time-invariant sets, drawn afresh at each step, over an unbounded horizon",
          "[solve][unbounded][random_sets]") {
  // a -> b; b -> a or goal (1/2 each); a is safe with probability 0.9 at each visit.
  // x_a = 0.9 x_b, x_b = 1/2 + x_a / 2: x_a = 0.45 / 0.55 = 9/11 (by hand).
  KernelBuilder b(3, 1);
  b.add(0, 0, 1, 1);
  b.add(1, 0, 0, 0.5);
  b.add(1, 0, 2, 0.5);
  b.add(2, 0, 2, 1);
  auto k = std::make_shared<const TransitionKernel>(b.build());
  auto safe = CoveringSequence::constant(CoveringFunction::dense({0.9, 1, 1}));
  auto problem = ReachAvoidProblem(k, indicator(3, {2}), safe, 0, Direction::Sup).as_unbounded();
  auto pi = PolicyIteration().solve(problem, {});
  auto ii = IntervalIteration().solve(problem, precise());
  CHECK(pi.value(0, 0) == Approx(9.0 / 11).margin(1e-15));
  CHECK(ii.value(0, 0) == Approx(9.0 / 11).margin(1e-12));
  CHECK(pi.value.num_states() == 3);  // the goal and fail states added inside are not reported
  // Safety of the same random set with a safe exit: a stays (1/2) or leaves to the absorbing,
  // surely safe c (1/2): s_a = 0.9 (s_a / 2 + 1/2) = 9/11.
  KernelBuilder c(2, 1);
  c.add(0, 0, 0, 0.5);
  c.add(0, 0, 1, 0.5);
  c.add(1, 0, 1, 1);
  auto kc = std::make_shared<const TransitionKernel>(c.build());
  auto s = ReachAvoidProblem::safety(
               kc, CoveringSequence::constant(CoveringFunction::dense({0.9, 1})), 0, Direction::Inf)
               .as_unbounded();
  CHECK(PolicyIteration().solve(s, {}).value(0, 0) == Approx(9.0 / 11).margin(1e-15));
  CHECK(IntervalIteration().solve(s, precise()).value(0, 0) == Approx(9.0 / 11).margin(1e-12));
}

TEST_CASE("Policy iteration refuses LU factors that fill in; interval iteration solves the model",
          "[solve][unbounded]") {
  // 2*10^4 states, 3 choices of 4 random successors each and 5% to an absorbing failure: the
  // LU of such an unstructured graph needs about 2*10^12 flops (UMFPACK's estimate).
  const Index n = 20000;
  std::mt19937_64 g(5);
  KernelBuilder b(n, 3);
  for (Index s = 0; s + 1 < n; ++s)
    for (ActionId a = 0; a < 3; ++a) {
      for (int j = 0; j < 4; ++j)
        b.add(s, a, static_cast<Index>(g() % static_cast<std::uint64_t>(n - 1)), 0.95 / 4);
      b.add(s, a, n - 1, 0.05);
    }
  b.add(n - 1, 0, n - 1, 1);
  auto k = std::make_shared<const TransitionKernel>(b.build());
  std::vector<Index> goal;
  for (Index s = 0; s < 200; ++s)
    goal.push_back(s * 97);
  auto problem = ReachAvoidProblem::reach(k, indicator(n, goal), 0, Direction::Sup).as_unbounded();
  CHECK_THROWS_WITH(
      PolicyIteration().solve(problem, {}),
      Contains("fills in too much for a direct solver: use solver interval_iteration"));
  auto ii = IntervalIteration().solve(problem, precise(1e-9));
  CHECK(ii.unbounded.precision <= 1e-9);
  CHECK(ii.value(0, 1) > 0);
  CHECK(ii.value(0, 1) < 1);
}

TEST_CASE("Finite horizons approach the gambler's closed form as N grows", "[solve][unbounded]") {
  const Index M = 10;
  auto k = gambler(M, {0.45});
  SolverSettings s;
  s.stored_values = StoredValues::FirstStage;
  Real previous = 0;
  for (Index N : {10, 50, 200, 1000}) {
    auto v = reach::solve(ReachAvoidProblem::reach(k, indicator(M + 1, {M}), N, Direction::Sup), s)
                 .value(0, 5);
    CHECK(v >= previous);
    previous = v;
  }
  CHECK(previous == Approx(ruin(5, M, 0.45)).margin(1e-12));
}

TEST_CASE("Unbounded problems need time-invariant sets and their own solvers",
          "[solve][unbounded][errors]") {
  auto k = gambler(4, {0.5});
  std::vector<CoveringFunction> steps;
  for (int j = 0; j < 3; ++j)
    steps.push_back(CoveringFunction::dense(std::vector<Real>(5, j == 2 ? 1.0 : 0.0)));
  CHECK_THROWS_WITH(ReachAvoidProblem::reach(k, CoveringSequence::time_indexed(std::move(steps)), 2,
                                             Direction::Sup)
                        .as_unbounded(),
                    Contains("an unbounded horizon needs a time-invariant target"));
  auto unbounded = ReachAvoidProblem::reach(k, indicator(5, {4}), 0, Direction::Sup).as_unbounded();
  CHECK_THROWS_WITH(BackwardRecursion().solve(unbounded, {}), Contains("the horizon is unbounded"));
  auto finite = ReachAvoidProblem::reach(k, indicator(5, {4}), 3, Direction::Sup);
  CHECK_THROWS_WITH(PolicyIteration().solve(finite, {}), Contains("the horizon is finite"));
  SolverSettings few = precise();
  few.max_iterations = 2;
  CHECK_THROWS_WITH(
      IntervalIteration().solve(
          ReachAvoidProblem::reach(gambler(30, {0.5}), indicator(31, {30}), 0, Direction::Sup)
              .as_unbounded(),
          few),
      Contains("interval iteration: the bounds are still"));
}

TEST_CASE("Specs say \"horizon\": \"unbounded\"; sets that change with k are refused there",
          "[solve][unbounded][spec]") {
  nlohmann::json spec = nlohmann::json::parse(R"({
    "model": {"type": "explicit", "states": ["a", "goal", "trap"], "actions": ["try"],
              "transitions": [{"from": "a", "action": "try", "to": {"goal": 0.25, "a": 0.5, "trap": 0.25}},
                              {"from": "goal", "action": "try", "to": {"goal": 1}},
                              {"from": "trap", "action": "try", "to": {"trap": 1}}]},
    "objective": {"type": "reach", "optimize": "max", "horizon": "unbounded",
                  "target": {"type": "states", "states": ["goal"]}},
    "report": {"initial_states": ["a"]}})");
  // x = 0.25 + 0.5 x: x = 1/2.
  auto loaded = test::load_json(spec, "unbounded-spec");
  CHECK(loaded.spec.solver->name == "policy_iteration");
  CHECK(reach::solve(loaded).value(0, 0) == Approx(0.5).margin(1e-15));
  spec["solver"] = {{"type", "interval_iteration"}, {"precision", 1e-10}};
  auto ii = reach::solve(test::load_json(spec, "unbounded-spec"));
  CHECK(ii.value(0, 0) == Approx(0.5).margin(1e-10));
  CHECK(ii.unbounded.precision <= 1e-10);
  spec["solver"] = {{"type", "backward_recursion"}};
  CHECK_THROWS_WITH(reach::solve(test::load_json(spec, "unbounded-spec")),
                    Contains("the horizon is unbounded"));
  spec.erase("solver");
  // A random target (goal with 1/2 at each step) is drawn afresh at every step: from goal it is
  // reached surely in the end, so V(a) = 1/4 + V(a)/2 = 1/2 again.
  spec["objective"]["target"] = {{"type", "covering"}, {"values", {{"goal", 0.5}}}};
  CHECK(reach::solve(test::load_json(spec, "unbounded-spec")).value(0, 0) ==
        Approx(0.5).margin(1e-15));
  spec["objective"]["target"] = {{"type", "time_indexed"},
                                 {"steps", {{{"type", "states"}, {"states", {"goal"}}}}}};
  CHECK_THROWS_WITH(test::load_json(spec, "unbounded-spec"),
                    Contains("an unbounded horizon needs a time-invariant set"));
  spec["objective"]["horizon"] = "forever";
  CHECK_THROWS_WITH(test::load_json(spec, "unbounded-spec"), Contains("/objective/horizon"));
}
