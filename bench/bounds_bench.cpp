// SPDX-License-Identifier: Apache-2.0
// Interval bounds (docs/bounds.md), side by side with the grid solve in the same process, on 2
// threads, through the public API with default settings (not tests: run `bash scripts/bench.sh`):
//
//   BM_Bounds/di160    the double integrator (examples/grid/double_integrator.json) on 160^2 cells
//   BM_Bounds/bas4d    ARCH-COMP's BAS-4D (examples/arch/bas4d_sigma_std.json) on 20^2 x 12^2
//   BM_Bounds/affine3d a 3-D affine chain on 100^3 cells (bench/specs/bounds_affine3d.json)
//
// Each iteration loads the spec (grid kernel included), then times the grid solve (the spec's
// solver: backward recursion), building the interval abstraction (tables and covering bounds)
// and solving both bounds. Counters: grid_ms, tables_ms, bounds_ms (both bounds), and at each
// reported state i: v0_i (grid), lower_i, upper_i, gap_i.
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "reach/bounds/interval_bounds.h"
#include "reach/builtin/builtin_types.h"
#include "reach/pipeline.h"
#include "reach/solve/backward_recursion.h"

using namespace reach;

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

nlohmann::json spec(int which) {
  const char* files[] = {"examples/grid/double_integrator.json",
                         "examples/arch/bas4d_sigma_std.json", "bench/specs/bounds_affine3d.json"};
  std::ifstream in(std::filesystem::path(REACH_SOURCE_DIR) / files[which]);
  nlohmann::json j = nlohmann::json::parse(in);
  if (which == 0) {
    for (auto& a : j["model"]["state"])
      a["cells"] = 160;
    j["model"]["kernel"] = "factored";
  } else if (which == 1) {
    const int cells[] = {20, 20, 12, 12};
    for (std::size_t i = 0; i < 4; ++i)
      j["model"]["state"][i]["cells"] = cells[i];
  }
  j["solver"] = {{"type", "backward_recursion"}, {"threads", 2}};
  return j;
}

void BM_Bounds(benchmark::State& state) {
  Registry registry = builtin_registry();
  const nlohmann::json j = spec(static_cast<int>(state.range(0)));
  double grid_ms = 0, tables_ms = 0, bounds_ms = 0;
  for (auto _ : state) {
    const LoadedProblem p =
        load_problem(JsonDocument::parse(j.dump(), "bench"), registry, nullptr, {});
    auto t0 = Clock::now();
    const SolveResult grid = solve(p);
    grid_ms = ms_since(t0);
    t0 = Clock::now();
    BoundsOptions o;
    o.threads = 2;
    const BuiltProblem& b = p.built;
    const auto bp = make_bounding_problems(*b.model->grid_model(), *b.target_set, *b.safe_set,
                                           b.objective, b.horizon, b.direction, o);
    tables_ms = ms_since(t0);
    t0 = Clock::now();
    SolverSettings s = p.spec.settings;
    const SolveResult lo = BackwardRecursion().solve(*bp->lower, s);
    s.store_policy = false;
    const SolveResult hi = BackwardRecursion().solve(*bp->upper, s);
    bounds_ms = ms_since(t0);
    state.SetIterationTime((tables_ms + bounds_ms) / 1e3);
    const auto& init = b.description.initial_states;
    for (std::size_t i = 0; i < init.size(); ++i) {
      const auto x = static_cast<std::size_t>(init[i].state);
      const std::string k = std::to_string(i);
      state.counters["v0_" + k] = grid.value.stage(0)[x];
      state.counters["lower_" + k] = lo.value.stage(0)[x];
      state.counters["upper_" + k] = hi.value.stage(0)[x];
      state.counters["gap_" + k] = hi.value.stage(0)[x] - lo.value.stage(0)[x];
    }
  }
  state.counters["grid_ms"] = grid_ms;
  state.counters["tables_ms"] = tables_ms;
  state.counters["bounds_ms"] = bounds_ms;
}

BENCHMARK(BM_Bounds)->ArgName("spec")->Arg(0)->Arg(1)->Arg(2)->UseManualTime()->Iterations(1)->Unit(
    benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
