// SPDX-License-Identifier: Apache-2.0
// Properties that must hold on every model, checked on seeded random models.
#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <functional>

#include "../support/random_models.h"
#include "reach/solve/backward_recursion.h"

using namespace reach;
using reach::test::random_kernel;
using reach::test::random_pair;

namespace {

struct Case {
  std::shared_ptr<const TransitionKernel> kernel;
  CoveringSequence target, safe;
  Index horizon;
};

Case random_case(std::uint64_t seed, bool stochastic = true, Index max_horizon = 8) {
  std::mt19937_64 g(seed);
  test::RandomModelOptions o;
  o.stochastic = stochastic;
  auto k = random_kernel(g, o);
  auto [t, s] = random_pair(g, k->num_states());
  Index N = std::uniform_int_distribution<Index>(0, max_horizon)(g);
  return {k, CoveringSequence::constant(std::move(t)), CoveringSequence::constant(std::move(s)), N};
}

}  // namespace

namespace {

// An evaluation of a Markov policy written from the paper's formulas with dense matrices,
// sharing no code with the solver: P_mu[k](x, y) = Q(y | x, mu_k(x)), then
//   reach-avoid  V_N = p_K[N],  V_k = p_K[k] + (p_K'[k] - p_K[k]) .* (P_mu[k] V_{k+1})   (eq. (4))
//   safety       V_N = p_S[N],  V_k = p_S[k] .* (P_mu[k] V_{k+1})
// Returns V_0..V_N as the columns of a matrix.
Eigen::MatrixXd dense_policy_values(const ReachAvoidProblem& p, const Policy& mu) {
  const Index n = p.num_states(), N = p.horizon();
  const TransitionKernel& q = *p.explicit_kernel();
  auto vec = [&](const CoveringSequence& s, Index k) {
    Eigen::VectorXd v(n);
    for (Index x = 0; x < n; ++x)
      v(x) = s.at(k)[x];
    return v;
  };
  const bool safety = p.objective() == Objective::Safety;
  Eigen::MatrixXd V(n, N + 1);
  V.col(N) = safety ? vec(p.safe(), N) : vec(p.target(), N);
  for (Index k = N - 1; k >= 0; --k) {
    Eigen::MatrixXd P = Eigen::MatrixXd::Zero(n, n);
    for (Index x = 0; x < n; ++x)
      for (Index r = q.group_begin(x); r < q.group_end(x); ++r)
        if (q.row_action(r) == mu(k, x))
          for (Index e = q.row_begin(r); e < q.row_end(r); ++e)
            P(x, q.columns()[static_cast<std::size_t>(e)]) +=
                q.values()[static_cast<std::size_t>(e)];
    const Eigen::VectorXd next = P * V.col(k + 1);
    if (safety)
      V.col(k) = vec(p.safe(), k).cwiseProduct(next);
    else
      V.col(k) = vec(p.target(), k) + (vec(p.safe(), k) - vec(p.target(), k)).cwiseProduct(next);
  }
  return V;
}

}  // namespace

TEST_CASE("V_k lies in [0, 1] and sup >= inf", "[solve][property]") {
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    auto c = random_case(seed, seed % 2 == 0);
    auto sup = solve(ReachAvoidProblem(c.kernel, c.target, c.safe, c.horizon, Direction::Sup));
    auto inf = solve(ReachAvoidProblem(c.kernel, c.target, c.safe, c.horizon, Direction::Inf));
    for (Index k = 0; k <= c.horizon; ++k)
      for (Index x = 0; x < c.kernel->num_states(); ++x) {
        INFO("seed " << seed << " k " << k << " x " << x);
        REQUIRE(sup.value(k, x) >= 0.0);
        REQUIRE(sup.value(k, x) <= 1.0);
        REQUIRE(inf.value(k, x) >= 0.0);
        REQUIRE(sup.value(k, x) >= inf.value(k, x));
      }
  }
}

TEST_CASE("Reach-avoid values grow with the horizon", "[solve][property]") {
  // With constant sets, every path that succeeds within N steps succeeds within N + 1.
  for (std::uint64_t seed = 100; seed < 130; ++seed) {
    auto c = random_case(seed, seed % 3 != 0, 6);
    for (auto dir : {Direction::Sup, Direction::Inf}) {
      Real previous = -1;
      for (Index N = 0; N <= 6; ++N) {
        auto r = solve(ReachAvoidProblem(c.kernel, c.target, c.safe, N, dir));
        Real v = r.value(0, 0);
        INFO("seed " << seed << " N " << N);
        REQUIRE(v >= previous - 1e-15);
        previous = v;
      }
    }
  }
}

