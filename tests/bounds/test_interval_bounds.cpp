// SPDX-License-Identifier: Apache-2.0
// The interval abstraction's bounds (bounds/interval_bounds.h):
//   * a 1-D problem whose bounds are computed by hand (the comments give the arithmetic);
//   * the grid value lies between the bounds at every state of every grid example (the grid's
//     centre distributions and covering values are members of the interval sets);
//   * the product form is the plain interval MDP in 1-D and never wider in 2-D and 3-D;
//   * dropping small intervals (truncation) only widens the bounds;
//   * unbounded horizons: interval iteration's bounds hold the finite-horizon bounds' limit;
//   * what cannot be bounded is refused.
// Soundness against the continuous system (Monte Carlo) is in test_bounds_soundness.cpp.
#include <catch2/catch.hpp>

#include <algorithm>
#include <random>

#include "../support/load.h"
#include "reach/bounds/interval_abstraction.h"
#include "reach/bounds/interval_bounds.h"
#include "reach/model/grid_covering.h"
#include "reach/solve/backward_recursion.h"

using namespace reach;

namespace {

// x in [0, 3): three cells of width 1, absorbing; x' = x + u + w, w ~ U[-0.5, 0.5], u in {0, 1};
// reach the target box [2, 3] (cell 2) within N steps.
GridModel hand_model() {
  Grid grid({Axis::cells("x", 0.0, 3.0, 3)});
  auto f = std::make_shared<AffineDynamics>(
      Eigen::MatrixXd::Identity(1, 1), Eigen::MatrixXd::Identity(1, 1), Eigen::VectorXd::Zero(1));
  UniformNoise noise{Eigen::VectorXd::Constant(1, -0.5), Eigen::VectorXd::Constant(1, 0.5)};
  return GridModel{grid,
                   {Boundary::Absorb},
                   {ModeModel{"m", f, noise}},
                   ActionSpace::grid({InputAxis{"u", 0, 1, 2}}),
                   {},
                   0.0};
}

SolveResult solve_bounds(const GridModel& model, const StateSet& target, Index N,
                         BoundsAbstraction form = BoundsAbstraction::Product) {
  auto kernel = build_grid_kernel(model).kernel;
  auto problem = make_problem(kernel, Objective::Reach, covering_on_grid(target, model, N),
                              std::nullopt, N, Direction::Sup);
  BoundsOptions o;
  o.abstraction = form;
  auto b = make_bounding_problems(model, target, *make_everything(), Objective::Reach, N,
                                  Direction::Sup, o);
  return IntervalBoundsSolver().solve(problem.with_bounds(b), SolverSettings{});
}

// Bounds, grid value and certified policy of a spec solved with the interval_bounds solver.
SolveResult solve_spec(nlohmann::json j, const std::string& name, LoadedProblem* out = nullptr) {
  j["solver"] = {{"type", "interval_bounds"}};
  LoadedProblem p = test::load_json(j, name);
  SolveResult r = solve(p);
  if (out) *out = std::move(p);
  return r;
}

nlohmann::json example(const std::string& path) {
  return nlohmann::json::parse(test::read_text(test::source_path("examples/" + path)));
}

}  // namespace

