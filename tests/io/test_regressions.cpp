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
