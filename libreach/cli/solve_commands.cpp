// SPDX-License-Identifier: Apache-2.0
// reach check, solve and simulate, and what they print.
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "reach/core/error.h"
#include "reach/core/memory.h"
#include "reach/interchange/property.h"
#include "reach/output/atomic_directory.h"
#include "reach/sim/continuous_simulation.h"
#include "reach/sim/monte_carlo.h"

namespace reach::cli {

namespace {

void print_header(const reach::LoadedProblem& p) {
  const auto& b = p.built;
  std::printf("%s: %s, optimize %s, horizon N = ", p.spec.name.c_str(),
              std::string(reach::to_string(b.objective)).c_str(),
              std::string(reach::to_string(b.direction)).c_str());
  if (p.spec.objective.unbounded)
    std::printf("unbounded\n");
  else
    std::printf("%lld\n", static_cast<long long>(b.horizon));
  if (const reach::GridModel* g = b.model->grid_model()) {
    std::printf("grid:");
    for (const auto& ax : g->grid.axes())
      std::printf(" %s %lld", ax.name().c_str(), static_cast<long long>(ax.size()));
    std::printf(" cells");
    if (g->num_modes() > 1) std::printf(", %lld modes", static_cast<long long>(g->num_modes()));
    std::printf(", %lld actions\n", static_cast<long long>(g->actions.size()));
  }
}

void print_kernel(const reach::LoadedProblem& p) {
  const auto& b = p.built;
  const reach::KernelOperator& kernel = b.problem->kernel();
  std::printf("model: %s, %lld states, %lld actions, %s\n", b.model->type().c_str(),
              static_cast<long long>(kernel.num_states()),
              static_cast<long long>(kernel.num_actions()), kernel.summary().c_str());
  const reach::TransitionKernel* k = b.problem->explicit_kernel();
  if (k == nullptr) {
    std::printf("absorbed at most %.3g per row (counts as failure)\n",
                kernel.deficit().max_row_deficit);
    std::printf("built the kernel in %.3f s, covering functions in %.3f s\n",
                b.timings.kernel_seconds, b.timings.covering_seconds);
    return;
  }
  if (b.model->grid_model()) {
    const auto& r = b.kernel_report;
    std::printf(
        "truncation %.3g: dropped at most %.3g per row (%.3g in all); absorbed at most "
        "%.3g per row; both count as failure\n",
        r.truncation, r.max_row_dropped, r.total_dropped, r.max_row_absorbed);
    if (r.max_row_integration_error > 0)
      std::printf("integration error (correlated noise) at most %.3g per row\n",
                  r.max_row_integration_error);
    std::printf("built kernel in %.3f s, covering functions in %.3f s\n", b.timings.kernel_seconds,
                b.timings.covering_seconds);
  } else if (k->deficit().rows_with_deficit > 0) {
    std::printf("lost mass: %lld rows lose probability (at most %.3g), counted as failure\n",
                static_cast<long long>(k->deficit().rows_with_deficit),
                k->deficit().max_row_deficit);
  }
}

reach::ProgressObserver observer(bool quiet) {
  if (!show_progress(quiet)) return {};
  return [](const reach::StageProgress& p) {
    std::fprintf(stderr, "\rdynamic programming: stage %lld of %lld",
                 static_cast<long long>(p.horizon - p.stage), static_cast<long long>(p.horizon));
    if (p.stage == 0) std::fprintf(stderr, "\n");
    return true;
  };
}

void print_values(const reach::LoadedProblem& p, const reach::SolveResult& result) {
  auto v0 = result.value.stage(0);
  const auto& d = p.built.description;
  for (const auto& s : d.initial_states) {
    std::printf("V_0(%s) = %.10f", s.label.c_str(), v0[static_cast<std::size_t>(s.state)]);
    if (const auto& b = result.bounds)
      std::printf("   V_0 ∈ [%.10f, %.10f]", b->lower.stage(0)[static_cast<std::size_t>(s.state)],
                  b->upper.stage(0)[static_cast<std::size_t>(s.state)]);
    if ((p.built.horizon > 0 || p.spec.objective.unbounded) && !result.policy.data().empty())
      std::printf(p.spec.objective.unbounded ? "   mu = %s" : "   mu_0 = %s",
                  d.action_labels[result.policy(0, s.state)].c_str());
    std::printf("\n");
  }
  if (const auto& u = result.unbounded; !u.method.empty()) {
    std::printf(
        "%s: %lld iterations, precision %.3g (%s); graph analysis: %lld states 0, %lld "
        "states 1, %lld left",
        u.method.c_str(), static_cast<long long>(u.iterations), u.precision,
        std::string(u.precision_meaning(false)).c_str(), static_cast<long long>(u.states_zero),
        static_cast<long long>(u.states_one), static_cast<long long>(u.states_maybe));
    if (u.end_components > 0)
      std::printf(", %lld end components collapsed", static_cast<long long>(u.end_components));
    std::printf("\n");
    // The stopping precision asked for, so a value near a threshold is read with it (issue 30).
    if (u.precision_kind == reach::UnboundedReport::Precision::HalfGap)
      std::printf("interval iteration stops at precision %.3g%s: each V_0 is within it\n",
                  p.spec.settings.precision,
                  p.spec.settings.precision == reach::SolverSettings{}.precision
                      ? " (the default; --precision sets it)"
                      : "");
  }
  if (const auto& b = result.bounds)
    std::printf(
        "bounds: %s interval abstraction (%.1f MiB of tables, built in %.3f s, both bounds in "
        "%.3f s); V_0 is the grid value, [lower, upper] holds the continuous system's value; "
        "policy certified for the %s bound\n",
        b->abstraction.c_str(), b->bytes / 1048576.0, b->build_seconds, b->solve_seconds,
        b->certified.c_str());
  std::printf("solved in %.3f ms; peak memory %.0f MiB\n", result.timings.total_seconds * 1e3,
              reach::peak_memory_mib());
}

// P>=p [ ... ] and the like from --property: the states that satisfy it, by PRISM's meaning on
// an MDP (the optimum solved is Pmin for >= and >, Pmax for <= and <).
void print_satisfying(const ImportRequest& import, const reach::SolveResult& result) {
  if (import.property.empty()) return;
  const reach::Property property = reach::parse_property(import.property, "--property");
  if (!property.threshold) return;
  const auto v0 = result.value.stage(0);
  std::vector<std::size_t> states;
  for (std::size_t x = 0; x < v0.size(); ++x)
    if (reach::satisfies(*property.threshold, v0[x])) states.push_back(x);
  std::printf("%s holds (%s %s) in %zu of %zu states:", reach::to_string(property).c_str(),
              property.direction == reach::Direction::Inf ? "Pmin" : "Pmax",
              reach::to_string(*property.threshold).c_str(), states.size(), v0.size());
  constexpr std::size_t kShown = 100;
  for (std::size_t i = 0; i < states.size() && i < kShown; ++i)
    std::printf(" %zu", states[i]);
  std::printf(states.size() > kShown ? " ... (all in values.npy with -o)\n" : "\n");
}

// The estimate counts what the solve keeps (issue 30: --prism solves were refused for every
// value row and the policy whatever --values and --no-policy said).
void keep_what_is_asked(reach::BuildOptions& options, const StoreRequest& store) {
  if (!store.values.empty()) options.stored_values = reach::parse_stored_values(store.values);
  if (store.no_policy) options.store_policy = false;
}

}  // namespace

int cmd_check(Host& host, const std::string& file, const ImportRequest& import,
              const StoreRequest& store) {
  reach::BuildOptions options = build_options(true, false);
  keep_what_is_asked(options, store);
  auto p = load(host, file, import, options);
  if (import.active() && import.property.empty())  // issue 30: check needs no --property
    std::printf("%s: the model alone (no --property given; no objective is checked)\n",
                p.spec.name.c_str());
  else
    print_header(p);
  const auto& m = p.built.memory;
  std::printf("%lld states, %lld actions, %.0f rows, %s%.3g kernel nonzeros\n",
              static_cast<long long>(p.built.model->num_states()),
              static_cast<long long>(p.built.model->actions().size()), m.nonzeros.rows,
              m.nonzeros.exact ? "" : "about ", m.nonzeros.nonzeros);
  if (m.nonzeros.factored_sweep_seconds > 0 || m.nonzeros.factored)
    std::printf(
        "kernel: %s (estimated sweep: sparse %.3g s with %.1f MiB of matrix, factored %.3g s "
        "with %.1f MiB of tables and workspace)\n",
        m.nonzeros.factored ? "factored" : "sparse", m.nonzeros.sparse_sweep_seconds,
        (m.nonzeros.nonzeros * 12 + m.nonzeros.rows * 12) / 1048576.0,
        m.nonzeros.factored_sweep_seconds, m.nonzeros.factored_bytes / 1048576.0);
  std::printf(
      "memory estimate: %.1f MiB (kernel %.1f MiB, values %.1f MiB, policy %.1f MiB, covering "
      "functions %.1f MiB)\n",
      m.total_bytes() / 1048576.0, m.kernel_bytes / 1048576.0, m.value_bytes / 1048576.0,
      m.policy_bytes / 1048576.0, m.covering_bytes / 1048576.0);
  std::printf("spec is valid\n");
  return kOk;
}

int cmd_solve(Host& host, const std::string& file, const ImportRequest& import, std::string out_dir,
              bool quiet, const StoreRequest& store) {
  reach::BuildOptions options = build_options(quiet);
  options.interval_bounds = store.bounds;
  keep_what_is_asked(options, store);
  // A directory reach may not replace is refused before any work (issue 30).
  if (!out_dir.empty()) reach::check_output_directory(out_dir);
  auto p = load(host, file, import, options);
  if (out_dir.empty() && !p.spec.output_directory.empty()) {
    out_dir = p.spec.output_directory;
    reach::check_spec_output_directory(out_dir, p.spec.file, store.allow_output_outside);
    reach::check_output_directory(out_dir);
  }
  if (!quiet) {
    print_header(p);
    print_kernel(p);
  }
  reach::SolverSettings settings = p.spec.settings;
  if (!store.values.empty()) settings.stored_values = *reach::parse_stored_values(store.values);
  if (store.no_policy) settings.store_policy = false;
  auto result = reach::solve(p, settings, observer(quiet));
  if (!quiet) print_values(p, result);
  if (!quiet) print_satisfying(import, result);
  if (!out_dir.empty()) {
    reach::write_result(out_dir, p, result, host.registry);
    if (!quiet) std::printf("results written to %s\n", out_dir.c_str());
  }
  return kOk;
}

int cmd_simulate(Host& host, const std::string& file, reach::Index episodes, std::uint64_t seed,
                 bool finite) {
  reach::BuildOptions options = build_options(true);
  options.store_policy = true;  // simulated below: the estimate counts it
  auto p = reach::load_problem(file, host.registry, &host.loader, options);
  const auto& b = p.built;
  if (b.description.initial_states.empty())
    throw reach::SpecError(p.spec.file, "/report/initial_states",
                           "simulate needs at least one initial state");
  reach::SolverSettings settings = p.spec.settings;
  settings.store_policy = true;
  auto result = reach::solve(p, settings);
  const reach::GridModel* grid = b.model->grid_model();
  const bool continuous = grid != nullptr && !finite;
  std::printf("%s: %lld episodes per initial state, seed %llu, on the %s\n", p.spec.name.c_str(),
              static_cast<long long>(episodes), static_cast<unsigned long long>(seed),
              continuous ? "continuous model" : "finite model");
  for (const auto& s : b.description.initial_states) {
    reach::SimulationResult sim;
    if (continuous) {
      reach::ContinuousSimulationInput in{
          *grid, *b.target_set, *b.safe_set, b.problem->objective(), b.horizon, result.policy};
      sim = reach::simulate_continuous(in, s.point, s.mode, {episodes, seed});
    } else {
      sim = reach::simulate(*b.problem, result.policy, s.state, {episodes, seed});
    }
    double v0 = result.value.stage(0)[static_cast<std::size_t>(s.state)];
    std::printf("%s: V_0 = %.6f   simulated %.6f +- %.6f (%lld/%lld)   difference %+.1f s.e.\n",
                s.label.c_str(), v0, sim.frequency, sim.standard_error,
                static_cast<long long>(sim.successes), static_cast<long long>(sim.episodes),
                sim.standard_error > 0 ? (sim.frequency - v0) / sim.standard_error : 0.0);
  }
  return kOk;
}

}  // namespace reach::cli
