// SPDX-License-Identifier: Apache-2.0
// The one registry of spec types: (kind, name) -> {factory, parameter schema, docs}.
//
// Every type a spec can name is an entry here: the models ("explicit", "grid"), dynamics
// ("affine", "expression"), noise ("gaussian", ...), sets ("box", "union", "random_ball", ...),
// solvers ("backward_recursion") and plugin sections ("surveillance"). The built-in types are
// registered by register_builtin_types() (build/builtin_types.h) through the same add() a plugin
// calls: there is no second path. A plugin is a shared library whose entry point receives a
// Registry (author.h).
//
// Factories run in the build stage, on a node the reader has already checked against the
// entry's parameters; they read values with JsonNode's accessors (errors name the pointer).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "reach/json/json_node.h"
#include "reach/json/parameter.h"
#include "reach/model/action_space.h"
#include "reach/model/dynamics.h"
#include "reach/model/noise.h"
#include "reach/plugin/build_context.h"
#include "reach/plugin/model_definition.h"
#include "reach/sets/state_set.h"
#include "reach/solve/solver.h"
#include "reach/space/grid.h"

namespace reach {

/// Version of the registry and factory interfaces. A plugin built against another version is
/// refused (its entry point returns its own version, and registers nothing).
inline constexpr int kPluginAbiVersion = 4;

enum class TypeKind { Model, Dynamics, NoiseDistribution, Set, Solver, Section };
inline constexpr std::pair<std::string_view, TypeKind> kTypeKindNames[] = {
    {"model", TypeKind::Model},
    {"dynamics", TypeKind::Dynamics},
    {"noise", TypeKind::NoiseDistribution},
    {"set", TypeKind::Set},
    {"solver", TypeKind::Solver},
    {"section", TypeKind::Section}};
std::string_view to_string(TypeKind kind);
std::optional<TypeKind> type_kind_from_string(std::string_view name);

/// What a dynamics factory sees of the model: the grid's axes and the actions' inputs.
struct DynamicsContext {
  const Grid& grid;
  const ActionSpace& actions;
  BuildContext& build;
};

using ModelFactory =
    std::function<std::shared_ptr<const ModelDefinition>(const JsonNode&, BuildContext&)>;
using DynamicsFactory =
    std::function<std::shared_ptr<const Dynamics>(const JsonNode&, const DynamicsContext&)>;
/// `dimension`: the number of state axes the noise acts on.
using NoiseFactory = std::function<Noise(const JsonNode&, Index dimension)>;
using SetFactory = std::function<StateSetPtr(const JsonNode&, BuildContext&)>;
using SolverFactory = std::function<std::shared_ptr<const Solver>()>;
/// A plugin's top-level section, configured once per spec after the model is built.
using SectionFactory =
    std::function<std::shared_ptr<SectionInstance>(const JsonNode&, BuildContext&)>;
using Factory = std::variant<ModelFactory, DynamicsFactory, NoiseFactory, SetFactory, SolverFactory,
                             SectionFactory>;

struct TypeEntry {
  TypeKind kind = TypeKind::Set;
  std::string name;     ///< the "type" string in JSON (the plugin name for sections)
  std::string summary;  ///< one line
  std::vector<Parameter> parameters;
  /// Groups of keys of which exactly one must be present (e.g. sigma | variance | covariance).
  std::vector<std::vector<std::string>> exactly_one_of;
  Factory factory;
  std::string provider;  ///< "builtin" or the plugin's name (filled in by the registry)

  const Parameter* parameter(std::string_view key) const;
};

struct PluginInfo {
  std::string name;         ///< what specs write in "plugin"
  std::string description;  ///< one line
  std::string version;
  std::string path;  ///< the shared library it came from ("" if linked in)
};

class Registry {
 public:
  /// Declares the plugin whose types follow; add() marks them as its own.
  void add_plugin(PluginInfo info);
  /// Adds a type. Throws PluginError if (kind, name) exists already, the factory does not match
  /// the kind, or a parameter is declared twice.
  void add(TypeEntry entry);
  /// Adds everything `other` holds (all or nothing: a clash adds none).
  void merge(Registry&& other);

  const TypeEntry* find(TypeKind kind, std::string_view name) const;
  /// Entries of one kind, by name.
  std::vector<const TypeEntry*> entries(TypeKind kind) const;
  std::vector<const TypeEntry*> all() const;
  /// The names of one kind, quoted and comma-separated, for messages.
  std::string names(TypeKind kind) const;

  const PluginInfo* plugin(std::string_view name) const;
  std::vector<const PluginInfo*> plugins() const;

 private:
  std::map<std::pair<TypeKind, std::string>, TypeEntry, std::less<>> entries_;
  std::map<std::string, PluginInfo, std::less<>> plugins_;
  std::string current_provider_ = "builtin";
};

}  // namespace reach
