// SPDX-License-Identifier: Apache-2.0
// Small models whose values are computed by hand (the calculations are in the comments).
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "reach/core/error.h"
#include "reach/model/kernel_builder.h"
#include "reach/solve/backward_recursion.h"

using namespace reach;
using Catch::Matchers::Contains;

namespace {

// States 0 = start, 1 = goal, 2 = trap. Action 0 "safe": 0 -> 1 or 0, each 1/2.
// Action 1 "risky": 0 -> 1 w.p. 0.9, 0 -> 2 w.p. 0.1. Goal and trap loop under action 0 only.
std::shared_ptr<const TransitionKernel> gamble_kernel() {
  KernelBuilder b(3, 2);
  b.add(0, 0, 1, 0.5);
  b.add(0, 0, 0, 0.5);
  b.add(0, 1, 1, 0.9);
  b.add(0, 1, 2, 0.1);
  b.add(1, 0, 1, 1.0);
  b.add(2, 0, 2, 1.0);
  return std::make_shared<const TransitionKernel>(b.build());
}

CoveringSequence states(Index n, std::vector<Index> members) {
  return CoveringSequence::constant(CoveringFunction::indicator_of(n, members));
}

}  // namespace

TEST_CASE("Reach, sup and inf, on the gamble model", "[solve][hand]") {
  auto k = gamble_kernel();
  SECTION("N = 1") {
    // V_1 = 1_{goal} = (0, 1, 0). V_0(0) = max(0.5, 0.9) = 0.9 (risky); min = 0.5 (safe).
    auto sup = solve(ReachAvoidProblem::reach(k, states(3, {1}), 1, Direction::Sup));
    CHECK(sup.value(0, 0) == Approx(0.9));
    CHECK(sup.policy(0, 0) == 1);
    auto inf = solve(ReachAvoidProblem::reach(k, states(3, {1}), 1, Direction::Inf));
    CHECK(inf.value(0, 0) == Approx(0.5));
    CHECK(inf.policy(0, 0) == 0);
  }
  SECTION("N = 2: the optimal Markov policy changes with time") {
    // V_1(0) = 0.9 (risky). V_0(0) = max(safe: 0.5*1 + 0.5*0.9 = 0.95, risky: 0.9) = 0.95.
    auto sup = solve(ReachAvoidProblem::reach(k, states(3, {1}), 2, Direction::Sup));
    CHECK(sup.value(0, 0) == Approx(0.95));
    CHECK(sup.value(1, 0) == Approx(0.9));
    CHECK(sup.value(0, 1) == 1.0);
    CHECK(sup.value(0, 2) == 0.0);
    CHECK(sup.policy(0, 0) == 0);
    CHECK(sup.policy(1, 0) == 1);
    // inf: V_1(0) = 0.5, V_0(0) = min(0.5 + 0.5*0.5 = 0.75, 0.9) = 0.75 (safe).
    auto inf = solve(ReachAvoidProblem::reach(k, states(3, {1}), 2, Direction::Inf));
    CHECK(inf.value(0, 0) == Approx(0.75));
    CHECK(inf.policy(0, 0) == 0);
  }
  SECTION("N = 0: V_0 = p_K") {
    auto r = solve(ReachAvoidProblem::reach(k, states(3, {1}), 0, Direction::Sup));
    CHECK(r.value(0, 0) == 0.0);
    CHECK(r.value(0, 1) == 1.0);
    CHECK(r.policy.data().empty());
  }
}

TEST_CASE("Reach-avoid on a corridor with a cliff", "[solve][hand]") {
  // States 0 = cliff (avoid), 1, 2, 3 = goal. Action 0 "go": 1 -> 2 (0.7) or 0 (0.3);
  // 2 -> 3 (0.7) or 1 (0.3). Action 1 "wait": stay. 0 and 3 loop.
  KernelBuilder b(4, 2);
  b.add(0, 0, 0, 1);
  b.add(1, 0, 2, 0.7);
  b.add(1, 0, 0, 0.3);
  b.add(1, 1, 1, 1);
  b.add(2, 0, 3, 0.7);
  b.add(2, 0, 1, 0.3);
  b.add(2, 1, 2, 1);
  b.add(3, 0, 3, 1);
  auto k = std::make_shared<const TransitionKernel>(b.build());
  ReachAvoidProblem sup(k, states(4, {3}), states(4, {1, 2, 3}), 2, Direction::Sup);
  auto r = solve(sup);
  // V_1(2) = max(go 0.7, wait 0) = 0.7; V_1(1) = max(go 0.7*V_2(2) = 0, wait 0) = 0, tie -> go.
  // V_0(1) = max(go 0.7*0.7 + 0.3*0 = 0.49, wait V_1(1) = 0) = 0.49.
  // V_0(2) = max(go 0.7 + 0.3*V_1(1) = 0.7, wait V_1(2) = 0.7) = 0.7, tie -> go (lowest id).
  CHECK(r.value(1, 2) == Approx(0.7));
  CHECK(r.value(0, 1) == Approx(0.49));
  CHECK(r.value(0, 2) == Approx(0.7));
  CHECK(r.value(0, 0) == 0.0);
  CHECK(r.value(0, 3) == 1.0);
  CHECK(r.policy(1, 1) == 0);
  CHECK(r.policy(0, 2) == 0);
  // inf: V_1(2) = min(0.7, 0) = 0 (wait); V_0(1) = min(go 0, wait 0) = 0, tie -> go.
  auto inf = solve(ReachAvoidProblem(k, states(4, {3}), states(4, {1, 2, 3}), 2, Direction::Inf));
  CHECK(inf.value(1, 2) == 0.0);
  CHECK(inf.policy(1, 2) == 1);
  CHECK(inf.value(0, 1) == 0.0);
  CHECK(inf.policy(0, 1) == 0);
}