TEST_CASE("1-D bounds computed by hand", "[bounds]") {
  const GridModel model = hand_model();
  const auto target = make_box({0}, {2.0}, {3.0});
  // The factors by hand: from cell [c, c+1] under u the means are [c + u, c + 1 + u], and
  // P(cell j | m) = |[m - 0.5, m + 0.5] ∩ [j, j + 1)|, a trapezoid in m peaking (1) at m = j + 0.5.
  //   cell 0, u = 1: m in [1, 2]: cell 0 [0, 0.5], cell 1 [0.5, 1] (peak at 1.5), cell 2 [0, 0.5]
  //   cell 0, u = 0: m in [0, 1]: cell 0 [0.5, 1], cell 1 [0, 0.5], out [0, 0.5]
  //   cell 1, u = 1: m in [2, 3]: cell 1 [0, 0.5], cell 2 [0.5, 1] (peak at 2.5), out [0, 0.5]
  //   cell 1, u = 0: m in [1, 2]: as cell 0 under u = 1
  // N = 1: V_1 = p_K = (0, 0, 1) both ways, V_0(x) = max_u {min, max} of P(cell 2):
  //   lower (0, 0.5, 1), upper (0.5, 1, 1).
  // N = 2, cell 0 under u = 1: lower: lows (0, 0.5, 0) give 0.5 * 0.5 = 0.25, the 0.5 left goes
  //   to the lowest value, cell 0 (V = 0): 0.25. upper: V_1 = (0.5, 1, 1): 0.5 * 1 from the lows,
  //   the 0.5 left to the highest value (1): 1. Under u = 0: lower puts the free 0.5 on leaving
  //   the grid: 0.5 * V_1(0) = 0; so V_0(0) in [0.25, 1].
  const SolveResult one = solve_bounds(model, *target, 1);
  const auto lo1 = one.bounds->lower.stage(0), hi1 = one.bounds->upper.stage(0);
  const double tol = 1e-12;  // the outward margins (about 1e-14)
  CHECK(lo1[0] == Approx(0).margin(tol));
  CHECK(lo1[1] == Approx(0.5).margin(tol));
  CHECK(lo1[2] == 1);
  CHECK(hi1[0] == Approx(0.5).margin(tol));
  CHECK(hi1[1] == Approx(1).margin(tol));
  CHECK(one.policy(0, 1) == 1);  // u = 1 certifies 0.5 from cell 1
  const SolveResult two = solve_bounds(model, *target, 2);
  CHECK(two.bounds->lower.stage(0)[0] == Approx(0.25).margin(tol));
  CHECK(two.bounds->upper.stage(0)[0] == Approx(1).margin(tol));
  CHECK(two.policy(0, 0) == 1);
  // The margins only ever widen: lower <= the hand value <= upper.
  CHECK(two.bounds->lower.stage(0)[0] <= 0.25);
  CHECK(lo1[1] <= 0.5);
  CHECK(hi1[0] >= 0.5);
}

TEST_CASE("The grid value lies between the bounds at every state of the grid examples",
          "[bounds]") {
  for (const char* path :
       {"grid/double_integrator.json", "grid/thermostat.json", "grid/moving_obstacle.json",
        "grid/pendulum.json", "arch/integrator_chain_2.json", "arch/bas4d_sigma_std.json"}) {
    INFO(path);
    LoadedProblem p;
    const SolveResult r = solve_spec(example(path), path, &p);
    const Index N = p.built.horizon;
    // The grid drops entries below its truncation (counted as failure), which may take it below
    // the lower bound by at most N times the mass a row drops.
    const double dropped = static_cast<double>(N) * p.built.kernel_report.max_row_dropped + 1e-12;
    const auto v = r.value.stage(0), lo = r.bounds->lower.stage(0), hi = r.bounds->upper.stage(0);
    for (std::size_t x = 0; x < v.size(); ++x) {
      INFO("state " << x << ": grid " << v[x] << ", bounds [" << lo[x] << ", " << hi[x] << "]");
      REQUIRE(lo[x] <= v[x] + dropped);
      REQUIRE(v[x] <= hi[x] + 1e-12);
    }
  }
}

