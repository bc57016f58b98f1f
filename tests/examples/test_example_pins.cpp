// SPDX-License-Identifier: Apache-2.0
// Every example under examples/ gives the V_0 it gave before the read/build/solve/write refactor,
// to 1e-12: at its initial states, and over all states through three sums (plain, weighted by
// position, of squares), which move with any change of one value. The pins are regression
// values (tests/reference/example_v0.json says where they come from); each example's value is
// checked independently in test_examples.cpp / test_grid_examples.cpp / the surveillance tests.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "../support/load.h"

namespace fs = std::filesystem;
using namespace reach;

namespace {

void check_pin(const std::string& key, const nlohmann::json& pin) {
  INFO(key);
  const fs::path file = test::source_path("examples/" + key);
  if (const std::string missing = test::missing_plugin(test::read_text(file)); !missing.empty()) {
    WARN(key << ": skipped, plugin '" << missing << "' was not built");
    return;
  }
  BuildOptions o;
  o.memory_limit_bytes = 1e12;
  auto loaded = test::load_file(file, o);
  auto r = solve(loaded);
  const auto v0 = r.value.stage(0);
  REQUIRE(static_cast<Index>(v0.size()) == pin["states"].get<Index>());
  const auto& init = loaded.built.description.initial_states;
  REQUIRE(init.size() == pin["initial_V0"].size());
  for (std::size_t i = 0; i < init.size(); ++i)
    CHECK(std::abs(v0[static_cast<std::size_t>(init[i].state)] -
                   pin["initial_V0"][i].get<double>()) <= 1e-12);
  double sum = 0, weighted = 0, squares = 0;
  const double n = static_cast<double>(v0.size());
  for (std::size_t s = 0; s < v0.size(); ++s) {
    sum += v0[s];
    weighted += static_cast<double>(s + 1) / n * v0[s];
    squares += v0[s] * v0[s];
  }
  // Sums of up to 7e4 terms: 1e-12 relative to their size.
  CHECK(std::abs(sum - pin["sum_V0"].get<double>()) <= 1e-12 * std::max(1.0, sum));
  CHECK(std::abs(weighted - pin["weighted_sum_V0"].get<double>()) <=
        1e-12 * std::max(1.0, weighted));
  CHECK(std::abs(squares - pin["sum_sq_V0"].get<double>()) <= 1e-12 * std::max(1.0, squares));
}

nlohmann::json pins() {
  std::ifstream in(test::source_path("tests/reference/example_v0.json"));
  return nlohmann::json::parse(in)["examples"];
}

}  // namespace

TEST_CASE("Every example has a pinned V_0", "[io][examples][pins]") {
  auto p = pins();
  Index examples = 0;
  for (const auto& entry : fs::recursive_directory_iterator(test::source_path("examples"))) {
    if (entry.path().extension() != ".json" || entry.path().parent_path().filename() == "python")
      continue;
    const std::string key = fs::relative(entry.path(), test::source_path("examples")).string();
    INFO(key << " has no pin in tests/reference/example_v0.json");
    CHECK(p.contains(key));
    ++examples;
  }
  CHECK(examples == static_cast<Index>(p.size()));
}

TEST_CASE("Examples keep their V_0 (explicit, grid, surveillance)", "[io][examples][pins]") {
  const auto all = pins();
  for (const auto& [key, pin] : all.items())
    if (key != "arch/bas4d_sigma_variance.json") check_pin(key, pin);
}

TEST_CASE("Examples keep their V_0 (a 10^8-nonzero kernel)", "[.heavy][io][examples][pins]") {
  check_pin("arch/bas4d_sigma_variance.json", pins()["arch/bas4d_sigma_variance.json"]);
}
