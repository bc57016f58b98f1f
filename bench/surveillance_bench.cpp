// SPDX-License-Identifier: Apache-2.0
// Stage timings of the paper's surveillance tasks (not a test: run it, read medians and ratios).
//
//   ./build/bench/reach_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// For each task: the evader marginals (sampling 10^5 or 2 10^4 trajectories per evader), the
// covering functions on the 2340 camera states for k = 0..9, the camera kernel, the DP, and the
// whole solve from JSON. The aim is receding-horizon replanning at dt = 0.25 s: a whole solve
// well under 25 ms on one core.
#include <benchmark/benchmark.h>

#include <boost/math/special_functions/erf.hpp>
#include <filesystem>
#include <fstream>

#include "reach/builtin/builtin_types.h"
#include "reach/core/random.h"
#include "reach/model/grid_covering.h"
#include "reach/pipeline.h"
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

// The sampler as it was before issue 9 (the reference of the marginals rows, same run): dense
// counters over the whole arena per step, built by copying, the truncation's constants per draw,
// and Boost's erfc_inv in its default policy (long double). It draws the same trajectories.
std::vector<std::vector<std::uint32_t>> reference_marginals(const surveillance::UnicycleModel& m,
                                                            const surveillance::EvaderState& start,
                                                            Index horizon,
                                                            const surveillance::GroundGrid& grid,
                                                            Index samples, std::uint64_t seed) {
  const auto cells = static_cast<std::size_t>(grid.nx() * grid.ny());
  std::vector<std::vector<std::uint32_t>> counts(static_cast<std::size_t>(horizon) + 1,
                                                 std::vector<std::uint32_t>(cells, 0));
  std::mt19937_64 rng(seed);
  for (Index s = 0; s < samples; ++s) {
    surveillance::EvaderState e = start;
    for (Index k = 0; k <= horizon; ++k) {
      if (k > 0) {
        const double sigma = std::sqrt(m.turn_rate_variance);
        const double below = normal_cdf(-m.turn_rate_bound / sigma);
        const double u = below + uniform_open01(rng) * (1 - 2 * below);
        const double w = sigma * -M_SQRT2 * boost::math::erfc_inv(2 * u);
        e = surveillance::step(m, e, std::clamp(w, -m.turn_rate_bound, m.turn_rate_bound));
      }
      const Index c = grid.cell_of(e.x, e.y);
      if (c >= 0) ++counts[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)];
    }
  }
  return counts;
}

void BM_MarginalsReference(benchmark::State& state) {
  const surveillance::UnicycleModel m;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        reference_marginals(m, {1.9, 2.0, 0.46}, 9, surveillance::GroundGrid{}, state.range(0), 1));
  state.SetLabel("acquire_1's evader, previous sampler");
}

void BM_MarginalsAlone(benchmark::State& state) {
  const surveillance::UnicycleModel m;
  for (auto _ : state)
    benchmark::DoNotOptimize(surveillance::evader_marginals(
        m, {1.9, 2.0, 0.46}, 9, surveillance::GroundGrid{}, state.range(0), 1));
  state.SetLabel("acquire_1's evader");
}

void BM_MarginalsSobol(benchmark::State& state) {
  const surveillance::UnicycleModel m;
  for (auto _ : state)
    benchmark::DoNotOptimize(surveillance::evader_marginals(
        m, {1.9, 2.0, 0.46}, 9, surveillance::GroundGrid{}, state.range(0), 1,
        surveillance::CellPosition::Center, {}, surveillance::SampleSequence::Sobol));
  state.SetLabel("acquire_1's evader, Sobol points");
}

void BM_MarginalsDensity(benchmark::State& state) {
  // Argument: heading bins per turn.
  const surveillance::UnicycleModel m;
  surveillance::DensityOptions o;
  o.heading_bins = state.range(0);
  for (auto _ : state)
    benchmark::DoNotOptimize(surveillance::evader_density_marginals(m, {1.9, 2.0, 0.46}, 9,
                                                                    surveillance::GroundGrid{}, o));
  state.SetLabel("acquire_1's evader, density propagation");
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
  // Argument: threads (0: the default, one thread for a kernel this small).
  auto spec = load(task_json(0, 1000), false);
  for (auto _ : state)
    benchmark::DoNotOptimize(build_grid_kernel(*spec.built.model->grid_model(), nullptr,
                                               static_cast<int>(state.range(0))));
}

void BM_KernelEstimate(benchmark::State& state) {
  // The nonzero count that sizes the kernel's arrays (and the memory estimate) beforehand.
  auto spec = load(task_json(0, 1000), false);
  for (auto _ : state)
    benchmark::DoNotOptimize(estimate_nonzeros(*spec.built.model->grid_model()));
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

// The previous sampler and this one, alternately (same trajectories, same histogram).
BENCHMARK(BM_MarginalsReference)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MarginalsAlone)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MarginalsReference)->Arg(20000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MarginalsAlone)->Arg(20000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MarginalsSobol)->Arg(32768)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MarginalsAlone)->Arg(32768)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MarginalsDensity)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Marginals)
    ->ArgsProduct({{0, 1, 2, 3}, {5000, 20000, 100000}})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Covering)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Kernel)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KernelEstimate)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DynamicProgramming)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WholeSolve)
    ->ArgsProduct({{0, 1, 2, 3}, {5000, 20000, 100000}})
    ->Unit(benchmark::kMillisecond);
// The same with 32 768 Sobol points per evader (docs/surveillance.md: about the largest covering
// error of 10^5 pseudo-random trajectories).
void BM_WholeSolveSobol(benchmark::State& state) {
  auto j = task_json(static_cast<int>(state.range(0)), state.range(1));
  j["surveillance"]["marginals"]["sequence"] = "sobol";
  for (auto _ : state) {
    auto spec = load(j, true);
    benchmark::DoNotOptimize(solve(*spec.built.problem, spec.spec.settings));
  }
  state.SetLabel(kTasks[state.range(0)]);
}
BENCHMARK(BM_WholeSolveSobol)
    ->ArgsProduct({{0, 1, 2, 3}, {32768}})
    // The counts at which acquire_1 and track_1_and_2 come near an error of 0.001 over the
    // whole camera grid (docs/surveillance.md).
    ->Args({0, 131072})
    ->Args({3, 65536})
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
