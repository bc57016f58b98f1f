// SPDX-License-Identifier: Apache-2.0
// Soundness of the interval bounds against the continuous system: Monte Carlo of the true
// dynamics (libreach's continuous simulator, sim/continuous_simulation.h) under the certified
// policy, 2 * 10^4 episodes from each of five points per model, must lie within
// [lower - 4 s.e., upper + 4 s.e.] with s.e. = sqrt(p (1 - p) / M) (floored at 1 / M). The
// models: the double integrator (affine, obstacle), the thermostat (two modes, switching by
// expression) and the pendulum (nonlinear, sin, periodic angle). The same check with an
// independent NumPy simulator is bindings/python/tests/test_bounds.py.
#include <catch2/catch.hpp>

#include <cmath>

#include "../support/load.h"
#include "reach/sim/continuous_simulation.h"

using namespace reach;

namespace {

void check_sound(nlohmann::json j, const std::string& name,
                 const std::vector<nlohmann::json>& points) {
  j["solver"] = {{"type", "interval_bounds"}};
  j["report"] = {{"initial_states", points}};
  const LoadedProblem p = test::load_json(j, name);
  const SolveResult r = solve(p);
  REQUIRE(r.bounds);
  const BuiltProblem& b = p.built;
  const ContinuousSimulationInput in{*b.model->grid_model(), *b.target_set, *b.safe_set,
                                     b.problem->objective(), b.horizon,     r.policy};
  constexpr Index kEpisodes = 20000;
  Index informative = 0;
  for (const InitialState& s : b.description.initial_states) {
    const SimulationResult sim = simulate_continuous(in, s.point, s.mode, {kEpisodes, 7});
    const double lo = r.bounds->lower.stage(0)[static_cast<std::size_t>(s.state)];
    const double hi = r.bounds->upper.stage(0)[static_cast<std::size_t>(s.state)];
    const double se = std::max(sim.standard_error, 1.0 / kEpisodes);
    INFO(name << " at " << s.label << ": Monte Carlo " << sim.frequency << " +- " << se
              << ", bounds [" << lo << ", " << hi << "], grid "
              << r.value.stage(0)[static_cast<std::size_t>(s.state)]);
    CHECK(sim.frequency >= lo - 4 * se);
    CHECK(sim.frequency <= hi + 4 * se);
    informative += hi - lo < 0.9;
  }
  CHECK(informative >= 3);  // the bounds say something at most of the points
}

nlohmann::json soundness_example(const std::string& path) {
  return nlohmann::json::parse(test::read_text(test::source_path("examples/" + path)));
}

nlohmann::json point(std::vector<double> x, const char* mode = nullptr) {
  if (mode == nullptr) return x;
  return {{"x", x}, {"mode", mode}};
}

}  // namespace

TEST_CASE("The continuous double integrator's success probability lies within the bounds",
          "[bounds][soundness]") {
  nlohmann::json j = soundness_example("grid/double_integrator.json");
  for (auto& a : j["model"]["state"])
    a["cells"] = 80;
  j["model"]["kernel"] = "factored";
  check_sound(j, "double integrator 80^2",
              {point({-0.7, 0.0}), point({0.5, -0.3}), point({0.1, 0.4}), point({-0.2, -0.6}),
               point({0.8, 0.8})});
}

TEST_CASE("The continuous thermostat's safety probability lies within the bounds",
          "[bounds][soundness]") {
  check_sound(soundness_example("grid/thermostat.json"), "thermostat",
              {point({20.0}, "off"), point({20.0}, "on"), point({21.0}, "off"), point({18.2}, "on"),
               point({22.1}, "off")});
}

TEST_CASE("The continuous pendulum's success probability lies within the bounds",
          "[bounds][soundness]") {
  check_sound(soundness_example("grid/pendulum.json"), "pendulum",
              {point({1.5, 0.0}), point({-1.0, 1.0}), point({2.5, -1.0}), point({0.6, 0.0}),
               point({-2.8, 0.5})});
}
