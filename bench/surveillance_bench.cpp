// Stage timings of the paper's surveillance tasks (not a test: run it, read medians and ratios).
//
//   ./build/bench/reach_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// For each task: the evader marginals (sampling 10^5 or 2 10^4 trajectories per evader), the
// covering functions on the 2340 camera states for k = 0..9, the camera kernel, the DP, and the
// whole solve from JSON. The aim is receding-horizon replanning at dt = 0.25 s: a whole solve
// well under 25 ms on one core.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>

#include "reach/build/builtin_types.h"
#include "reach/build/pipeline.h"
#include "reach/sets/grid_covering.h"
#include "reach/solve/backward_recursion.h"
#include "reach/surveillance/plugin.h"

using namespace reach;

namespace {

const char* kTasks[] = {"acquire_1", "track_1", "track_1_acquire_2", "track_1_and_2"};

nlohmann::json task_json(int task, Index samples) {
  std::ifstream in(std::filesystem::path(REACH_SOURCE_DIR) / "examples" / "surveillance" /
                   (std::string(kTasks[task]) + ".json"));
  auto j = nlohmann::json::parse(in);
  j["surveillance"]["marginals"]["samples"] = samples;
  return j;
}

Registry& registry() {
  static Registry r = [] {
    Registry reg = builtin_registry();
    surveillance::register_plugin(reg);
    return reg;
  }();
  return r;
}

LoadedProblem load(const nlohmann::json& j, bool build) {
  BuildOptions o;
  o.build_kernel = build;
  o.memory_limit_bytes = 1e12;
  return load_problem(JsonDocument::parse(j.dump(), "bench"), registry(), nullptr, o);
}

void BM_Marginals(benchmark::State& state) {
  auto j = task_json(static_cast<int>(state.range(0)), state.range(1));
  for (auto _ : state) {
    auto spec = load(j, false);  // parsing + marginals; no kernel, no covering functions
    benchmark::DoNotOptimize(spec.built.model->grid_model());
  }
  state.SetLabel(kTasks[state.range(0)]);
}

void BM_Covering(benchmark::State& state) {
  auto spec = load(task_json(static_cast<int>(state.range(0)), 100000), false);
  for (auto _ : state) {
    auto t = covering_on_grid(*spec.built.target_set, *spec.built.model->grid_model(),
                              spec.built.horizon);
    auto s =
        covering_on_grid(*spec.built.safe_set, *spec.built.model->grid_model(), spec.built.horizon);
    benchmark::DoNotOptimize(t);
    benchmark::DoNotOptimize(s);
  }
  state.SetLabel(kTasks[state.range(0)]);
}

void BM_Kernel(benchmark::State& state) {
  auto spec = load(task_json(0, 1000), false);
  for (auto _ : state)
    benchmark::DoNotOptimize(build_grid_kernel(*spec.built.model->grid_model()));
}

void BM_DynamicProgramming(benchmark::State& state) {
  auto spec = load(task_json(static_cast<int>(state.range(0)), 100000), true);
  for (auto _ : state)
    benchmark::DoNotOptimize(solve(*spec.built.problem, spec.spec.settings));
  state.SetLabel(kTasks[state.range(0)]);
}

void BM_WholeSolve(benchmark::State& state) {
  auto j = task_json(static_cast<int>(state.range(0)), state.range(1));
  for (auto _ : state) {
    auto spec = load(j, true);
    benchmark::DoNotOptimize(solve(*spec.built.problem, spec.spec.settings));
  }
  state.SetLabel(kTasks[state.range(0)]);
}

}  // namespace

BENCHMARK(BM_Marginals)
    ->ArgsProduct({{0, 1, 2, 3}, {5000, 20000, 100000}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Covering)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Kernel)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DynamicProgramming)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WholeSolve)
    ->ArgsProduct({{0, 1, 2, 3}, {5000, 20000, 100000}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
