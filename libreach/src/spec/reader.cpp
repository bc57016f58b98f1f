// SPDX-License-Identifier: Apache-2.0
#include <algorithm>
#include <fstream>
#include <sstream>

#include <openssl/evp.h>

#include "reach/core/error.h"
#include "reach/core/version.h"
#include "reach/plugin/host.h"
#include "reach/spec/spec.h"

namespace reach {

namespace {

constexpr int kMaxNesting = 200;

Parameter optimize_parameter() {
  return {.name = "optimize",
          .type = ParamType::String,
          .required = true,
          .doc = "max: the best policy (sup); min: the worst (inf)",
          .choices = {"max", "min"}};
}
Parameter horizon_parameter() {
  return {
      .name = "horizon",
      .type = ParamType::Any,
      .required = true,
      .doc =
          "the number of steps N (0 to 10^6), or \"unbounded\" (N = infinity: "
          "time-invariant sets, random ones drawn afresh at each step; solvers "
          "policy_iteration, interval_iteration)",
      .json_schema = nlohmann::json::parse(
          R"json({"oneOf": [{"type": "integer", "minimum": 0, "maximum": 1000000}, {"const": "unbounded"}]})json")};
}
Parameter set_parameter(std::string name, std::string doc) {
  return {.name = std::move(name), .type = ParamType::Set, .required = true, .doc = std::move(doc)};
}

std::string sha256_hex(const std::string& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int size = 0;
  EVP_Digest(bytes.data(), bytes.size(), digest, &size, EVP_sha256(), nullptr);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < size; ++i) {
    out += hex[digest[i] >> 4];
    out += hex[digest[i] & 15];
  }
  return out;
}

// The types a spec may use: the built-in ones and those of the plugins it names. A host may have
// registered more (the tests and the Python module register the surveillance plugin directly),
// but a spec that does not name a plugin reads the same in every host.
struct TypeScope {
  const Registry& registry;
  const std::vector<std::string>& plugins;

  bool visible(const TypeEntry& e) const {
    return e.provider == "builtin" ||
           std::find(plugins.begin(), plugins.end(), e.provider) != plugins.end();
  }
  std::string names(TypeKind kind) const {
    std::string out;
    for (const auto* e : registry.entries(kind))
      if (visible(*e)) out += (out.empty() ? "\"" : ", \"") + e->name + "\"";
    return out;
  }
};

void check_node(const TypeScope& scope, TypeKind kind, const JsonNode& node, int depth);

void check_nested(const TypeScope& registry, ParamType type, const JsonNode& node, int depth) {
  switch (type) {
    case ParamType::Set:
      check_node(registry, TypeKind::Set, node, depth + 1);
      return;
    case ParamType::NoiseDistribution:
      check_node(registry, TypeKind::NoiseDistribution, node, depth + 1);
      return;
    case ParamType::Dynamics:
      check_node(registry, TypeKind::Dynamics, node, depth + 1);
      return;
    case ParamType::DynamicsPerMode:
      if (node.is_object() && !node.contains("type")) {
        for (const auto& [mode, v] : node.raw().items())
          check_node(registry, TypeKind::Dynamics, node.at(mode), depth + 1);
        return;
      }
      check_node(registry, TypeKind::Dynamics, node, depth + 1);
      return;
    default:
      return;
  }
}

void check_node(const TypeScope& scope, TypeKind kind, const JsonNode& node, int depth) {
  const std::string kind_name(to_string(kind));
  if (depth > kMaxNesting)
    node.fail("nested more than " + std::to_string(kMaxNesting) + " levels deep");
  if (!node.is_object() || !node.contains("type"))
    node.fail_expected("a " + kind_name + " object with a \"type\"");
  JsonNode type = node.at("type");
  const TypeEntry* entry = type.is_string() ? scope.registry.find(kind, type.as_string()) : nullptr;
  if (entry != nullptr && !scope.visible(*entry))
    type.fail(kind_name + " type \"" + entry->name + "\" belongs to plugin '" + entry->provider +
              "', which this spec does not name: add \"plugin\": \"" + entry->provider + "\"");
  if (entry == nullptr)
    type.fail_expected("one of " + scope.names(kind) + " (" + kind_name + " types)");
  check_parameters(node, entry->parameters, entry->exactly_one_of,
                   kind_name + " type \"" + entry->name + "\"", true,
                   [&](ParamType t, const JsonNode& n) { check_nested(scope, t, n, depth); });
}

}  // namespace

void check_typed_node(const Registry& registry, const std::vector<std::string>& plugins,
                      TypeKind kind, const JsonNode& node) {
  check_node(TypeScope{registry, plugins}, kind, node, 0);
}