TEST_CASE("Random sets with time-varying covering functions", "[solve][hand][random-sets]") {
  // Two states that swap deterministically. p_K: k=0 (0, 0.5), k=1 (0.2, 0.4), k=2 (0.3, 0.3);
  // p_K' = (0.9, 0.8) at every step. N = 2.
  KernelBuilder b(2, 1);
  b.add(0, 0, 1, 1);
  b.add(1, 0, 0, 1);
  auto k = std::make_shared<const TransitionKernel>(b.build());
  auto target = CoveringSequence::time_indexed({CoveringFunction::dense({0, 0.5}),
                                                CoveringFunction::dense({0.2, 0.4}),
                                                CoveringFunction::dense({0.3, 0.3})});
  auto safe = CoveringSequence::constant(CoveringFunction::dense({0.9, 0.8}));
  auto r = solve(ReachAvoidProblem(k, target, safe, 2, Direction::Sup));
  // V_2 = (0.3, 0.3); V_1(0) = 0.2 + 0.7*0.3 = 0.41; V_1(1) = 0.4 + 0.4*0.3 = 0.52;
  // V_0(0) = 0 + 0.9*0.52 = 0.468; V_0(1) = 0.5 + 0.3*0.41 = 0.623.
  CHECK(r.value(2, 0) == Approx(0.3));
  CHECK(r.value(1, 0) == Approx(0.41));
  CHECK(r.value(1, 1) == Approx(0.52));
  CHECK(r.value(0, 0) == Approx(0.468));
  CHECK(r.value(0, 1) == Approx(0.623));
}

TEST_CASE("Safety counts leaving the domain as failure", "[solve][hand][safety]") {
  // States 0, 1 safe, 2 unsafe. State 0: action a stays w.p. 0.9 and leaves the domain w.p. 0.1;
  // action b goes to 1 or 2, 1/2 each. State 1: a stays, b goes to 0. State 2 loops.
  KernelBuilder b(3, 2);
  b.add(0, 0, 0, 0.9);
  b.add(0, 1, 1, 0.5);
  b.add(0, 1, 2, 0.5);
  b.add(1, 0, 1, 1);
  b.add(1, 1, 0, 1);
  b.add(2, 0, 2, 1);
  auto k = std::make_shared<const TransitionKernel>(b.build());
  auto S = states(3, {0, 1});
  // max: V_2 = (1, 1, 0); V_1(0) = max(0.9, 0.5) = 0.9, V_1(1) = max(1, 1) = 1 (tie -> a);
  // V_0(0) = max(0.9*0.9 = 0.81, 0.5*1 + 0.5*0 = 0.5) = 0.81, V_0(1) = max(1, 0.9) = 1.
  auto sup = solve(ReachAvoidProblem::safety(k, S, 2, Direction::Sup));
  CHECK(sup.value(1, 0) == Approx(0.9));
  CHECK(sup.value(0, 0) == Approx(0.81));
  CHECK(sup.value(0, 1) == Approx(1.0));
  CHECK(sup.value(0, 2) == 0.0);
  CHECK(sup.policy(0, 0) == 0);
  CHECK(sup.policy(1, 1) == 0);
  CHECK(sup.diagnostics.kernel_deficit.max_row_deficit == Approx(0.1));
  // min: V_1(0) = min(0.9, 0.5) = 0.5 (b); V_0(0) = min(0.9*0.5, 0.5) = 0.45 (a);
  // V_0(1) = min(1, V_1(0) = 0.5) = 0.5 (b).
  auto inf = solve(ReachAvoidProblem::safety(k, S, 2, Direction::Inf));
  CHECK(inf.value(1, 0) == Approx(0.5));
  CHECK(inf.value(0, 0) == Approx(0.45));
  CHECK(inf.value(0, 1) == Approx(0.5));
  CHECK(inf.policy(0, 0) == 0);
  CHECK(inf.policy(0, 1) == 1);
}

TEST_CASE("Safety with a random safe set", "[solve][hand][safety][random-sets]") {
  // One state looping forever; p_S = 0.9 at every step: P(safe at k = 0..N) = 0.9^(N+1).
  KernelBuilder b(1, 1);
  b.add(0, 0, 0, 1);
  auto k = std::make_shared<const TransitionKernel>(b.build());
  auto S = CoveringSequence::constant(CoveringFunction::constant(1, 0.9));
  auto r = solve(ReachAvoidProblem::safety(k, S, 4, Direction::Sup));
  CHECK(r.value(0, 0) == Approx(std::pow(0.9, 5)).epsilon(1e-14));
}

