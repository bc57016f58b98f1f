// SPDX-License-Identifier: Apache-2.0
// Regressions of the hardening issue, one test each, named after the defect it fixed.
#include <catch2/catch.hpp>

#include "../support/load.h"
#include "reach/core/error.h"

using namespace reach;
using Catch::Matchers::Contains;

namespace {

nlohmann::json two_state_spec(nlohmann::json target, nlohmann::json safe) {
  return {{"model",
           {{"type", "explicit"},
            {"states", {"a", "b"}},
            {"actions", {"go"}},
            {"transitions",
             {{{"from", "a"}, {"action", "go"}, {"to", {{"b", 0.5}, {"a", 0.5}}}},
              {{"from", "b"}, {"action", "go"}, {"to", {{"b", 1.0}}}}}}}},
          {"sets", {{"goal", {{"type", "covering"}, {"values", {{"a", 0.1}, {"b", 0.3}}}}}}},
          {"objective",
           {{"type", "reach_avoid"},
            {"optimize", "max"},
            {"horizon", 1},
            {"target", target},
            {"safe", safe}}},
          {"report", {{"initial_states", {"a"}}}}};
}

}  // namespace

TEST_CASE("K inside K' allows rounding of the union's covering function", "[regression][sets]") {
  // 1 - (1 - 0.1) = 0.09999999999999998 < 0.1: the safe set union(goal, {b}) contains the goal,
  // but its covering function at a is below the goal's by one ulp. It used to be refused.
  nlohmann::json goal = {{"type", "ref"}, {"name", "goal"}};
  nlohmann::json safe = {{"type", "union"},
                         {"of", {goal, {{"type", "states"}, {"states", {"b"}}}}}};
  auto loaded = test::load_json(two_state_spec(goal, safe), "union.json");
  auto r = solve(loaded);
  // By hand: V_1 = p_K = (0.1, 0.3); at a, p_K' = 1 - 0.9 * 1 = 0.1 (b is not in {b} at a), so
  // V_0(a) = 0.1 + (0.1 - 0.1) * H = 0.1 up to the ulp.
  CHECK(r.value(0, 0) == Approx(0.1).margin(1e-15));
  // A real violation is still refused, and the message prints full precision.
  nlohmann::json small = {{"type", "covering"}, {"values", {{"a", 0.1}}}};
  nlohmann::json smaller = {{"type", "covering"}, {"values", {{"a", 0.09999999}, {"b", 1}}}};
  CHECK_THROWS_WITH(test::load_json(two_state_spec(small, smaller), "bad.json"),
                    Contains("at /objective: problem: target is not inside the safe set at step "
                             "0, state 0: p_K = 0.1 > p_K' = 0.09999999"));
}

TEST_CASE("Numbers beyond a double and duplicate keys are spec errors", "[regression][json]") {
  CHECK_THROWS_AS(JsonDocument::parse(R"({"a": {"horizon": 1e400}})", "o.json"), SpecError);
  CHECK_THROWS_WITH(JsonDocument::parse(R"({"a": {"horizon": 1e400}})", "o.json"),
                    Contains("o.json: at /a/horizon: expected a number within the range of a "
                             "double"));
  CHECK_THROWS_WITH(JsonDocument::parse(R"({"a": [0, {"k": 1, "k": 2}]})", "d.json"),
                    Contains("d.json: at /a/1/k: duplicate key 'k'"));
  // The same key in different objects is fine.
  CHECK_NOTHROW(JsonDocument::parse(R"({"a": {"k": 1}, "b": {"k": 2}, "c": [{"k": 1}, {"k": 2}]})",
                                    "ok.json"));
}

TEST_CASE("A set nested 100000 deep is refused, not a stack overflow", "[regression][sets]") {
  // It used to crash `reach check` with a segmentation fault.
  const int depth = 100000;
  std::string set;
  for (int i = 0; i < depth; ++i)
    set += R"({"type": "complement", "of": )";
  set += R"({"type": "nothing"})" + std::string(depth, '}');
  const std::string spec =
      R"({"model": {"type": "grid", "state": [{"name": "x", "lo": 0, "hi": 1, "cells": 2}],
    "dynamics": {"type": "affine", "A": [[1]], "noise": {"type": "none"}}},
    "objective": {"type": "reach", "optimize": "max", "horizon": 1, "target": )" +
      set + "}}";
  CHECK_THROWS_WITH(
      load_problem(JsonDocument::parse(spec, "deep.json"), test::registry(), &test::loader()),
      Contains("deep.json: at /objective/target") && Contains("nested more than 200 levels deep"));
}

