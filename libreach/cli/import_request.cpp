// SPDX-License-Identifier: Apache-2.0
// --prism / --mm with --property: a spec for an imported model and a property, built in memory.
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "reach/core/error.h"
#include "reach/interchange/property.h"

namespace reach::cli {

namespace {

reach::JsonDocument import_document(const ImportRequest& r) {
  namespace fs = std::filesystem;
  auto absolute = [](const std::string& f) { return fs::absolute(f).lexically_normal().string(); };
  if (r.property.empty())
    throw reach::SpecError("--property", "",
                           "an imported model needs a property, e.g. --property 'Pmax=? [ "
                           "\"safe\" U<=9 \"target\" ]'");
  const reach::Property property = reach::parse_property(r.property, "--property");
  nlohmann::json model;
  std::string source;
  if (!r.prism.empty()) {
    model = {{"type", "prism"}, {"transitions", absolute(r.prism[0])}, {"format", r.format}};
    if (r.prism.size() > 1) model["labels"] = absolute(r.prism[1]);
    if (!r.labels.empty()) model["labels"] = absolute(r.labels);
    if (!r.states.empty()) model["states"] = absolute(r.states);
    source = r.prism[0];
  } else {
    if (r.matrix_market.size() != 2)
      throw reach::SpecError("--mm", "", "expected two files: the kernel and its row groups");
    model = {{"type", "matrix_market"},
             {"matrix", absolute(r.matrix_market[0])},
             {"row_groups", absolute(r.matrix_market[1])}};
    if (!r.labels.empty()) model["labels"] = absolute(r.labels);
    source = r.matrix_market[0];
  }
  if (r.normalize) model["normalize"] = true;
  nlohmann::json spec = {{"name", fs::path(source).stem().string()},
                         {"description", reach::to_string(property) + " on " + source},
                         {"model", model},
                         {"objective", reach::objective_node(property)}};
  std::string solver = r.solver;
  if (r.precision > 0) {
    // --precision is interval iteration's setting: it chooses that solver if none is named.
    if (solver.empty()) solver = "interval_iteration";
    if (solver != "interval_iteration")
      throw reach::SpecError(
          "--precision", "",
          "--precision is a setting of --solver interval_iteration, not " + solver);
  }
  if (!solver.empty()) spec["solver"] = {{"type", solver}};
  if (r.precision > 0) spec["solver"]["precision"] = r.precision;
  return reach::JsonDocument::parse(spec.dump(),
                                    "property '" + reach::to_string(property) + "' on " + source);
}

}  // namespace

reach::LoadedProblem load(Host& host, const std::string& file, const ImportRequest& import,
                          const reach::BuildOptions& options) {
  if (import.active())
    return reach::load_problem(import_document(import), host.registry, &host.loader, options);
  if (file.empty())
    throw reach::SpecError("", "", "give a spec file, or --prism / --mm with --property");
  return reach::load_problem(file, host.registry, &host.loader, options);
}

bool show_progress(bool quiet) {
  return !quiet && ::isatty(STDERR_FILENO);
}

reach::BuildOptions build_options(bool quiet, bool build_kernel) {
  reach::BuildOptions o;
  o.build_kernel = build_kernel;
  if (show_progress(quiet))
    o.progress = [](const std::string& stage, double f) {
      std::fprintf(stderr, "\r%s: %3.0f%%", stage.c_str(), 100 * f);
      if (f >= 1) std::fprintf(stderr, "\n");
    };
  return o;
}

}  // namespace reach::cli
