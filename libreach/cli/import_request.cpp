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
  if (r.property.empty() && !r.model_only)
    throw reach::SpecError("--property", "",
                           "an imported model needs a property, e.g. --property 'Pmax=? [ "
                           "\"safe\" U<=9 \"target\" ]'");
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
  if (r.sum_tolerance >= 0) model["sum_tolerance"] = r.sum_tolerance;
  nlohmann::json spec = {{"name", fs::path(source).stem().string()}, {"model", model}};
  std::string what = "the model";
  if (r.property.empty()) {
    // reach check without a property: the model alone, under an objective that needs nothing
    // of it (no labels: a model without a .lab has none).
    spec["objective"] = {
        {"type", "reach"}, {"optimize", "max"}, {"horizon", 0}, {"target", {{"type", "nothing"}}}};
  } else {
    const reach::Property property = reach::parse_property(r.property, "--property");
    what = "property '" + reach::to_string(property) + "'";
    spec["objective"] = reach::objective_node(property);
  }
  spec["description"] = what + " on " + source;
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
  // No text round trip: a file name need not be UTF-8, and JSON text must be (issue 30).
  return reach::JsonDocument::from_value(std::move(spec), what + " on " + source);
}

// Choices that sum to less than 1 within the tolerance lose that mass at every step, which an
// unbounded property compounds: G "safe" becomes 0 where PRISM, which takes each choice as
// summing to 1, says 1 (issue 30). Warned on stderr and in the model's report (summary.json).
void warn_about_deficits(reach::LoadedProblem& p) {
  auto& facts = p.built.description.model;
  if (!p.spec.objective.unbounded || !facts.is_object() || !facts.contains("rows_with_deficit"))
    return;
  const auto rows = facts["rows_with_deficit"].get<reach::Index>();
  if (rows == 0) return;
  char text[400];
  std::snprintf(text, sizeof text,
                "%lld choices sum to less than 1 (by at most %.3g, within the sum tolerance): the "
                "missing mass counts as failure at every step, which an unbounded property "
                "compounds (PRISM takes such choices as summing to 1); use --normalize "
                "(\"normalize\": true) to divide each choice by its sum",
                static_cast<long long>(rows), facts["max_row_deficit"].get<double>());
  facts["warnings"].push_back(text);
  std::fprintf(stderr, "reach: warning: %s\n", text);
}

}  // namespace

reach::LoadedProblem load(Host& host, const std::string& file, const ImportRequest& import,
                          const reach::BuildOptions& options) {
  if (!import.active() && file.empty())
    throw reach::SpecError("", "", "give a spec file, or --prism / --mm with --property");
  reach::LoadedProblem p =
      import.active()
          ? reach::load_problem(import_document(import), host.registry, &host.loader, options)
          : reach::load_problem(file, host.registry, &host.loader, options);
  warn_about_deficits(p);
  // X f: the spec's one-step reach of f, with the target emptied at step 0 (issue 30).
  if (import.active() && !import.property.empty())
    p.built.problem =
        reach::next_step_problem(reach::parse_property(import.property), p.built.problem);
  return p;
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