TEST_CASE("The product form equals the plain interval MDP in 1-D and is never wider beyond",
          "[bounds]") {
  auto compare = [](nlohmann::json j, const std::string& name, bool equal) {
    INFO(name);
    nlohmann::json plain = j;
    plain["solver"] = {{"type", "interval_bounds"}, {"abstraction", "plain"}};
    const SolveResult p = solve(test::load_json(plain, name));
    const SolveResult f = solve_spec(j, name);
    const auto flo = f.bounds->lower.stage(0), fhi = f.bounds->upper.stage(0);
    const auto plo = p.bounds->lower.stage(0), phi = p.bounds->upper.stage(0);
    // Both widen for rounding by margins below 1e-13; beyond that the product form's set of
    // distributions lies inside the plain one's (docs/bounds.md).
    const double tol = 1e-12;
    Index tighter = 0;
    for (std::size_t x = 0; x < flo.size(); ++x) {
      INFO("state " << x << ": product [" << flo[x] << ", " << fhi[x] << "], plain [" << plo[x]
                    << ", " << phi[x] << "]");
      REQUIRE(flo[x] >= plo[x] - tol);
      REQUIRE(fhi[x] <= phi[x] + tol);
      if (equal) {
        REQUIRE(flo[x] == Approx(plo[x]).margin(tol));
        REQUIRE(fhi[x] == Approx(phi[x]).margin(tol));
      }
      tighter += flo[x] > plo[x] + 1e-6 || fhi[x] < phi[x] - 1e-6;
    }
    return tighter;
  };
  // 1-D, one mode: the same interval set.
  nlohmann::json one = example("grid/thermostat.json");
  const nlohmann::json off = one["model"]["dynamics"]["off"];
  one["model"].erase("modes");
  one["model"].erase("switching");
  one["model"]["dynamics"] = off;
  one["model"]["inputs"] =
      nlohmann::json::parse(R"({"axes": [{"name": "s", "lo": -0.5, "hi": 0.5, "points": 3}]})");
  one["model"]["dynamics"]["B"] = nlohmann::json::parse("[[1.0]]");
  one["model"]["state"][0]["cells"] = 40;
  one["objective"]["horizon"] = 8;
  one["report"] = nlohmann::json::parse(R"({"initial_states": [[20.0]]})");
  compare(one, "1-D", true);
  // 2-D: the double integrator, coarse; 3-D: a chain of integrators.
  nlohmann::json two = example("grid/double_integrator.json");
  for (auto& a : two["model"]["state"])
    a["cells"] = 16;
  two["objective"]["horizon"] = 5;
  CHECK(compare(two, "2-D", false) > 0);  // strictly tighter somewhere
  nlohmann::json three = example("arch/integrator_chain_3.json");
  for (auto& a : three["model"]["state"])
    a["cells"] = 9;
  three["objective"]["horizon"] = 3;
  CHECK(compare(three, "3-D", false) > 0);
  // Modes: the switching probabilities are one more axis of the product.
  nlohmann::json modes = example("grid/thermostat.json");
  modes["model"]["state"][0]["cells"] = 30;
  modes["objective"]["horizon"] = 6;
  compare(modes, "thermostat", false);
}

TEST_CASE("Dropping small intervals only widens the bounds", "[bounds]") {
  nlohmann::json j = example("grid/double_integrator.json");
  for (auto& a : j["model"]["state"])
    a["cells"] = 24;
  j["objective"]["horizon"] = 6;
  j["model"]["truncation"] = 0;
  const SolveResult dense = solve_spec(j, "dense");
  j["model"]["truncation"] = 1e-4;
  const SolveResult dropped = solve_spec(j, "truncated");
  const auto dl = dense.bounds->lower.stage(0), du = dense.bounds->upper.stage(0);
  const auto tl = dropped.bounds->lower.stage(0), tu = dropped.bounds->upper.stage(0);
  Index wider = 0;
  for (std::size_t x = 0; x < dl.size(); ++x) {
    INFO("state " << x);
    REQUIRE(dl[x] >= tl[x] - 1e-12);
    REQUIRE(du[x] <= tu[x] + 1e-12);
    wider += tu[x] - tl[x] > du[x] - dl[x] + 1e-9;
  }
  CHECK(wider > 0);
  CHECK(dropped.bounds->largest_rest > dense.bounds->largest_rest);
}

TEST_CASE("Unbounded horizons: interval iteration's bounds enclose the grid value",
          "[bounds][unbounded]") {
  // A 1-D walk to a target with a drift, leaving the grid is failure: values are between 0 and
  // 1 and the grid (solved by interval iteration) lies between the bounds; the bounds hold the
  // bounds of every finite horizon from below (lower) since finite-horizon reach values
  // increase to the unbounded one.
  nlohmann::json j = {
      {"name", "walk"},
      {"model",
       {{"type", "grid"},
        {"state", {{{"name", "x"}, {"lo", 0}, {"hi", 1}, {"cells", 40}}}},
        {"inputs", {{"axes", {{{"name", "u"}, {"lo", -0.05}, {"hi", 0.05}, {"points", 3}}}}}},
        {"dynamics",
         {{"type", "affine"},
          {"A", {{1}}},
          {"B", {{1}}},
          {"noise", {{"type", "gaussian"}, {"sigma", {0.04}}}}}}}},
      {"objective",
       {{"type", "reach"},
        {"optimize", "max"},
        {"horizon", "unbounded"},
        {"target", {{"type", "box"}, {"bounds", {{"x", {0.8, 1.0}}}}}}}},
      {"solver", {{"type", "interval_bounds"}, {"precision", 1e-9}}}};
  const SolveResult r = solve(test::load_json(j, "walk"));
  REQUIRE(r.bounds);
  CHECK(r.bounds->iterations > 1);
  const auto v = r.value.stage(0), lo = r.bounds->lower.stage(0), hi = r.bounds->upper.stage(0);
  for (std::size_t x = 0; x < v.size(); ++x) {
    REQUIRE(lo[x] <= v[x] + 1e-6);
    REQUIRE(v[x] <= hi[x] + 1e-6);
  }
  j["objective"]["horizon"] = 30;
  j["solver"] = {{"type", "interval_bounds"}};
  const SolveResult finite = solve(test::load_json(j, "walk30"));
  for (std::size_t x = 0; x < v.size(); ++x)
    REQUIRE(finite.bounds->lower.stage(0)[x] <= lo[x] + 1e-9);
}