TEST_CASE("Solver settings: only V_0, no policy", "[solve]") {
  auto k = gamble_kernel();
  SolverSettings s;
  s.stored_values = StoredValues::FirstStage;
  s.store_policy = false;
  auto full = solve(ReachAvoidProblem::reach(k, states(3, {1}), 5, Direction::Sup));
  auto lean = solve(ReachAvoidProblem::reach(k, states(3, {1}), 5, Direction::Sup), s);
  CHECK(lean.value.num_stored_stages() == 1);
  CHECK(lean.policy.data().empty());
  for (Index x = 0; x < 3; ++x)
    CHECK(lean.value(0, x) == full.value(0, x));
  CHECK_THROWS_WITH(lean.value.stage(1), Contains("stage 1 was not stored"));
  // Per-stage times are kept with the stages only: N doubles would be as large as the values
  // themselves when only V_0 is kept (10^8 stages: +760 MiB).
  CHECK(lean.timings.stage_seconds.empty());
  CHECK(full.timings.stage_seconds.size() == 6);
}

TEST_CASE("A progress observer can cancel a solve", "[solve]") {
  auto k = gamble_kernel();
  Index calls = 0;
  auto r = BackwardRecursion{}.solve(ReachAvoidProblem::reach(k, states(3, {1}), 5, Direction::Sup),
                                     {}, [&](const StageProgress& p) {
                                       ++calls;
                                       return p.stage > 3;  // stop after computing V_3
                                     });
  CHECK(r.status == SolveStatus::Cancelled);
  CHECK(calls == 2);
}

TEST_CASE("Problems reject inconsistent inputs", "[problem][errors]") {
  auto k = gamble_kernel();
  CHECK_THROWS_WITH(ReachAvoidProblem::reach(k, states(3, {1}), -1, Direction::Sup),
                    Contains("horizon must be >= 0, got -1"));
  CHECK_THROWS_WITH(ReachAvoidProblem::reach(k, states(4, {1}), 2, Direction::Sup),
                    Contains("over 4 states, the kernel has 3"));
  CHECK_THROWS_WITH(ReachAvoidProblem(k, states(3, {1, 2}), states(3, {0, 1}), 2, Direction::Sup),
                    Contains("target is not inside the safe set at step 0, state 2"));
  auto two_steps =
      CoveringSequence::time_indexed({CoveringFunction::empty(3), CoveringFunction::everything(3)});
  CHECK_THROWS_WITH(ReachAvoidProblem::reach(k, two_steps, 3, Direction::Sup),
                    Contains("given for 2 steps, expected horizon + 1 = 4"));
  // A random target above the safe set at one step only.
  auto target = CoveringSequence::time_indexed(
      {CoveringFunction::dense({0.1, 0.2, 0.3}), CoveringFunction::dense({0.1, 0.6, 0.3})});
  auto safe = CoveringSequence::constant(CoveringFunction::dense({0.5, 0.5, 0.5}));
  CHECK_THROWS_WITH(ReachAvoidProblem(k, target, safe, 1, Direction::Sup),
                    Contains("step 1, state 1: p_K = 0.6 > p_K' = 0.5"));
}

TEST_CASE("Policy evaluation rejects disabled actions and wrong shapes", "[solve][errors]") {
  auto k = gamble_kernel();
  auto p = ReachAvoidProblem::reach(k, states(3, {1}), 2, Direction::Sup);
  Policy mu(3, 2);
  mu(1, 2) = 1;  // state 2 has only action 0
  CHECK_THROWS_WITH(evaluate_policy(p, mu),
                    Contains("mu_1(2) = action 1 is not enabled in state 2"));
  CHECK_THROWS_WITH(evaluate_policy(p, Policy(3, 1)), Contains("expected (N, #states) = (2, 3)"));
}

TEST_CASE("Solver settings round-trip through JSON", "[solve]") {
  SolverSettings s;
  s.stored_values = StoredValues::FirstStage;
  s.threads = 2;
  nlohmann::json j = s;
  CHECK(j["values"] == "first_stage");
  auto back = j.get<SolverSettings>();
  CHECK_FALSE(back.store_all_values());
  CHECK(back.store_policy);
  CHECK(back.threads == 2);
  CHECK_THROWS_WITH(nlohmann::json({{"thread", 2}}).get<SolverSettings>(),
                    Contains("unknown solver setting 'thread'"));
  // The same ranges as the spec's parameter tables (SolverSettings::visit).
  CHECK_THROWS_WITH(nlohmann::json({{"threads", 5000}}).get<SolverSettings>(),
                    Contains("solver setting 'threads': expected a value in [0, 1024]"));
  CHECK_THROWS_WITH(nlohmann::json({{"values", "all"}, {"policy", 1}}).get<SolverSettings>(),
                    Contains("solver setting 'policy': expected a boolean"));
}
