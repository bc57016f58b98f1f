// SPDX-License-Identifier: Apache-2.0
// The shipped examples load and give the values computed by hand in their descriptions.
#include <catch2/catch.hpp>

#include <filesystem>

#include "../support/load.h"
#include "reach/solve/backward_recursion.h"

namespace fs = std::filesystem;
using namespace reach;

namespace {
LoadedProblem example(const std::string& name) {
  return test::load_file(fs::path(REACH_SOURCE_DIR) / "examples" / "explicit" / name);
}
}  // namespace

TEST_CASE("examples/explicit/corridor.json", "[io][examples]") {
  auto spec = example("corridor.json");
  auto r = solve(spec);
  // Hand calculation (tests/solve/test_hand_models.cpp, corridor): 0.49 and 0.7.
  REQUIRE(spec.built.description.initial_states.size() == 2);
  CHECK(spec.built.description.initial_states[0].state == 1);
  CHECK(spec.built.description.initial_states[1].label == "hall2");
  CHECK(r.value(0, 1) == Approx(0.49));
  CHECK(r.value(0, 2) == Approx(0.7));
  CHECK(spec.built.model->actions().label(r.policy(0, 1)) == "go");
}

TEST_CASE("examples/explicit/gamble.json", "[io][examples]") {
  auto spec = example("gamble.json");
  auto r = solve(spec);
  // Hand calculation: V_0(start) = max(0.5 + 0.5 * 0.9, 0.9) = 0.95, first move "safe".
  CHECK(r.value(0, 0) == Approx(0.95));
  CHECK(spec.built.model->actions().label(r.policy(0, 0)) == "safe");
  CHECK(spec.built.model->actions().label(r.policy(1, 0)) == "risky");
}

TEST_CASE("examples/explicit/random_target.json", "[io][examples][random-sets]") {
  auto spec = example("random_target.json");
  auto r = solve(spec);
  // Hand calculation: V_0(a) = 0.9 * 0.52 = 0.468, V_0(b) = 0.5 + 0.3 * 0.41 = 0.623.
  CHECK(r.value(0, 0) == Approx(0.468));
  CHECK(r.value(0, 1) == Approx(0.623));
}
