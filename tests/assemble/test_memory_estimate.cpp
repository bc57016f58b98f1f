// SPDX-License-Identifier: Apache-2.0
// The memory estimate against the kernels actually built: never below the actual number of
// nonzeros, and within 2x above it, for several kinds of model.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "../../libreach/src/model/axis_distribution.h"
#include "../../libreach/src/model/wide_rows.h"
#include "../support/files.h"
#include "../support/load.h"
#include "reach/core/memory.h"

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

namespace {

void write_file(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

constexpr double kGiB = 1024.0 * 1024 * 1024;

}  // namespace

// Issue 30, item 12: the guard compared with 0.9 x MemAvailable alone, and estimates of 5.7 and
// 14.9 GB passed under a 6 GB cap. The sources are read from a fake root here; the numbers are
// the files' own (headroom = limit - usage + inactive file cache, or limit - VmSize).
TEST_CASE("The memory budget is the least of MemAvailable and RLIMIT_AS and the cgroup limits",
          "[build][memory][regression]") {
  const auto root = test::temp_dir("memory-sources");
  MemorySources s;
  s.meminfo = (root / "meminfo").string();
  s.self_status = (root / "status").string();
  s.self_cgroup = (root / "cgroup").string();
  s.cgroup_root = (root / "sys").string();
  write_file(root / "meminfo", "MemTotal: 16777216 kB\nMemAvailable:    8388608 kB\n");
  write_file(root / "status", "Name:\treach\nState:\tR (running)\nVmSize:\t 1048576 kB\n");
  write_file(root / "cgroup", "0::/user.slice/job\n");
  s.address_space_limit = 0;  // none

  SECTION("MemAvailable alone") {
    const MemoryBudget b = memory_budget(s);
    CHECK(b.bytes == 8 * kGiB);
    CHECK(b.source == "MemAvailable");
  }
  SECTION("RLIMIT_AS: the limit less the address space in use") {
    s.address_space_limit = 4 * kGiB;
    const MemoryBudget b = memory_budget(s);
    CHECK(b.bytes == 3 * kGiB);  // 4 GiB - VmSize 1 GiB
    CHECK(b.source == "RLIMIT_AS (ulimit -v)");
  }
  SECTION("cgroup v2 memory.max on the process's path, a parent's max ignored") {
    write_file(root / "sys/user.slice/memory.max", "max\n");
    write_file(root / "sys/user.slice/job/memory.max", "2147483648\n");
    write_file(root / "sys/user.slice/job/memory.current", "1073741824\n");
    write_file(root / "sys/user.slice/job/memory.stat",
               "anon 805306368\ninactive_file 268435456\n");
    s.address_space_limit = 4 * kGiB;
    const MemoryBudget b = memory_budget(s);
    CHECK(b.bytes == 1.25 * kGiB);  // 2 GiB - 1 GiB used + 0.25 GiB reclaimable cache
    CHECK_THAT(b.source, Catch::Matchers::Contains("cgroup memory.max") &&
                             Catch::Matchers::Contains("user.slice/job/memory.max"));
    CHECK(memory_limit(0).bytes > 0);  // the live system's, whatever it is
    CHECK(memory_limit(5e9).bytes == 5e9);
  }
  SECTION("cgroup v1 memory.limit_in_bytes at the mount root (a container's own cgroup)") {
    write_file(root / "cgroup", "5:cpu:/docker/abc\n4:memory:/docker/abc\n0::/\n");
    write_file(root / "sys/memory/memory.limit_in_bytes", "6442450944\n");
    write_file(root / "sys/memory/memory.usage_in_bytes", "536870912\n");
    const MemoryBudget b = memory_budget(s);
    CHECK(b.bytes == 5.5 * kGiB);  // 6 GiB - 0.5 GiB
    CHECK(b.source == "cgroup memory.limit_in_bytes (" + (root / "sys/memory").string() +
                          "/memory.limit_in_bytes)");
    write_file(root / "sys/memory/memory.limit_in_bytes", "9223372036854771712\n");  // none
    CHECK(memory_budget(s).source == "MemAvailable");
  }
  std::filesystem::remove_all(root);
}

TEST_CASE("A refusal of the memory guard names the source that limited it",
          "[build][memory][errors][regression]") {
  BuildOptions o;
  o.memory_limit_bytes = 1e6;
  CHECK_THROWS_WITH(test::load_json(gaussian_cube(14, 1.4, 1e-7, "absorb"), "cube", o),
                    Catch::Matchers::Contains("(limited by the memory limit asked for)"));
}

// Issue 30, item 13: a 1-D grid of 10^6 cells with noise spanning most of it was refused only
// after 17 s and 700 MB (64 sampled rows evaluated and cached, 10^6 normal CDFs each); 10^8 cells
// ran out of memory. Such rows are bounded from the noise's shape: the bound must hold the
// builder's count (entries with p >= truncation, from axis_distribution) and stay near it.
TEST_CASE("Rows too wide to evaluate are bounded from the noise alone",
          "[build][memory][regression]") {
  const nlohmann::json spec = nlohmann::json::parse(R"({
    "model": {"type": "grid", "truncation": 1e-9,
              "state": [{"name": "x", "lo": 0, "hi": 1, "cells": 1000000}],
              "inputs": {"axes": [{"name": "u", "lo": -0.05, "hi": 0.05, "points": 3}]},
              "dynamics": {"type": "affine", "A": [[0.9]], "B": [[1]],
                           "noise": {"type": "gaussian", "sigma": [0.1]}}},
    "objective": {"type": "reach", "optimize": "max", "horizon": 2,
                  "target": {"type": "box", "bounds": {"x": [0.4, 0.6]}}}})");
  BuildOptions o;
  o.build_kernel = false;
  o.memory_limit_bytes = 1e15;
  auto loaded = test::load_json(spec, "wide", o);
  const GridModel& model = *loaded.built.model->grid_model();
  const Noise& noise = model.modes[0].noise;
  REQUIRE(detail::has_wide_rows(model, noise));
  std::vector<detail::Entry> row;
  for (Real m : {0.5, 0.05, 0.97}) {
    detail::axis_distribution(model.grid.axis(0), model.boundaries[0], noise, 0, m, row);
    const auto kept = static_cast<double>(std::count_if(
        row.begin(), row.end(), [&](const auto& e) { return e.second >= model.truncation; }));
    const double bound = detail::wide_row_bound(model, noise, &m);
    INFO("mean " << m << ": kept " << kept << ", bound " << bound);
    CHECK(bound >= kept);
    CHECK(bound <= 1.01 * kept + 2);
  }
  CHECK_FALSE(loaded.built.memory.nonzeros.exact);
}
