// SPDX-License-Identifier: Apache-2.0
// The four stages in one place, for programs that run them in order (the reach command, the
// tests, the bindings):
//   read   read_spec()       (io/spec.h)              JSON -> typed Spec
//   build  build_problem()   (build/problem_builder.h) Spec -> BuiltProblem
//   solve  solve()           here: the spec's solver, made by its registry entry
//   write  write_result()    (io/result_writer.h)     problem, result, provenance -> files
#pragma once

#include <filesystem>

#include "reach/assemble/problem_builder.h"
#include "reach/output/result_writer.h"
#include "reach/solve/solver.h"
#include "reach/spec/spec.h"

namespace reach {

struct LoadedProblem {
  Spec spec;
  BuiltProblem built;
  double read_seconds = 0;
};

/// read + build.
LoadedProblem load_problem(const JsonDocument& document, Registry& registry,
                           PluginLoader* loader = nullptr, const BuildOptions& options = {});
LoadedProblem load_problem(const std::filesystem::path& path, Registry& registry,
                           PluginLoader* loader = nullptr, const BuildOptions& options = {});

/// Solves with the spec's solver and settings (through the registry entry that read chose).
SolveResult solve(const LoadedProblem& loaded, const ProgressObserver& observer = {});
/// Same with other settings (e.g. a policy forced on for simulation).
SolveResult solve(const LoadedProblem& loaded, const SolverSettings& settings,
                  const ProgressObserver& observer = {});

/// The provenance record of a loaded problem.
Provenance provenance(const LoadedProblem& loaded, const Registry& registry);

/// Writes the result directory of a solved problem.
void write_result(const std::filesystem::path& directory, const LoadedProblem& loaded,
                  const SolveResult& result, const Registry& registry);

}  // namespace reach
