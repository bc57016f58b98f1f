// SPDX-License-Identifier: Apache-2.0
// The memory estimate against the kernels actually built: never below the actual number of
// nonzeros, and within 2x above it, for several kinds of model.
#include <catch2/catch.hpp>

#include <fstream>

#include "../support/load.h"

using namespace reach;

namespace {

nlohmann::json example(const std::string& path) {
  std::ifstream in(test::source_path("examples/" + path));
  return nlohmann::json::parse(in);
}

// A cube of n^3 cells on [0, 1]^3 with 2^3 inputs, bilinear dynamics and Gaussian noise of
// `sigma_cells` cells per axis: the shape of the 3-D system in the performance issue, smaller.
nlohmann::json gaussian_cube(int n, double sigma_cells, double truncation,
                             const std::string& boundary) {
  nlohmann::json axes = nlohmann::json::array(), inputs = nlohmann::json::array();
  for (const char* name : {"x", "y", "z"})
    axes.push_back({{"name", name}, {"lo", 0}, {"hi", 1}, {"cells", n}, {"boundary", boundary}});
  for (const char* name : {"a", "b", "c"})
    inputs.push_back({{"name", name}, {"lo", -0.1}, {"hi", 0.1}, {"points", 2}});
  const double s = sigma_cells / n;
  return {{"model",
           {{"type", "grid"},
            {"state", axes},
            {"inputs", {{"axes", inputs}}},
            {"truncation", truncation},
            {"dynamics",
             {{"type", "expression"},
              {"f", {{"x", "x + a*y"}, {"y", "y + b*z"}, {"z", "0.9*z + c*x"}}},
              {"noise", {{"type", "gaussian"}, {"sigma", {s, s, s}}}}}}}},
          {"objective",
           {{"type", "reach"},
            {"optimize", "max"},
            {"horizon", 2},
            {"target", {{"type", "box"}, {"bounds", {{"x", {0.4, 0.6}}}}}}}}};
}

void check_estimate(const nlohmann::json& spec, const std::string& name) {
  BuildOptions o;
  o.memory_limit_bytes = 1e12;
  auto loaded = test::load_json(spec, name, o);
  const double actual =
      static_cast<double>(loaded.built.problem->explicit_kernel()->num_nonzeros());
  const double estimate = loaded.built.memory.nonzeros.nonzeros;
  INFO(name << ": estimate " << estimate << ", actual " << actual << " nonzeros (ratio "
            << estimate / actual << ")");
  CHECK(estimate >= actual);
  CHECK(estimate <= 2 * actual);
}

}  // namespace

TEST_CASE("The nonzero estimate brackets the built kernel", "[build][memory]") {
  check_estimate(example("grid/double_integrator.json"), "double_integrator");
  check_estimate(example("grid/thermostat.json"), "thermostat (hybrid, switching)");
  check_estimate(example("grid/moving_obstacle.json"), "moving_obstacle");
  check_estimate(example("arch/integrator_chain_2.json"), "integrator_chain_2");
  check_estimate(example("arch/bas4d_sigma_std.json"), "bas4d_sigma_std (4-D)");
  check_estimate(gaussian_cube(14, 1.4, 1e-7, "absorb"), "3-D Gaussian, absorbing");
  check_estimate(gaussian_cube(14, 1.4, 1e-10, "saturate"), "3-D Gaussian, saturating");
  check_estimate(gaussian_cube(10, 0.3, 0, "periodic"), "3-D Gaussian, periodic, no truncation");
  auto uniform = gaussian_cube(12, 1, 0, "absorb");
  uniform["model"]["dynamics"]["noise"] = {
      {"type", "uniform"}, {"lo", {-0.1, -0.05, 0}}, {"hi", {0.1, 0.05, 0.2}}};
  check_estimate(uniform, "3-D uniform");
  auto discrete = gaussian_cube(12, 1, 0, "saturate");
  discrete["model"]["dynamics"]["noise"] = {{"type", "discrete"},
                                            {"points", {{0, 0, 0}, {0.1, 0, 0}, {0, -0.1, 0.05}}},
                                            {"probabilities", {0.5, 0.25, 0.25}}};
  check_estimate(discrete, "3-D discrete");
}

TEST_CASE("The memory guard refuses before building", "[build][memory][errors]") {
  BuildOptions o;
  o.memory_limit_bytes = 1e6;  // 1 MB
  CHECK_THROWS_WITH(test::load_json(gaussian_cube(14, 1.4, 1e-7, "absorb"), "cube", o),
                    Catch::Matchers::Contains("at /model: this problem needs about"));
}
