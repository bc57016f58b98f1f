// SPDX-License-Identifier: Apache-2.0
// Sweep and kernel benchmarks of docs/performance.md (not tests: run `bash scripts/bench.sh`).
//
//   BM_Stream            memory bandwidth (triad a = b + s c over 3 x 64 MiB), the bound
//   BM_Mdp*              P_max[safe U<=9 target] on explicit MDPs of 10^6 states, 9 choices,
//                        4 successors (random or banded within +-60), built with KernelBuilder:
//                        reach::solve against the plain fused CSR loop below, same data
//   BM_Cube3d*           the 20^3 bilinear system (bench/specs/cube3d_gaussian.json): factored
//                        kernel (exact) against the explicit matrix (truncation 1e-5)
//   BM_Grid200           a 200^3 grid, 27 actions, noise of 2 cells per axis, factored
//   BM_Bas4dBuild        building the BAS-4D kernel (examples/arch/bas4d_sigma_variance.json)
//                        on 1 thread (the reference) and on 2
//
// Counters: nnz_per_s (nonzeros, or multiply-adds for factored kernels, per second) and
// bytes (what the kernel holds).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "reach/builtin/builtin_types.h"
#include "reach/model/factored_kernel.h"
#include "reach/model/kernel_builder.h"
#include "reach/pipeline.h"
#include "reach/solve/backward_recursion.h"

using namespace reach;

namespace {

// ---- the plain fused loop: the reference the issue measures against ---------------------------
// double values, 32-bit columns, 64-bit row offsets; per state: every row's expectation, the
// maximum, V = a + b * max. 30 lines, no tricks.
struct PlainCsr {
  std::vector<std::int64_t> group, row;
  std::vector<std::int32_t> col;
  std::vector<double> val;
};

void plain_solve(const PlainCsr& k, const std::vector<double>& target,
                 const std::vector<double>& safe, int N, std::vector<double>& v, int threads) {
  const auto n = static_cast<std::int64_t>(target.size());
  std::vector<double> next(target), cur(target.size());
  for (int step = 0; step < N; ++step) {
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::int64_t s = 0; s < n; ++s) {
      double best = -1;
      for (std::int64_t r = k.group[s]; r < k.group[s + 1]; ++r) {
        double h = 0;
        for (std::int64_t e = k.row[r]; e < k.row[r + 1]; ++e)
          h += k.val[e] * next[k.col[e]];
        best = h > best ? h : best;
      }
      const double a = target[s], b = safe[s] - target[s];
      cur[s] = a + (b > 0 ? b * best : 0.0);
    }
    next.swap(cur);
  }
  v = next;
}

struct Mdp {
  std::shared_ptr<const TransitionKernel> kernel;
  PlainCsr plain;
  std::vector<double> target, safe;
};

// 10^6 states, 9 choices of 4 successors; `band` = 0: uniform successors, > 0: within +-band,
// -1: uniform successors, 2 to 6 per row (rows of unequal length: the sweep's general loop).
const Mdp& mdp(int band) {
  static std::map<int, Mdp> cache;
  auto it = cache.find(band);
  if (it != cache.end()) return it->second;
  const Index n = 1000000, m = 9, succ = 4;
  std::mt19937_64 rng(band + 1);
  KernelBuilder b(n, m);
  b.reserve(n * m, n * m * succ);
  Mdp out;
  out.plain.group.push_back(0);
  out.plain.row.push_back(0);
  const Index spread = std::max(band, 0);
  std::uniform_int_distribution<Index> any(0, n - 1), near(-spread, spread), length(2, 6);
  std::uniform_real_distribution<double> w(0.1, 1);
  for (Index s = 0; s < n; ++s) {
    for (ActionId a = 0; a < m; ++a) {
      b.add_row(s, a);
      std::vector<std::pair<Index, double>> e;
      double total = 0;
      const Index row_length = band < 0 ? length(rng) : succ;
      while (static_cast<Index>(e.size()) < row_length) {
        Index y = band <= 0 ? any(rng) : std::clamp<Index>(s + near(rng), 0, n - 1);
        bool seen = false;
        for (auto& p : e)
          seen = seen || p.first == y;
        if (seen) continue;
        e.emplace_back(y, w(rng));
        total += e.back().second;
      }
      std::sort(e.begin(), e.end());
      for (auto& [y, p] : e) {
        b.add_entry(y, p / total);
        out.plain.col.push_back(static_cast<std::int32_t>(y));
        out.plain.val.push_back(p / total);
      }
      out.plain.row.push_back(static_cast<std::int64_t>(out.plain.col.size()));
    }
    out.plain.group.push_back(static_cast<std::int64_t>(out.plain.row.size() - 1));
  }
  out.kernel = std::make_shared<const TransitionKernel>(b.build());
  out.target.assign(static_cast<std::size_t>(n), 0);
  out.safe.assign(static_cast<std::size_t>(n), 1);
  for (Index s = 0; s < n; ++s) {
    if (s % 97 == 0) out.target[static_cast<std::size_t>(s)] = 1;
    if (s % 13 == 5 && s % 97 != 0) out.safe[static_cast<std::size_t>(s)] = 0;
  }
  return cache.emplace(band, std::move(out)).first->second;
}

