// SPDX-License-Identifier: Apache-2.0
// The grid examples, each against independent computations:
//  * Monte Carlo on the finite model under the computed policy must match V_0 within 4 standard
//    errors (the DP is exact on its abstraction);
//  * the continuous model (Monte Carlo of the true dynamics under the policy) is compared with a
//    grid twice as fine: the allowed difference is 4 standard errors plus the gridding error of
//    the finer grid, estimated as 2 |V_h - V_{h/2}|. If successive grid differences shrink by a
//    ratio r, the finer grid's remaining error is |V_h - V_{h/2}| r / (1 - r) <= 2 |V_h - V_{h/2}|
//    for r <= 2/3; the worst point measured (double integrator at (-0.7, 0), grids of 40, 80 and
//    160 cells: V = 0.4749, 0.4330, 0.4077) has r = 0.60.
//    So that this allowance cannot grow with an error under test, |V_h - V_{h/2}| itself must stay
//    below a fixed cap per example, about 10% above the largest difference measured (issue 8):
//    double integrator 0.0419 -> cap 0.046, thermostat 0.0013 -> 0.0015, moving obstacle
//    0.0168 -> 0.019.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "../support/gaussian_reference.h"
#include "../support/load.h"
#include "reach/sim/continuous_simulation.h"
#include "reach/solve/backward_recursion.h"

namespace fs = std::filesystem;
using namespace reach;

namespace {

nlohmann::json read_example(const std::string& path) {
  std::ifstream in(fs::path(REACH_SOURCE_DIR) / "examples" / path);
  return nlohmann::json::parse(in);
}

LoadedProblem load(const nlohmann::json& j, const std::string& name) {
  return test::load_json(j, name);
}

// Multiplies every axis's cell count by `factor`.
nlohmann::json refined(nlohmann::json j, int factor) {
  for (auto& axis : j["model"]["state"])
    axis["cells"] = axis["cells"].get<int>() * factor;
  return j;
}

SimulationResult continuous(const LoadedProblem& spec, const SolveResult& r, const InitialState& s,
                            Index episodes, std::uint64_t seed) {
  ContinuousSimulationInput in{
      *spec.built.model->grid_model(), *spec.built.target_set, *spec.built.safe_set,
      spec.built.problem->objective(), spec.built.horizon,     r.policy};
  return simulate_continuous(in, s.point, s.mode, {episodes, seed});
}

void check_finite_monte_carlo(const LoadedProblem& spec, const SolveResult& r, Index episodes) {
  for (const auto& s : spec.built.description.initial_states) {
    auto sim = simulate(*spec.built.problem, r.policy, s.state, {episodes, 17});
    const Real v0 = r.value(0, s.state);
    INFO(spec.spec.name << " " << s.label << ": V_0 = " << v0 << ", finite-model Monte Carlo "
                        << sim.frequency << " +- " << sim.standard_error);
    CHECK(std::abs(sim.frequency - v0) <= 4 * sim.standard_error + 1e-9);
  }
}

void check_against_finer_grid(const nlohmann::json& j, const std::string& name, Index episodes,
                              Real max_grid_difference) {
  auto coarse = load(j, name);
  auto fine = load(refined(j, 2), name + " (x2)");
  auto rc = solve(coarse);
  auto rf = solve(fine);
  for (std::size_t i = 0; i < fine.built.description.initial_states.size(); ++i) {
    const auto& s = fine.built.description.initial_states[i];
    const Real vc = rc.value(0, coarse.built.description.initial_states[i].state),
               vf = rf.value(0, s.state);
    auto sim = continuous(fine, rf, s, episodes, 23);
    const Real gridding = 2 * std::abs(vc - vf);
    INFO(name << " " << s.label << ": V_h = " << vc << ", V_h/2 = " << vf
              << ", continuous Monte Carlo " << sim.frequency << " +- " << sim.standard_error);
    CHECK(std::abs(vc - vf) <= max_grid_difference);
    CHECK(std::abs(sim.frequency - vf) <= 4 * sim.standard_error + gridding);
  }
}

}  // namespace

TEST_CASE("examples/grid/double_integrator.json", "[io][grid-examples]") {
  auto j = read_example("grid/double_integrator.json");
  auto spec = load(j, "double_integrator");
  auto r = solve(spec);
  check_finite_monte_carlo(spec, r, 20000);
  check_against_finer_grid(j, "double_integrator", 20000, 0.046);
}

TEST_CASE("examples/grid/thermostat.json", "[io][grid-examples][hybrid]") {
  auto j = read_example("grid/thermostat.json");
  auto spec = load(j, "thermostat");
  auto r = solve(spec);
  check_finite_monte_carlo(spec, r, 20000);
  check_against_finer_grid(j, "thermostat", 20000, 0.0015);
}

TEST_CASE("examples/grid/moving_obstacle.json", "[io][grid-examples][random-sets]") {
  auto j = read_example("grid/moving_obstacle.json");
  auto spec = load(j, "moving_obstacle");
  auto r = solve(spec);
  check_finite_monte_carlo(spec, r, 20000);
  check_against_finer_grid(j, "moving_obstacle", 20000, 0.019);
}

