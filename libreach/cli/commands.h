// SPDX-License-Identifier: Apache-2.0
// What the `reach` commands share: the run's registry, the options that stand for a spec
// (--prism/--mm), and the commands themselves, one file each (docs/cli.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "reach/builtin/builtin_types.h"
#include "reach/pipeline.h"
#include "reach/plugin/host.h"

namespace reach::cli {

// 0 and usage; every other exit code is its error's (core/error.h, kErrorCodes).
constexpr int kOk = 0;
constexpr int kUsage = 2;

// The registry of this run: the built-in types, then the plugins named with --plugin.
struct Host {
  reach::Registry registry = reach::builtin_registry();
  reach::PluginLoader loader{registry};
  explicit Host(const std::vector<std::string>& plugin_files) {
    for (const auto& f : plugin_files)
      loader.load_file(f);
  }
};

struct ImportRequest {
  std::vector<std::string> prism;          // TRA [LAB]
  std::vector<std::string> matrix_market;  // MTX GROUPS
  std::string labels, states, format = "auto", property, solver;
  double precision = 0;
  double sum_tolerance = -1;  // --sum-tolerance (negative: the spec's default)
  bool normalize = false;
  bool model_only = false;  // reach check: without --property, the model alone is checked
  bool active() const { return !prism.empty() || !matrix_market.empty(); }
};

// What the command line overrides of the spec's "output" settings.
struct StoreRequest {
  std::string values;  // "", or a StoredValues name
  bool no_policy = false;
  bool bounds = false;                // --bounds: the interval_bounds solver
  bool allow_output_outside = false;  // --allow-output-outside: the spec's output.directory
};

/// Progress on stderr only when it is a terminal and the run is not quiet.
bool show_progress(bool quiet);
reach::BuildOptions build_options(bool quiet, bool build_kernel = true);
/// The problem a command works on: the spec file, or the imported model and property.
reach::LoadedProblem load(Host& host, const std::string& file, const ImportRequest& import,
                          const reach::BuildOptions& options);

int cmd_check(Host& host, const std::string& file, const ImportRequest& import,
              const StoreRequest& store);
int cmd_solve(Host& host, const std::string& file, const ImportRequest& import, std::string out_dir,
              bool quiet, const StoreRequest& store);
int cmd_simulate(Host& host, const std::string& file, reach::Index episodes, std::uint64_t seed,
                 bool finite);
int cmd_export(Host& host, const std::string& file, const ImportRequest& import,
               const std::string& prefix, const std::string& format, const std::string& encoding,
               reach::Index only_initial);

}  // namespace reach::cli