void BM_Stream(benchmark::State& state) {
  const std::size_t n = 8 << 20;  // 64 MiB per array
  std::vector<double> a(n, 0), b(n, 1), c(n, 2);
  const int threads = static_cast<int>(state.range(0));
  for (auto _ : state) {
#pragma omp parallel for schedule(static) num_threads(threads)
    for (std::size_t i = 0; i < n; ++i)
      a[i] = b[i] + 3.0 * c[i];
    benchmark::DoNotOptimize(a.data());
  }
  state.counters["GB_per_s"] = benchmark::Counter(static_cast<double>(3 * n * 8) * 1e-9,
                                                  benchmark::Counter::kIsIterationInvariantRate);
}

void BM_MdpPlain(benchmark::State& state) {
  const Mdp& p = mdp(static_cast<int>(state.range(0)));
  std::vector<double> v;
  for (auto _ : state)
    plain_solve(p.plain, p.target, p.safe, 9, v, static_cast<int>(state.range(1)));
  state.counters["nnz_per_s"] = benchmark::Counter(9.0 * static_cast<double>(p.plain.val.size()),
                                                   benchmark::Counter::kIsIterationInvariantRate);
  state.counters["bytes"] = static_cast<double>(p.plain.val.size() * 12 + p.plain.row.size() * 8);
}

void mdp_reach(benchmark::State& state, bool reference) {
  const Mdp& p = mdp(static_cast<int>(state.range(0)));
  ReachAvoidProblem problem(p.kernel, CoveringSequence::constant(CoveringFunction::dense(p.target)),
                            CoveringSequence::constant(CoveringFunction::dense(p.safe)), 9,
                            Direction::Sup);
  SolverSettings settings;
  settings.threads = static_cast<int>(state.range(1));
  settings.stored_values = StoredValues::FirstStage;
  settings.store_policy = false;
  settings.reference_sweep = reference;
  // Same values as the plain loop (checked once, outside the timing).
  std::vector<double> ref;
  plain_solve(p.plain, p.target, p.safe, 9, ref, 2);
  double worst = 0;
  {
    auto r = solve(problem, settings);
    for (std::size_t s = 0; s < ref.size(); ++s)
      worst = std::max(worst, std::abs(ref[s] - r.value.stage(0)[s]));
  }
  for (auto _ : state)
    benchmark::DoNotOptimize(solve(problem, settings).value.stage(0).data());
  state.counters["nnz_per_s"] =
      benchmark::Counter(9.0 * static_cast<double>(p.kernel->num_nonzeros()),
                         benchmark::Counter::kIsIterationInvariantRate);
  state.counters["bytes"] = static_cast<double>(p.kernel->memory_bytes());
  state.counters["max_diff_vs_plain"] = worst;
}

// reach::solve with default settings (the fused sweep) and with its reference loop.
void BM_MdpReach(benchmark::State& state) {
  mdp_reach(state, false);
}
void BM_MdpReachReference(benchmark::State& state) {
  mdp_reach(state, true);
}

