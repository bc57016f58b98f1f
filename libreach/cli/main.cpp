// SPDX-License-Identifier: Apache-2.0
// The `reach` command: read, build, solve and write a problem spec; simulate; print the JSON
// Schema and the type docs from the registry. Plugins are loaded at run time (plugin/host.h):
// the spec's "plugin" names, or --plugin FILE. Thin by design: all work is in libreach; this
// file maps error types to exit codes (docs/cli.md).
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.h"
#include "plugin_check.h"
#include "reach/core/error.h"
#include "reach/core/version.h"
#include "reach/spec/schema.h"

namespace {

using namespace reach::cli;

// Every plugin on the search path; one that is refused is skipped with a warning, so that the
// others are still described (issue 29: one bad file made the whole command fail).
void load_all_plugins(Host& host) {
  for (const auto& path : host.loader.available()) {
    const std::string stem = path.stem().string().substr(std::string("reach-plugin-").size());
    if (host.registry.plugin(stem) != nullptr) continue;
    try {
      host.loader.load_file(path);
    } catch (const reach::PluginError& e) {
      std::fprintf(stderr, "reach: warning: skipped plugin %s: %s\n", path.string().c_str(),
                   e.what());
    }
  }
}

int cmd_schema(Host& host, bool all_plugins) {
  if (all_plugins) load_all_plugins(host);
  std::printf("%s\n", reach::spec_json_schema(host.registry).dump(1).c_str());
  return kOk;
}

int cmd_describe(Host& host, bool all_plugins, bool markdown, const std::string& kind,
                 const std::string& name) {
  if (all_plugins) load_all_plugins(host);
  if (markdown) {
    std::printf("%s", reach::types_markdown(host.registry).c_str());
    return kOk;
  }
  std::optional<reach::TypeKind> k;
  if (!kind.empty()) {
    k = reach::type_kind_from_string(kind);
    if (!k) {
      std::string known;
      for (const auto& [n, v] : reach::kTypeKindNames)
        known += (known.empty() ? "" : ", ") + std::string(n);
      std::fprintf(stderr, "reach: unknown kind '%s' (known: %s)\n", kind.c_str(), known.c_str());
      return kUsage;
    }
  }
  try {
    std::printf("%s", reach::describe_types(host.registry, k, name).c_str());
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "reach: %s\n", e.what());
    return kUsage;
  }
  return kOk;
}

// CLI11's Range lets NaN through (each comparison with it is false), and its unsigned
// conversions read "-1" as 2^64 - 1 and saturate on overflow (issue 30): these checks refuse
// both, naming what is valid.
CLI::Validator finite_in(double lo, double hi, const std::string& range) {
  return CLI::Validator(
      [lo, hi, range](std::string& s) -> std::string {
        std::size_t used = 0;
        double v = std::nan("");
        try {
          v = std::stod(s, &used);
        } catch (const std::exception&) {
          used = 0;  // not a number, or out of double's range (1e-400, 1e400)
        }
        if (used != s.size() || !std::isfinite(v) || v < lo || v > hi)
          return "expected a finite number in " + range + ", got " + s;
        return "";
      },
      "in " + range);
}

// A whole number of 0 to 2^64 - 1 (--seed, --initial-state), or with a unit (--max-spec-size).
CLI::Validator unsigned_whole() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        std::size_t i = 0;
        while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i])))
          ++i;
        if (i < s.size() && s[i] == '-') return "must not be negative, got '" + s + "'";
        std::uint64_t v = 0;
        const auto [end, ec] = std::from_chars(s.data() + i, s.data() + s.size(), v);
        if (ec == std::errc::result_out_of_range)
          return "must be at most 18446744073709551615 (2^64 - 1), got '" + s + "'";
        if (ec != std::errc() || end == s.data() + i)
          return "expected a whole number, got '" + s + "'";
        return "";
      },
      "");
}

// An empty -o would write nothing (solve) or hidden files ".tra", ".lab" (export).
const CLI::Validator kNonEmptyName(
    [](std::string& s) -> std::string {
      return s.empty() ? "the name is empty (give a directory or file prefix)" : "";
    },
    "");

// Every option of every command.
struct Options {
  std::string spec_file, out_dir, kind, type_name;
  std::vector<std::string> plugin_files;
  bool quiet = false, finite = false, all_plugins = false, markdown = false;
  reach::Index episodes = 100000;
  std::uint64_t seed = 1;
  ImportRequest import;
  StoreRequest store;
  std::string export_prefix, export_format = "prism", export_encoding = "auto";
  reach::Index export_initial = -1;
  reach::cli::PluginCheckOptions plugin_check;
  std::uint64_t max_spec_bytes = reach::JsonDocument::kDefaultMaxLoadBytes;
};

struct Commands {
  CLI::App *solve, *check, *exporter, *simulate, *schema, *describe, *plugin_check;
};