TEST_CASE("Bounds are refused where they cannot be sound", "[bounds]") {
  // A set with a sampled covering function (no sound range over a cell): refused by the builder
  // (tests/spec_errors/bounds_*.json) and by the C++ entry point.
  const GridModel model = hand_model();
  const auto sampled = make_random_ball(0, {0}, RandomCenter{{{1.5}}, {0.2}}, 0.5, 100);
  REQUIRE_THROWS_AS(make_bounding_problems(model, *sampled, *make_everything(), Objective::Reach, 2,
                                           Direction::Sup),
                    UnsupportedError);
  // Dynamics that cannot bound themselves (a plugin's without Dynamics::bounds).
  struct Opaque final : Dynamics {
    void apply(const Real* x, const Real*, Real* out) const override { out[0] = x[0]; }
    Index state_dimension() const override { return 1; }
    Index input_dimension() const override { return 1; }
    std::unique_ptr<Dynamics> clone() const override { return std::make_unique<Opaque>(); }
  };
  GridModel opaque = model;
  opaque.modes[0].dynamics = std::make_shared<Opaque>();
  REQUIRE_THAT(IntervalAbstraction::explain_unsupported(opaque),
               Catch::Contains("cannot bound themselves"));
  // A solve without bounds attached.
  auto kernel = build_grid_kernel(model).kernel;
  auto plain = make_problem(kernel, Objective::Reach,
                            covering_on_grid(*make_box({0}, {2.0}, {3.0}), model, 2), std::nullopt,
                            2, Direction::Sup);
  REQUIRE_THROWS_WITH(IntervalBoundsSolver().solve(plain, {}),
                      Catch::Contains("carries no interval abstraction"));
}

TEST_CASE(
    "Dynamics bound themselves over boxes: affine exactly, expressions by intervals or "
    "declared Lipschitz constants",
    "[bounds]") {
  // Reference: f at random points of random boxes, and the corners (where an affine map attains
  // its extremes), must lie within the bounds; the affine bound is tight (within 1e-12).
  const AffineDynamics affine((Eigen::Matrix2d() << 1, 0.2, -0.3, 0.9).finished(),
                              (Eigen::MatrixXd(2, 1) << 0.02, 0.2).finished(),
                              Eigen::Vector2d(0.1, -0.05));
  const ExpressionDynamics intervals({"th + 0.1*om", "om + 0.1*(-9.81*sin(th) - 0.5*om + u)"},
                                     {"th", "om"}, {"u"});
  // Gradients (1, 0.1) and (-0.981 cos th, 0.95): |.|_2 <= 1.005 and 1.3656.
  const ExpressionDynamics lipschitz({"th + 0.1*om", "om + 0.1*(-9.81*sin(th) - 0.5*om + u)"},
                                     {"th", "om"}, {"u"}, {1.005, 1.3657});
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> where(-3, 3), width(0, 0.5), t(0, 1);
  for (const Dynamics* f :
       {static_cast<const Dynamics*>(&affine), static_cast<const Dynamics*>(&intervals),
        static_cast<const Dynamics*>(&lipschitz)}) {
    for (int box = 0; box < 200; ++box) {
      const double lo[2] = {where(rng), where(rng)};
      const double hi[2] = {lo[0] + width(rng), lo[1] + width(rng)};
      const double u[1] = {where(rng)};
      double blo[2], bhi[2];
      REQUIRE(f->bounds(lo, hi, u, blo, bhi));
      double seen_lo[2] = {1e300, 1e300}, seen_hi[2] = {-1e300, -1e300};
      for (int s = 0; s < 60; ++s) {
        const double x[2] = {s < 4 ? (s & 1 ? hi[0] : lo[0]) : lo[0] + t(rng) * (hi[0] - lo[0]),
                             s < 4 ? (s & 2 ? hi[1] : lo[1]) : lo[1] + t(rng) * (hi[1] - lo[1])};
        double y[2];
        f->apply(x, u, y);
        for (int i = 0; i < 2; ++i) {
          REQUIRE(y[i] >= blo[i]);
          REQUIRE(y[i] <= bhi[i]);
          seen_lo[i] = std::min(seen_lo[i], y[i]);
          seen_hi[i] = std::max(seen_hi[i], y[i]);
        }
      }
      if (f == &affine)
        for (int i = 0; i < 2; ++i) {
          REQUIRE(blo[i] >= seen_lo[i] - 1e-12);
          REQUIRE(bhi[i] <= seen_hi[i] + 1e-12);
        }
    }
  }
  REQUIRE_THROWS_AS(ExpressionDynamics({"x"}, {"x"}, {}, {-1.0}), ModelError);
}