// The three ways side by side: 7 rounds, each running the plain loop, the fused sweep and the
// reference loop once (in a rotating order), so that the machine's noise hits all three alike.
// Counters: the median of each, in ms, and the ratios of the medians.
void BM_MdpSideBySide(benchmark::State& state) {
  const Mdp& p = mdp(static_cast<int>(state.range(0)));
  const int threads = static_cast<int>(state.range(1));
  ReachAvoidProblem problem(p.kernel, CoveringSequence::constant(CoveringFunction::dense(p.target)),
                            CoveringSequence::constant(CoveringFunction::dense(p.safe)), 9,
                            Direction::Sup);
  SolverSettings fused;
  fused.threads = threads;
  fused.stored_values = StoredValues::FirstStage;
  fused.store_policy = false;
  SolverSettings reference = fused;
  reference.reference_sweep = true;
  std::vector<double> times[3];
  std::vector<double> v;
  auto timed = [](auto&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  for (auto _ : state) {
    for (int round = 0; round < 7; ++round)
      for (int j = 0; j < 3; ++j) {
        const int which = (round + j) % 3;
        times[which].push_back(timed([&] {
          if (which == 0)
            plain_solve(p.plain, p.target, p.safe, 9, v, threads);
          else
            benchmark::DoNotOptimize(
                solve(problem, which == 1 ? fused : reference).value.stage(0).data());
        }));
      }
  }
  double median[3];
  for (int i = 0; i < 3; ++i) {
    std::sort(times[i].begin(), times[i].end());
    median[i] = times[i][times[i].size() / 2];
  }
  state.counters["plain_ms"] = median[0];
  state.counters["fused_ms"] = median[1];
  state.counters["reference_ms"] = median[2];
  state.counters["fused_vs_plain"] = median[0] / median[1];
  state.counters["reference_vs_plain"] = median[0] / median[2];
  state.counters["nnz_per_s"] =
      9.0 * static_cast<double>(p.kernel->num_nonzeros()) / (median[1] * 1e-3);
}

Registry& registry() {
  static Registry r = builtin_registry();
  return r;
}

nlohmann::json spec_json(const char* relative) {
  std::ifstream in(std::filesystem::path(REACH_SOURCE_DIR) / relative);
  return nlohmann::json::parse(in);
}

LoadedProblem load(const nlohmann::json& j) {
  BuildOptions o;
  o.memory_limit_bytes = 1e12;
  return load_problem(JsonDocument::parse(j.dump(), "bench"), registry(), nullptr, o);
}

// Whole solve from the spec: build (kernel) + DP, as `reach solve` does.
void run_spec(benchmark::State& state, nlohmann::json j, double work_per_solve_hint) {
  double work = work_per_solve_hint, bytes = 0;
  for (auto _ : state) {
    auto p = load(j);
    SolverSettings s = p.spec.settings;
    s.threads = static_cast<int>(state.range(0));
    auto r = solve(p, s);
    benchmark::DoNotOptimize(r.value.stage(0).data());
    if (const auto* f = dynamic_cast<const FactoredKernel*>(&p.built.problem->kernel())) {
      work = f->multiply_adds_per_sweep() * static_cast<double>(p.built.problem->horizon());
      bytes = f->table_bytes();
    } else {
      work = static_cast<double>(p.built.problem->explicit_kernel()->num_nonzeros()) *
             static_cast<double>(p.built.problem->horizon());
      bytes = p.built.problem->kernel().stored_bytes();
    }
    state.counters["V0"] = r.value.stage(0)[static_cast<std::size_t>(
        p.built.description.initial_states.empty() ? 0
                                                   : p.built.description.initial_states[0].state)];
  }
  state.counters["nnz_per_s"] = benchmark::Counter(work, benchmark::Counter::kIsRate);
  state.counters["bytes"] = bytes;
}

void BM_Cube3dFactored(benchmark::State& state) {
  auto j = spec_json("bench/specs/cube3d_gaussian.json");
  j["model"]["kernel"] = "factored";
  run_spec(state, j, 0);
}

void BM_Cube3dSparse(benchmark::State& state) {
  auto j = spec_json("bench/specs/cube3d_gaussian.json");
  j["model"]["kernel"] = "sparse";  // truncation 1e-5 as in the spec (exact would be 25.8 GiB)
  run_spec(state, j, 0);
}

void BM_Grid200(benchmark::State& state) {
  auto j = spec_json("bench/specs/grid200_factored.json");
  run_spec(state, j, 0);
}

// The build on `threads` threads (1: the reference, the sequential loop's work).
void BM_Bas4dBuild(benchmark::State& state) {
  auto j = spec_json("examples/arch/bas4d_sigma_variance.json");
  j["model"]["kernel"] = "sparse";
#ifdef _OPENMP
  const int before = omp_get_max_threads();
  omp_set_num_threads(static_cast<int>(state.range(0)));
#endif
  for (auto _ : state) {
    auto p = load(j);
    benchmark::DoNotOptimize(p.built.problem.get());
    state.counters["nnz"] = static_cast<double>(p.built.problem->explicit_kernel()->num_nonzeros());
  }
#ifdef _OPENMP
  omp_set_num_threads(before);
#endif
}

}  // namespace

BENCHMARK(BM_Stream)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MdpPlain)
    ->ArgsProduct({{0, 60}, {1, 2}})
    ->ArgNames({"band", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_MdpReach)
    ->ArgsProduct({{0, 60}, {1, 2}})
    ->ArgNames({"band", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_MdpReachReference)
    ->ArgsProduct({{0, 60}, {1, 2}})
    ->ArgNames({"band", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_MdpSideBySide)
    ->ArgsProduct({{0, 60, -1}, {1, 2}})
    ->ArgNames({"band", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_Cube3dFactored)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_Cube3dSparse)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_Grid200)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
BENCHMARK(BM_Bas4dBuild)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