// --prism / --mm with --property stand for a spec (reach solve, check, export).
void add_import_options(CLI::App* cmd, ImportRequest& import) {
  cmd->add_option("--prism", import.prism,
                  "an explicit model instead of a spec: M.tra [M.lab] (PRISM's or Storm's "
                  "format)")
      ->expected(1, 2)
      ->type_name("TRA [LAB]");
  cmd->add_option("--mm", import.matrix_market,
                  "a Matrix Market kernel instead of a spec: K.mtx GROUPS.mtx")
      ->expected(2)
      ->type_name("MTX GROUPS");
  cmd->add_option("--labels", import.labels, "the .lab file (with --mm, or --prism TRA)");
  cmd->add_option("--states", import.states, "the .sta file (with --prism)");
  cmd->add_option("--format", import.format, "the dialect of --prism files")
      ->check(CLI::IsMember({"auto", "prism", "storm"}));
  cmd->add_option("--property", import.property,
                  "with --prism or --mm: P{max,min}=? [ a U<=k b ], [ F<=k b ], [ G<=k a ] "
                  "(no bound: unbounded horizon)");
  cmd->add_flag("--normalize", import.normalize,
                "divide each imported choice by its sum (before the tolerance check)");
  cmd->add_option("--sum-tolerance", import.sum_tolerance,
                  "a choice must have |sum - 1| <= this (default 1e-5, PRISM's)")
      ->check(finite_in(0.0, 0.5, "[0, 0.5]"));
  // reach check needs no property: without one it checks the model alone.
  if (cmd->get_name() == "check")
    cmd->preparse_callback([&import](std::size_t) { import.model_only = true; });
}

// What a solve keeps (reach solve), and so what the memory estimate counts (reach check too).
void add_store_options(CLI::App* cmd, StoreRequest& store) {
  std::vector<std::string> values;
  for (const auto& [name, v] : reach::kStoredValuesNames)
    values.emplace_back(name);
  cmd->add_option("--values", store.values,
                  "which value functions to keep: all_stages (V_0..V_N) or first_stage (V_0 "
                  "only); overrides output.values")
      ->check(CLI::IsMember(values));
  cmd->add_flag("--no-policy", store.no_policy, "keep no policy; overrides output.policy");
}

CLI::App* add_solve(CLI::App& app, Options& o) {
  auto* solve = app.add_subcommand("solve", "Solve a problem spec and optionally write results");
  solve->add_option("spec", o.spec_file, "problem spec (JSON)");
  add_import_options(solve, o.import);
  solve->add_option("--solver", o.import.solver,
                    "with --prism or --mm: policy_iteration (default for unbounded), "
                    "interval_iteration, backward_recursion (default for bounded)");
  solve
      ->add_option("--precision", o.import.precision,
                   "with --solver interval_iteration: the precision (default 1e-6)")
      ->check(finite_in(1e-15, 0.5, "[1e-15, 0.5]"));  // the spec's range (solver_settings.h)
  solve
      ->add_option("-o,--output", o.out_dir,
                   "result directory (summary.json, values.npy, policy.npy); overrides "
                   "output.directory")
      ->check(kNonEmptyName);
  solve->add_flag("--allow-output-outside", o.store.allow_output_outside,
                  "let the spec's output.directory lie outside the current directory (-o may "
                  "always)");
  solve->add_flag("-q,--quiet", o.quiet, "print nothing on success");
  add_store_options(solve, o.store);
  solve->add_flag("--bounds", o.store.bounds,
                  "grid models: also guaranteed lower and upper bounds on the continuous "
                  "system's value (values_lower.npy, values_upper.npy; the policy is the one "
                  "certified for the lower bound); the solver becomes interval_bounds "
                  "(docs/bounds.md)");
  return solve;
}

CLI::App* add_export(CLI::App& app, Options& o) {
  auto* exporter = app.add_subcommand(
      "export",
      "Write a problem as PRISM/Storm explicit files (with the property) or Matrix Market");
  exporter->add_option("spec", o.spec_file, "problem spec (JSON)");
  add_import_options(exporter, o.import);
  exporter
      ->add_option("-o,--output", o.export_prefix,
                   "file prefix: PREFIX.tra, .lab, .sta, .props (or PREFIX.mtx, "
                   "PREFIX.groups.mtx)")
      ->required()
      ->check(kNonEmptyName);
  exporter->add_option("--to", o.export_format, "prism, storm or matrix_market")
      ->check(CLI::IsMember({"prism", "storm", "matrix_market"}));
  exporter
      ->add_option("--encoding", o.export_encoding,
                   "how covering functions become an MDP (docs/interchange.md): auto, labels, "
                   "absorbing, time_expanded")
      ->check(CLI::IsMember({"auto", "labels", "absorbing", "time_expanded"}));
  exporter
      ->add_option("--initial-state", o.export_initial,
                   "label only this state (an index) \"init\", instead of the spec's report "
                   "states (PRISM prints the value of one initial state)")
      ->check(unsigned_whole());  // the default -1 stands for none
  return exporter;
}