TEST_CASE("A bounds solve with declared Lipschitz constants encloses the grid value", "[bounds]") {
  nlohmann::json j = example("grid/pendulum.json");
  for (auto& a : j["model"]["state"])
    a["cells"] = 24;
  j["objective"]["horizon"] = 5;
  const SolveResult by_intervals = solve_spec(j, "intervals");
  j["model"]["dynamics"]["lipschitz"] = {{"theta", 1.005}, {"omega", 1.3657}};
  const SolveResult by_lipschitz = solve_spec(j, "lipschitz");
  const auto v = by_lipschitz.value.stage(0);
  for (std::size_t x = 0; x < v.size(); ++x) {
    REQUIRE(by_lipschitz.bounds->lower.stage(0)[x] <= v[x] + 1e-9);
    REQUIRE(v[x] <= by_lipschitz.bounds->upper.stage(0)[x] + 1e-12);
  }
  // The grid itself does not change with the declaration.
  REQUIRE(std::equal(v.begin(), v.end(), by_intervals.value.stage(0).begin()));
  j["model"]["dynamics"]["lipschitz"] = {{"theta", 1.0}};
  REQUIRE_THROWS_WITH(solve_spec(j, "missing"), Catch::Contains("missing the Lipschitz constant"));
}

TEST_CASE("1-D discrete noise has bounds that enclose the grid value", "[bounds][regression]") {
  // Issue 30: the memory estimate asked separable_support for the support of discrete noise,
  // which it does not know: "std::get: wrong index for variant", exit 1, where `check` said
  // valid. x' = x + w, w in {0, 0.05} with probability 1/2 each, on 20 cells of width 0.05:
  // each point moves at most one cell per step.
  nlohmann::json j = nlohmann::json::parse(R"({
    "model": {"type": "grid", "state": [{"name": "x", "lo": 0, "hi": 1, "cells": 20}],
              "dynamics": {"type": "affine", "A": [[1]],
                           "noise": {"type": "discrete", "points": [[0.0], [0.05]],
                                     "probabilities": [0.5, 0.5]}}},
    "objective": {"type": "safety", "optimize": "max", "horizon": 2,
                  "safe": {"type": "box", "bounds": {"x": [0, 0.6]}}}})");
  LoadedProblem p;
  const SolveResult r = solve_spec(j, "discrete_noise", &p);
  const auto v = r.value.stage(0), lo = r.bounds->lower.stage(0), hi = r.bounds->upper.stage(0);
  for (std::size_t x = 0; x < v.size(); ++x) {
    INFO("state " << x << ": grid " << v[x] << ", bounds [" << lo[x] << ", " << hi[x] << "]");
    CHECK(lo[x] <= v[x] + 1e-12);
    CHECK(v[x] <= hi[x] + 1e-12);
  }
  // By hand: from [0, 0.05) two steps reach at most 0.15 < 0.6, surely safe (true value 1);
  // from [0.9, 0.95) the state is unsafe at once (value 0). The lower bound is loose (0 at cell
  // 0): each point's image of a closed cell, rounded outward, meets two cells or the outside.
  CHECK(hi[0] == Approx(1).margin(1e-12));
  CHECK(lo[18] == Approx(0).margin(1e-12));
  CHECK(hi[18] == Approx(0).margin(1e-12));
}
