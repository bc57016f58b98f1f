// SPDX-License-Identifier: Apache-2.0
// One of the paper's tasks end to end, through the spec, the plugin and the solver.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "../support/load.h"
#include "reach/sim/continuous_simulation.h"
#include "reach/solve/backward_recursion.h"
#include "reach/surveillance/plugin.h"

namespace fs = std::filesystem;
using namespace reach;

namespace {
LoadedProblem load_task(const std::string& name, const std::string& simulation, bool build = true) {
  std::ifstream in(fs::path(REACH_SOURCE_DIR) / "examples" / "surveillance" / (name + ".json"));
  auto j = nlohmann::json::parse(in);
  j["surveillance"]["simulation"] = simulation;
  j["surveillance"]["marginals"]["samples"] = 20000;  // keeps the test fast; s.e. stated below
  BuildOptions o;
  o.build_kernel = build;
  return test::load_json(j, name, o);
}
}  // namespace

TEST_CASE("Track 1 and 2 end to end", "[surveillance][tasks]") {
  auto spec = load_task("track_1_and_2", "marginals");
  REQUIRE(spec.built.model->grid_model()->num_states() ==
          2340);  // 60 pan x 39 tilt nodes (the spec's ranges and spacing)
  auto r = solve(spec);
  const auto& x0 = spec.built.description.initial_states.at(0);
  const double tracking = 1 - r.value(0, x0.state);
  // Table I's x_0 sees both evaders at k = 0: the target (some evader not visible) has p = 0.
  CHECK(spec.built.problem->target().at(0)[x0.state] == 0.0);
  // Monte Carlo of the DP's own model, with evader positions drawn from the marginals and
  // visibility decided geometrically, must match V_0 within 4 standard errors.
  ContinuousSimulationInput in{
      *spec.built.model->grid_model(), *spec.built.target_set, *spec.built.safe_set,
      spec.built.problem->objective(), spec.built.horizon,     r.policy};
  auto mc = simulate_abstraction(in, spec.built.problem->kernel(), x0.state, {20000, 3});
  INFO("1 - V_0 = " << tracking << ", Monte Carlo " << 1 - mc.frequency << " +- "
                    << mc.standard_error);
  CHECK(std::abs((1 - mc.frequency) - tracking) <= 4 * mc.standard_error);
  // The full-size reproduction (docs/surveillance.md, 10^5 trajectories) gives 1 - V_0 = 0.9323.
  // With 2·10^4 trajectories the marginals' sampling error moves it: over 20 seeds 1 - V_0 has
  // mean 0.9321 and standard deviation 0.0020 (docs/surveillance.md), so 4 s.d. = 0.008.
  CHECK(std::abs(tracking - 0.9323) <= 0.008);
  // The true system (correlated evader trajectories): the reproduction's Monte Carlo (b) gives
  // 0.8812 +- 0.0010 (10^5 episodes); here 2·10^4 episodes under the policy computed from the
  // smaller sample, whose value differs by up to the 0.008 above.
  auto b = load_task("track_1_and_2", "trajectories", false);
  ContinuousSimulationInput in_b{
      *b.built.model->grid_model(),    *b.built.target_set, *b.built.safe_set,
      spec.built.problem->objective(), spec.built.horizon,  r.policy};
  auto mc_b = simulate_continuous(in_b, x0.point, x0.mode, {20000, 4});
  INFO("true system: " << 1 - mc_b.frequency << " +- " << mc_b.standard_error);
  CHECK(std::abs((1 - mc_b.frequency) - 0.8812) <= 4 * (mc_b.standard_error + 0.0010) + 0.008);
}

TEST_CASE("Surveillance spec errors name the pointer", "[surveillance][tasks][errors]") {
  std::ifstream in(fs::path(REACH_SOURCE_DIR) / "examples" / "surveillance" / "track_1.json");
  auto j = nlohmann::json::parse(in);
  j["sets"]["visible_e1"]["evader"] = "e9";
  CHECK_THROWS_WITH(test::load_json(j, "track_1"),
                    Catch::Matchers::Contains("at /sets/visible_e1/evader: unknown evader 'e9'"));
  // Without the plugin registered (and no loader), the spec's "plugin" is refused.
  Registry builtin = builtin_registry();
  CHECK_THROWS_WITH(load_problem(JsonDocument::parse(j.dump(), "track_1"), builtin),
                    Catch::Matchers::Contains("at /plugin: unknown plugin 'surveillance'"));
}

TEST_CASE("An evader used twice in one set expression is one random source",
          "[surveillance][errors]") {
  // Regression: each "visible" node used to be its own random leaf, so the intersection of a set
  // and its complement got the covering p (1 - p) instead of refusing the dependent combination.
  std::ifstream in(fs::path(REACH_SOURCE_DIR) / "examples" / "surveillance" / "track_1.json");
  auto j = nlohmann::json::parse(in);
  j["objective"]["target"] = {
      {"type", "intersection"},
      {"of",
       {{{"type", "visible"}, {"evader", "e1"}},
        {{"type", "complement"}, {"of", {{"type", "visible"}, {"evader", "e1"}}}}}}};
  j["surveillance"]["marginals"]["samples"] = 2000;
  CHECK_THROWS_WITH(test::load_json(j, "track_1"),
                    Catch::Matchers::Contains("at /objective/target: a random set occurs twice"));
  // Two different evaders are two sources: accepted.
  j["objective"]["target"]["of"][1]["of"]["evader"] = "e2";
  j["surveillance"]["evaders"]["e2"] = {2.5, 2.1, 0.0};
  CHECK_NOTHROW(test::load_json(j, "track_1", BuildOptions{.build_kernel = false}));
}