TEST_CASE("Evaluating the returned policy reproduces V (Lemma 3)", "[solve][property]") {
  for (std::uint64_t seed = 200; seed < 240; ++seed) {
    auto c = random_case(seed, seed % 2 == 0);
    for (auto dir : {Direction::Sup, Direction::Inf}) {
      for (bool safety : {false, true}) {
        auto p = safety ? ReachAvoidProblem::safety(c.kernel, c.safe, c.horizon, dir)
                        : ReachAvoidProblem(c.kernel, c.target, c.safe, c.horizon, dir);
        auto r = solve(p);
        auto v = evaluate_policy(p, r.policy);
        // and independently of the library's sweep, with dense matrices
        const Eigen::MatrixXd dense = dense_policy_values(p, r.policy);
        for (Index k = 0; k <= c.horizon; ++k)
          for (Index x = 0; x < p.num_states(); ++x) {
            INFO("seed " << seed << " k " << k << " x " << x);
            REQUIRE(v(k, x) == Approx(r.value(k, x)).margin(1e-15));
            REQUIRE(dense(x, k) == Approx(r.value(k, x)).margin(1e-13));
          }
      }
    }
  }
}

TEST_CASE("Safety of S equals 1 - opposite-direction reach of the complement",
          "[solve][property]") {
  // Holds when rows are stochastic (docs/theory.md explains why lost mass breaks it).
  for (std::uint64_t seed = 300; seed < 340; ++seed) {
    auto c = random_case(seed, true);
    for (auto dir : {Direction::Sup, Direction::Inf}) {
      auto safety = solve(ReachAvoidProblem::safety(c.kernel, c.safe, c.horizon, dir));
      auto reach =
          solve(ReachAvoidProblem::reach(c.kernel, c.safe.complement(), c.horizon, opposite(dir)));
      for (Index x = 0; x < c.kernel->num_states(); ++x) {
        INFO("seed " << seed << " x " << x);
        REQUIRE(safety.value(0, x) == Approx(1.0 - reach.value(0, x)).margin(1e-12));
      }
    }
  }
}

TEST_CASE("V_0 is the best value over all deterministic Markov policies", "[solve][property]") {
  // Independent method: enumerate every Markov policy of a tiny model, evaluate each with dense
  // matrices (eq. (4), dense_policy_values: no code shared with the solver) and compare the best
  // and worst with the recursion's sup and inf (Theorem 6).
  for (std::uint64_t seed = 400; seed < 420; ++seed) {
    std::mt19937_64 g(seed);
    test::RandomModelOptions o;
    o.min_states = 2;
    o.max_states = 3;
    o.max_actions = 2;
    o.stochastic = seed % 2 == 0;
    auto k = random_kernel(g, o);
    auto [t, s] = random_pair(g, k->num_states());
    const Index n = k->num_states(), N = 2;
    auto target = CoveringSequence::constant(t);
    auto safe = CoveringSequence::constant(s);
    ReachAvoidProblem sup_p(k, target, safe, N, Direction::Sup);
    ReachAvoidProblem inf_p(k, target, safe, N, Direction::Inf);
    auto sup = solve(sup_p);
    auto inf = solve(inf_p);
    std::vector<Real> best(static_cast<std::size_t>(n), 0.0),
        worst(static_cast<std::size_t>(n), 1.0);
    Policy mu(n, N);
    std::function<void(Index)> enumerate = [&](Index slot) {
      if (slot == n * N) {
        const Eigen::MatrixXd v = dense_policy_values(sup_p, mu);
        for (Index x = 0; x < n; ++x) {
          best[static_cast<std::size_t>(x)] = std::max(best[static_cast<std::size_t>(x)], v(x, 0));
          worst[static_cast<std::size_t>(x)] =
              std::min(worst[static_cast<std::size_t>(x)], v(x, 0));
        }
        return;
      }
      Index kk = slot / n, x = slot % n;
      for (Index r = k->group_begin(x); r < k->group_end(x); ++r) {
        mu(kk, x) = k->row_action(r);
        enumerate(slot + 1);
      }
    };
    enumerate(0);
    for (Index x = 0; x < n; ++x) {
      INFO("seed " << seed << " x " << x);
      REQUIRE(sup.value(0, x) == Approx(best[static_cast<std::size_t>(x)]).margin(1e-14));
      REQUIRE(inf.value(0, x) == Approx(worst[static_cast<std::size_t>(x)]).margin(1e-14));
    }
  }
}

TEST_CASE("Results do not depend on the thread count", "[solve][property]") {
  // 20000 states, so that a sweep splits into blocks on every thread.
  std::mt19937_64 g(7);
  test::RandomModelOptions o;
  o.min_states = o.max_states = 20000;
  o.stochastic = false;
  auto k = random_kernel(g, o);
  auto [t, s] = random_pair(g, k->num_states());
  ReachAvoidProblem p(k, CoveringSequence::constant(t), CoveringSequence::constant(s), 8,
                      Direction::Sup);
  SolverSettings one, two;
  two.threads = 2;
  if (sweep_threads(2) == 1)
    WARN("libreach was built without OpenMP: both runs use one thread, nothing is compared");
  auto a = solve(p, one), b = solve(p, two);
  for (std::size_t i = 0; i < a.value.data().size(); ++i)
    REQUIRE(a.value.data()[i] == b.value.data()[i]);
  for (std::size_t i = 0; i < a.policy.data().size(); ++i)
    REQUIRE(a.policy.data()[i] == b.policy.data()[i]);
}