const DocumentSchema& document_schema() {
  static const DocumentSchema schema = [] {
    DocumentSchema s;
    s.top_level = {
        {.name = "$schema", .type = ParamType::String, .doc = "the JSON Schema this file follows"},
        {.name = "spec_version",
         .type = ParamType::Integer,
         .doc = "the version of this format the spec is written in (a newer one is refused)",
         .default_value = kSpecVersion,
         .minimum = 1},
        {.name = "name",
         .type = ParamType::String,
         .doc = "the problem's name (default: file stem)"},
        {.name = "description", .type = ParamType::String, .doc = "free text"},
        {.name = "plugin",
         .type = ParamType::Any,
         .doc = "the plugin(s) the spec uses: a name or an array of names",
         .json_schema = {{"anyOf",
                          {{{"type", "string"}},
                           {{"type", "array"}, {"items", {{"type", "string"}}}}}}}},
        {.name = "model",
         .type = ParamType::Object,
         .required = true,
         .doc = "the Markov control process",
         .json_schema = {{"$ref", "#/$defs/model"}}},
        {.name = "objective",
         .type = ParamType::Object,
         .required = true,
         .doc = "what to compute",
         .json_schema = {{"$ref", "#/$defs/objective"}}},
        {.name = "sets",
         .type = ParamType::Object,
         .doc = "named sets, used as {\"type\": \"ref\", \"name\": ...}",
         .json_schema = {{"type", "object"}, {"additionalProperties", {{"$ref", "#/$defs/set"}}}}},
        {.name = "report",
         .type = ParamType::Object,
         .doc = "what to print",
         .json_schema = {{"$ref", "#/$defs/report"}}},
        {.name = "solver",
         .type = ParamType::Object,
         .doc = "the solver and its settings",
         .json_schema = {{"$ref", "#/$defs/solver"}}},
        {.name = "output",
         .type = ParamType::Object,
         .doc = "what to keep and where to write it",
         .json_schema = {{"$ref", "#/$defs/output"}}},
    };
    // One parameter table per objective, from the table of the objectives.
    for (const ObjectiveTraits& o : kObjectives) {
      std::vector<Parameter> p{optimize_parameter(), horizon_parameter()};
      if (!o.target_doc.empty()) p.push_back(set_parameter("target", std::string(o.target_doc)));
      if (!o.safe_doc.empty()) p.push_back(set_parameter("safe", std::string(o.safe_doc)));
      s.objectives.emplace_back(o.objective, std::move(p));
    }
    s.report = {{.name = "initial_states",
                 .type = ParamType::Array,
                 .doc = "states to report V_0 at: names or indices (explicit), points [x...] or "
                        "{\"x\": [...], \"mode\": name} (grid)"}};
    s.output = {{.name = "directory", .type = ParamType::String, .doc = "result directory"}};
    for (Parameter& p : settings_parameters(SettingPlace::Output))
      s.output.push_back(std::move(p));
    return s;
  }();
  return schema;
}

