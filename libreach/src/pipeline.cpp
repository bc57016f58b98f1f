// SPDX-License-Identifier: Apache-2.0
#include "reach/pipeline.h"

#include <chrono>

#include "reach/core/error.h"

namespace reach {

LoadedProblem load_problem(const JsonDocument& document, Registry& registry, PluginLoader* loader,
                           const BuildOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  LoadedProblem out{read_spec(document, registry, loader), {}, 0};
  out.read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (options.interval_bounds) out.spec.solver = registry.find(TypeKind::Solver, "interval_bounds");
  out.built = build_problem(out.spec, registry, options);
  return out;
}

LoadedProblem load_problem(const std::filesystem::path& path, Registry& registry,
                           PluginLoader* loader, const BuildOptions& options) {
  return load_problem(JsonDocument::load(path), registry, loader, options);
}

SolveResult solve(const LoadedProblem& loaded, const SolverSettings& settings,
                  const ProgressObserver& observer) {
  REACH_THROW_UNLESS(loaded.built.problem != nullptr, ModelError,
                     "the problem was built without its kernel (BuildOptions::build_kernel)");
  const TypeEntry& entry = *loaded.spec.solver;
  std::shared_ptr<const Solver> solver = std::get<SolverFactory>(entry.factory)();
  if (std::string why = solver->explain_unsupported(*loaded.built.problem); !why.empty())
    throw UnsupportedError("solver '" + entry.name + "': " + why);
  return solver->solve(*loaded.built.problem, settings, observer);
}

SolveResult solve(const LoadedProblem& loaded, const ProgressObserver& observer) {
  return solve(loaded, loaded.spec.settings, observer);
}

Provenance provenance(const LoadedProblem& loaded, const Registry& registry) {
  Provenance p;
  p.spec_file = loaded.spec.file;
  p.spec_sha256 = loaded.spec.sha256;
  p.reach_version = library_version();
  for (const auto& name : loaded.spec.plugins)
    if (const PluginInfo* info = registry.plugin(name))
      p.plugins.push_back({{"name", info->name}, {"version", info->version}, {"path", info->path}});
  p.settings = loaded.spec.settings;
  p.read_seconds = loaded.read_seconds;
  p.model_seconds = loaded.built.timings.model_seconds;
  p.kernel_seconds = loaded.built.timings.kernel_seconds;
  p.covering_seconds = loaded.built.timings.covering_seconds;
  return p;
}

void write_result(const std::filesystem::path& directory, const LoadedProblem& loaded,
                  const SolveResult& result, const Registry& registry) {
  write_result(directory, *loaded.built.problem, loaded.built.description, result,
               provenance(loaded, registry));
}

}  // namespace reach
