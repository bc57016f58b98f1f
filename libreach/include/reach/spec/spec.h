// SPDX-License-Identifier: Apache-2.0
// The read stage: a problem spec file -> a typed Spec (docs/spec.md).
//
// read_spec() parses the JSON, loads the plugins the spec names (through the loader, if one is
// given), and checks every node against its registry entry's parameter schema: unknown keys,
// missing keys, wrong types and values out of range are SpecErrors naming the file, the JSON
// pointer and what was expected. Every choice of the top level is an enum class. Typed nodes
// (model, sets, noise, dynamics, plugin sections) stay JSON nodes, already checked, until the
// build stage hands each to its entry's factory (build/problem_builder.h).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "reach/core/direction.h"
#include "reach/json/json_node.h"
#include "reach/json/parameter.h"
#include "reach/plugin/registry.h"
#include "reach/problem/objective.h"
#include "reach/solve/solver_settings.h"

namespace reach {

class PluginLoader;

/// The version of the spec format this libreach reads ("spec_version"; a missing key means 1,
/// a newer version is refused).
inline constexpr Index kSpecVersion = 1;

inline constexpr std::pair<std::string_view, Direction> kDirectionNames[] = {
    {"max", Direction::Sup}, {"min", Direction::Inf}};

struct ObjectiveSpec {
  Objective kind = Objective::ReachAvoid;
  Direction direction = Direction::Sup;
  Index horizon = 0;
  bool unbounded = false;          ///< "horizon": "unbounded" (then horizon is 0)
  std::optional<JsonNode> target;  ///< a set node (reach, reach_avoid)
  std::optional<JsonNode> safe;    ///< a set node (reach_avoid, safety)
  JsonNode node;                   ///< /objective (blamed for a target outside the safe set)
};

struct Spec {
  std::string file;    ///< as given (for messages)
  std::string sha256;  ///< of the file's bytes (provenance)
  std::string name;    ///< "name", or the file stem
  std::string description;
  std::vector<std::string> plugins;  ///< "plugin", in order
  JsonNode model;                    ///< a model node (registry kind "model")
  const TypeEntry* model_type = nullptr;
  ObjectiveSpec objective;
  std::vector<std::pair<std::string, JsonNode>> named_sets;  ///< "sets", in file order
  std::vector<JsonNode> initial_states;                      ///< "report/initial_states"
  /// Plugin sections ("NAME": {...}), one per plugin that registers a section type.
  std::vector<std::pair<std::string, JsonNode>> sections;
  /// "solver/type" (default "backward_recursion"; "policy_iteration" for unbounded horizons)
  const TypeEntry* solver = nullptr;
  std::optional<JsonNode> solver_node;  ///< "solver", if given (blamed for its refusals)
  SolverSettings settings;              ///< "solver" and "output" (what to store)
  std::string output_directory;         ///< "output/directory" (the CLI's -o overrides it)
};

/// Reads and checks a spec. With a loader, plugins the spec names are loaded into its registry
/// (PluginError if one cannot be); without one, they must be registered in `registry` already.
Spec read_spec(const JsonDocument& document, Registry& registry, PluginLoader* loader = nullptr);

/// The parameters of the spec's fixed parts (top level, objective types, report, output), the
/// same tables the reader checks with and the schema generator describes.
struct DocumentSchema {
  std::vector<Parameter> top_level;
  std::vector<std::pair<Objective, std::vector<Parameter>>> objectives;
  std::vector<Parameter> report;
  std::vector<Parameter> output;
};
const DocumentSchema& document_schema();

/// Checks a node of `kind` (an object with a registered "type") and everything nested in it.
/// Only built-in types and those of `plugins` (the plugins the spec names) may be used, so a
/// spec reads the same whatever else the host has registered.
void check_typed_node(const Registry& registry, const std::vector<std::string>& plugins,
                      TypeKind kind, const JsonNode& node);

}  // namespace reach