TEST_CASE("ARCH-COMP integrator chains reach the published bound", "[io][grid-examples][arch]") {
  // Published (SReachTools, open-loop under-approximation): >= 0.9999 at the origin, so the
  // optimal closed-loop value is at least that. The continuous-model Monte Carlo of our policy
  // must not fall below 0.9999 by more than 4 standard errors either. The published figure is a
  // lower bound only, so no upper bound is checked here; the finite-model Monte Carlo below
  // checks V_0 from the other side.
  for (std::string name : {"integrator_chain_2", "integrator_chain_3"}) {
    auto spec = load(read_example("arch/" + name + ".json"), name);
    auto r = solve(spec);
    const auto& s = spec.built.description.initial_states.at(0);
    const Real v0 = r.value(0, s.state);
    auto sim = continuous(spec, r, s, 20000, 3);
    INFO(name << ": V_0 = " << v0 << ", continuous Monte Carlo " << sim.frequency);
    CHECK(v0 >= 0.9999);
    CHECK(sim.frequency >= 0.9999 - 4 * std::sqrt(0.9999 * 0.0001 / 20000));
    check_finite_monte_carlo(spec, r, 20000);
  }
}

TEST_CASE("ARCH-COMP building automation system, both variants", "[.heavy][arch]") {
  // Variant 1 (Sigma as standard deviations): published maximal safety about 0.99 (StocHy >=
  // 0.99, AMYTISS 0.99). Variant 2 (Sigma as variances) is checked for consistency only: its
  // noise is 3.6 times wider and no published value applies (docs/examples.md).
  auto std_spec = load(read_example("arch/bas4d_sigma_std.json"), "bas4d_sigma_std");
  auto r = solve(std_spec);
  const auto& s = std_spec.built.description.initial_states.at(0);
  // "0.99" to two digits: the value lies in [0.985, 0.995] (1.0, or 0.98, would fail).
  const Real v0 = r.value(0, s.state);
  CHECK(v0 >= 0.985);
  CHECK(v0 <= 0.995);
  check_finite_monte_carlo(std_spec, r, 20000);
  auto sim = continuous(std_spec, r, s, 20000, 5);
  INFO("V_0 = " << v0 << ", continuous Monte Carlo " << sim.frequency << " +- "
                << sim.standard_error);
  // The true system too rounds to the published 0.99, within 4 standard errors.
  CHECK(sim.frequency >= 0.985 - 4 * sim.standard_error);
  CHECK(sim.frequency <= 0.995 + 4 * sim.standard_error);

  auto var_spec = load(read_example("arch/bas4d_sigma_variance.json"), "bas4d_sigma_variance");
  auto rv = solve(var_spec);
  check_finite_monte_carlo(var_spec, rv, 20000);
}

TEST_CASE("Correlated noise end to end: V_0 in closed form", "[io][grid][noise]") {
  // next state = w ~ N(0, [[1, rho], [rho, 1]]) on [-5, 5]^2 (40 x 40 cells, absorbing), reach
  // [1, 2]^2 within N steps from outside it. Every row is the same distribution: with p = P(w in
  // target) and q = P(w in grid), V_0 = p (1 + (q - p) + ... + (q - p)^(N-1)), p and q by the
  // independent long-double integrals of tests/support/gaussian_reference.h.
  for (Real rho : {-0.9, 0.99, 0.999}) {
    nlohmann::json j = {
        {"name", "correlated_closed_form"},
        {"model",
         {{"type", "grid"},
          {"state",
           {{{"name", "x"}, {"lo", -5}, {"hi", 5}, {"cells", 40}},
            {{"name", "y"}, {"lo", -5}, {"hi", 5}, {"cells", 40}}}},
          {"inputs", {{"axes", {{{"name", "u"}, {"lo", 0}, {"hi", 0}, {"points", 1}}}}}},
          {"dynamics",
           {{"type", "affine"},
            {"A", {{0, 0}, {0, 0}}},
            {"B", {{0}, {0}}},
            {"noise", {{"type", "gaussian"}, {"covariance", {{1, rho}, {rho, 1}}}}}}}}},
        {"objective",
         {{"type", "reach_avoid"},
          {"optimize", "max"},
          {"horizon", 4},
          {"target", {{"type", "box"}, {"bounds", {{"x", {1, 2}}, {"y", {1, 2}}}}}},
          {"safe", {{"type", "everything"}}}}},
        {"report", {{"initial_states", {{0, 0}}}}}};
    const auto loaded = load(j, "correlated_closed_form");
    const auto r = solve(loaded);
    Eigen::Matrix2d cov;
    cov << 1, rho, rho, 1;
    const Real p =
        static_cast<Real>(test::box_reference(cov, Eigen::Vector2d(1, 1), Eigen::Vector2d(2, 2)));
    const Real q =
        static_cast<Real>(test::box_reference(cov, Eigen::Vector2d(-5, -5), Eigen::Vector2d(5, 5)));
    const Real expected = p * (1 + (q - p) + std::pow(q - p, 2) + std::pow(q - p, 3));
    const Real v0 = r.value(0, loaded.built.description.initial_states.at(0).state);
    // The kernel's rows are within the reported integration error (plus the truncation, 0 here
    // by default) of the exact distribution; N = 4 steps multiply that by at most 4.
    const Real tolerance = 4 * (loaded.built.kernel_report.max_row_integration_error +
                                loaded.built.kernel_report.max_row_dropped) +
                           1e-14;
    INFO("rho " << rho << " V_0 " << v0 << " closed form " << expected);
    CHECK(std::abs(v0 - expected) <= tolerance);
    CHECK(tolerance < 1e-8);
  }
}