namespace {

nlohmann::json line_spec(nlohmann::json dynamics, nlohmann::json objective,
                         std::string boundary = "absorb", double lo = 0, double hi = 1,
                         int cells = 4) {
  return {{"model",
           {{"type", "grid"},
            {"state",
             {{{"name", "x"}, {"lo", lo}, {"hi", hi}, {"cells", cells}, {"boundary", boundary}}}},
            {"dynamics", dynamics}}},
          {"objective", objective}};
}

nlohmann::json safety_everything(int horizon) {
  return {{"type", "safety"},
          {"optimize", "max"},
          {"horizon", horizon},
          {"safe", {{"type", "everything"}}}};
}

}  // namespace

TEST_CASE("Means beyond the integer range leave the grid, without undefined behaviour",
          "[regression][grid]") {
  // x' = 1e300 (x + 1): the cell index of the mean is far beyond the integers; the conversion
  // used to be undefined behaviour (UBSan in the sanitizer run reports it).
  nlohmann::json dyn = {{"type", "expression"},
                        {"f", {{"x", "1e300 * (x + 1)"}}},
                        {"noise", {{"type", "gaussian"}, {"sigma", {0.1}}}}};
  auto absorbing = test::load_json(line_spec(dyn, safety_everything(1)), "far.json");
  CHECK(absorbing.built.problem->explicit_kernel()->num_nonzeros() ==
        0);                                    // all mass leaves the grid
  CHECK(solve(absorbing).value(0, 0) == 0.0);  // by hand: safety fails at step 1
  // A periodic axis wraps the mean into the grid: every row keeps its mass.
  auto periodic = test::load_json(line_spec(dyn, safety_everything(1), "periodic"), "wrap.json");
  CHECK(solve(periodic).value(0, 0) == Approx(1.0).margin(1e-12));
  auto saturating = test::load_json(line_spec(dyn, safety_everything(1), "saturate"), "sat.json");
  CHECK(solve(saturating).value(0, 0) == Approx(1.0).margin(1e-12));
}

TEST_CASE("A predicate that is NaN is an error naming the set and the point",
          "[regression][sets]") {
  nlohmann::json dyn = {{"type", "affine"}, {"A", {{1}}}, {"noise", {{"type", "none"}}}};
  nlohmann::json objective = {{"type", "reach"},
                              {"optimize", "max"},
                              {"horizon", 1},
                              {"target", {{"type", "expression"}, {"expression", "sqrt(x)"}}}};
  // Centers -0.75, -0.25, 0.25, 0.75: sqrt is NaN at the first two.
  CHECK_THROWS_AS(test::load_json(line_spec(dyn, objective, "absorb", -1, 1), "nan.json"),
                  ModelError);
  CHECK_THROWS_WITH(test::load_json(line_spec(dyn, objective, "absorb", -1, 1), "nan.json"),
                    Contains("set at nan.json /objective/target: the expression 'sqrt(x)' is NaN "
                             "at (x = -0.75) at step 0"));
}

TEST_CASE("A point mass on the grid's upper edge stays in the last cell", "[regression][grid]") {
  // x' = x + 0.125 from the last center 0.875 lands on hi = 1 exactly. Axis::cell_of (used by
  // simulation) counts the edge in the last cell; the kernel used to count it as leaving.
  nlohmann::json dyn = {
      {"type", "affine"}, {"A", {{1}}}, {"c", {0.125}}, {"noise", {{"type", "none"}}}};
  auto loaded = test::load_json(line_spec(dyn, safety_everything(1)), "edge.json");
  const auto& k = *loaded.built.problem->explicit_kernel();
  const Index row = k.find_row(3, 0);
  REQUIRE(k.row_end(row) - k.row_begin(row) == 1);
  CHECK(k.columns()[static_cast<std::size_t>(k.row_begin(row))] == 3);
  CHECK(k.values()[static_cast<std::size_t>(k.row_begin(row))] == 1.0);
  CHECK(solve(loaded).value(0, 3) == 1.0);  // by hand: the state stays in the grid
}