Commands add_commands(CLI::App& app, Options& o) {
  app.add_option("--plugin", o.plugin_files,
                 "load this plugin library (repeatable); specs' \"plugin\" names are found on "
                 "REACH_PLUGIN_PATH, <libdir>/reach/plugins and the build tree")
      ->type_name("FILE");
  Commands c{};
  c.solve = add_solve(app, o);
  c.check = app.add_subcommand("check", "Validate a spec; print sizes and a memory estimate");
  c.check->add_option("spec", o.spec_file, "problem spec (JSON)");
  add_import_options(c.check, o.import);
  add_store_options(c.check, o.store);
  c.exporter = add_export(app, o);
  c.simulate = app.add_subcommand(
      "simulate", "Solve, then Monte Carlo the optimal policy from each initial state");
  c.simulate->add_option("spec", o.spec_file, "problem spec (JSON)")->required();
  c.simulate->add_option("--episodes", o.episodes, "episodes per initial state")
      ->check(CLI::Range(static_cast<reach::Index>(1), static_cast<reach::Index>(1'000'000'000)));
  c.simulate->add_option("--seed", o.seed, "random seed (0 to 2^64 - 1)")->check(unsigned_whole());
  c.simulate->add_flag("--finite", o.finite,
                       "sample the finite (gridded) model instead of the continuous one");
  c.schema = app.add_subcommand(
      "schema", "Print the JSON Schema of specs, generated from the registered types");
  c.schema->add_flag("--all-plugins", o.all_plugins, "load every plugin on the search path first");
  c.describe = app.add_subcommand("describe", "Document the spec types: kinds, types, parameters");
  c.describe->add_option("kind", o.kind, "model, dynamics, noise, set, solver or section");
  c.describe->add_option("name", o.type_name, "a type of that kind");
  c.describe->add_flag("--all-plugins", o.all_plugins,
                       "load every plugin on the search path first");
  c.describe->add_flag("--markdown", o.markdown,
                       "print the reference page of every type (docs/types.md)");
  c.plugin_check = reach::cli::add_plugin_check(app, o.plugin_check);
  // A spec file is read whole; the cap keeps /dev/zero or a stray log from filling memory.
  for (CLI::App* cmd : {c.solve, c.check, c.exporter, c.simulate})
    cmd->add_option("--max-spec-size", o.max_spec_bytes,
                    "refuse a spec file larger than this (default 64MiB; units b, kb, kib, mb, "
                    "mib, gb, gib)")
        ->transform(CLI::AsSizeValue(true))
        ->transform(unsigned_whole())  // inserted first by CLI11: it sees the text as typed
        ->type_name("BYTES");
  return c;
}

int run(const Commands& c, Options& o) {
  reach::JsonDocument::set_max_load_bytes(o.max_spec_bytes);
  Host host(o.plugin_files);
  if ((*c.solve || *c.check || *c.exporter) && o.import.active() && !o.spec_file.empty()) {
    std::fprintf(stderr, "reach: give a spec file or --prism/--mm, not both\n");
    return kUsage;
  }
  if (*c.solve) return cmd_solve(host, o.spec_file, o.import, o.out_dir, o.quiet, o.store);
  if (*c.check) return cmd_check(host, o.spec_file, o.import, o.store);
  if (*c.exporter)
    return cmd_export(host, o.spec_file, o.import, o.export_prefix, o.export_format,
                      o.export_encoding, o.export_initial);
  if (*c.simulate) return cmd_simulate(host, o.spec_file, o.episodes, o.seed, o.finite);
  if (*c.schema) return cmd_schema(host, o.all_plugins);
  if (*c.describe) return cmd_describe(host, o.all_plugins, o.markdown, o.kind, o.type_name);
  if (*c.plugin_check) return reach::cli::cmd_plugin_check(host.loader, o.plugin_check);
  return kUsage;
}

// Output lost to a full disk (/dev/full) is an I/O error, not a silent exit 0 (issue 30).
int checked_stdout(int code) {
  std::cout.flush();
  errno = 0;
  const bool flushed = std::fflush(stdout) == 0;
  const int err = errno;
  if (flushed && !std::ferror(stdout) && std::cout.good()) return code;
  std::fprintf(stderr, "reach: I/O error: writing to standard output failed: %s\n",
               flushed ? "some output is lost" : std::strerror(err));
  return code == kOk ? reach::error_code_info(reach::ErrorCode::Io).exit_code : code;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"reach: stochastic reachability of discrete-time stochastic hybrid systems"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "reach " + reach::library_version());
  Options options;
  const Commands commands = add_commands(app, options);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return checked_stdout(code == 0 ? kOk : kUsage);
  }
  try {
    return checked_stdout(run(commands, options));
  } catch (const reach::Error& e) {
    // One table maps every error to its label and exit code (core/error.h).
    const std::string_view label = e.label();
    std::cerr << "reach: " << label << (label.empty() ? "" : ": ") << e.what() << "\n";
    return reach::error_code_info(e.code()).exit_code;
  } catch (const std::bad_alloc&) {
    std::cerr << "reach: out of memory\n";
    return reach::error_code_info(reach::ErrorCode::OutOfMemory).exit_code;
  } catch (const std::exception& e) {
    std::cerr << "reach: internal error: " << e.what() << "\n";
    return reach::error_code_info(reach::ErrorCode::Internal).exit_code;
  }
}