namespace {

// "spec_version": 1 is this format; a missing key means 1.
void check_spec_version(const JsonNode& root) {
  const auto v = root.find("spec_version");
  if (!v) return;
  const Index version = v->as_integer(1);
  if (version > kSpecVersion)
    v->fail("this spec is written in format version " + std::to_string(version) +
            ", newer than this libreach " + library_version() + " reads (version " +
            std::to_string(kSpecVersion) + "): use a newer libreach");
}

// The plugins, loaded first: their types must be registered before anything is checked.
void read_plugins(const JsonNode& root, Registry& registry, PluginLoader* loader, Spec& spec) {
  auto plugin = root.find("plugin");
  if (!plugin) return;
  auto add = [&](const JsonNode& n) {
    const std::string name = n.as_string();
    if (loader != nullptr) loader->require(name);
    if (registry.plugin(name) == nullptr) {
      std::string known;
      for (const auto* p : registry.plugins())
        known += (known.empty() ? "" : ", ") + p->name;
      n.fail("unknown plugin '" + name + "' (available: " + (known.empty() ? "none" : known) + ")");
    }
    spec.plugins.push_back(name);
  };
  if (plugin->is_array())
    for (std::size_t i = 0; i < plugin->array_size(); ++i)
      add(plugin->at(i));
  else
    add(*plugin);
}

void read_objective(const JsonNode& root, const Registry& registry, Spec& spec) {
  JsonNode objective = root.at("objective");
  if (!objective.is_object() || !objective.contains("type"))
    objective.fail_expected("an objective object with a \"type\"");
  spec.objective.node = objective;
  spec.objective.kind = objective.at("type").as_enum(kObjectiveNames);
  for (const auto& [kind, params] : document_schema().objectives)
    if (kind == spec.objective.kind)
      check_parameters(objective, params, {},
                       "objective type \"" + std::string(to_string(kind)) + "\"", true,
                       [&](ParamType t, const JsonNode& n) {
                         if (t == ParamType::Set)
                           check_typed_node(registry, spec.plugins, TypeKind::Set, n);
                       });
  spec.objective.direction = objective.at("optimize").as_enum(kDirectionNames);
  if (JsonNode h = objective.at("horizon"); h.is_string()) {
    if (h.as_string() != "unbounded")
      h.fail_expected("an integer number of steps or \"unbounded\"");
    spec.objective.unbounded = true;
    spec.objective.horizon = 0;
  } else if (h.is_number()) {
    spec.objective.horizon = h.as_integer(0, 1'000'000);
  } else {
    h.fail_expected("an integer number of steps or \"unbounded\"");
  }
  if (auto t = objective.find("target")) spec.objective.target = *t;
  if (auto s = objective.find("safe")) spec.objective.safe = *s;
}

void read_sets_and_sections(const JsonNode& root, const Registry& registry, Spec& spec) {
  if (auto sets = root.find("sets"))
    for (const auto& [name, v] : sets->raw().items()) {
      JsonNode n = sets->at(name);
      check_typed_node(registry, spec.plugins, TypeKind::Set, n);
      spec.named_sets.emplace_back(name, n);
    }
  if (auto report = root.find("report")) {
    check_parameters(*report, document_schema().report, {}, "report", false, {});
    if (auto init = report->find("initial_states"))
      for (std::size_t i = 0; i < init->array_size(); ++i)
        spec.initial_states.push_back(init->at(i));
  }
  for (const auto& name : spec.plugins)
    if (const TypeEntry* section = registry.find(TypeKind::Section, name)) {
      JsonNode n = root.at(name);
      check_parameters(n, section->parameters, section->exactly_one_of,
                       "the section of plugin '" + name + "'", false,
                       [&](ParamType t, const JsonNode& nested) {
                         if (t == ParamType::Set)
                           check_typed_node(registry, spec.plugins, TypeKind::Set, nested);
                       });
      spec.sections.emplace_back(name, n);
    }
}

// The solver, and the settings of "solver" and "output" (SolverSettings::visit).
void read_solver(const JsonNode& root, const Registry& registry, Spec& spec) {
  // Finite horizons default to dynamic programming, unbounded ones to policy iteration.
  std::string solver_name = spec.objective.unbounded ? "policy_iteration" : "backward_recursion";
  std::optional<JsonNode> solver_node = root.find("solver");
  if (solver_node) {
    if (!solver_node->is_object()) solver_node->fail_expected("a solver object");
    if (auto t = solver_node->find("type")) solver_name = t->as_string();
  }
  spec.solver = registry.find(TypeKind::Solver, solver_name);
  if (spec.solver == nullptr) {
    const std::string expected = "one of " + registry.names(TypeKind::Solver) + " (solver types)";
    if (solver_node && solver_node->contains("type"))
      solver_node->at("type").fail_expected(expected);
    root.fail("no solver named \"" + solver_name + "\" is registered");
  }
  if (solver_node) {
    check_parameters(*solver_node, spec.solver->parameters, spec.solver->exactly_one_of,
                     "solver type \"" + solver_name + "\"", true, {});
    read_settings(*solver_node, SettingPlace::Solver, spec.settings);
    spec.solver_node = solver_node;
  }
  if (auto output = root.find("output")) {
    check_parameters(*output, document_schema().output, {}, "output", false, {});
    if (auto v = output->find("directory")) spec.output_directory = v->as_string();
    read_settings(*output, SettingPlace::Output, spec.settings);
  }
}

}  // namespace

Spec read_spec(const JsonDocument& document, Registry& registry, PluginLoader* loader) {
  const JsonNode root = document.root();
  Spec spec;
  spec.file = root.file();
  spec.sha256 = sha256_hex(document.text());
  if (!root.is_object()) root.fail_expected("an object");
  check_spec_version(root);
  read_plugins(root, registry, loader, spec);
  std::vector<Parameter> top = document_schema().top_level;
  for (const auto& name : spec.plugins)
    if (registry.find(TypeKind::Section, name) != nullptr)
      top.push_back({.name = name,
                     .type = ParamType::Object,
                     .required = true,
                     .doc = "the configuration of plugin '" + name + "'"});
  check_parameters(root, top, {}, "the spec", false, [](ParamType, const JsonNode&) {});

  spec.name = root.contains("name") ? root.at("name").as_string()
                                    : std::filesystem::path(root.file()).stem().string();
  if (auto d = root.find("description")) spec.description = d->as_string();

  spec.model = root.at("model");
  check_typed_node(registry, spec.plugins, TypeKind::Model, spec.model);
  spec.model_type = registry.find(TypeKind::Model, spec.model.at("type").as_string());
  read_objective(root, registry, spec);
  read_sets_and_sections(root, registry, spec);
  read_solver(root, registry, spec);
  return spec;
}

}  // namespace reach
