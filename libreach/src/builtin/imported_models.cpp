// SPDX-License-Identifier: Apache-2.0
// The model types of imported files: "prism" (PRISM's or Storm's explicit .tra/.lab/.sta) and
// "matrix_market" (a kernel and its row groups). Both become a LabelledModel, whose labels the
// "label" set type reads. File names are relative to the spec's directory.
#include <filesystem>

#include "indexed_states.h"
#include "reach/builtin/builtin_types.h"
#include "reach/builtin/imported_model.h"
#include "reach/core/error.h"
#include "reach/interchange/matrix_market.h"
#include "reach/interchange/prism_explicit.h"

namespace reach::detail {

namespace {

// At most this many initial states are reported by default (a model may label all init).
constexpr std::size_t kReportedInitialStates = 100;

std::filesystem::path spec_relative(const JsonNode& node) {
  std::filesystem::path p = node.as_string();
  if (p.is_relative() && !node.file().empty()) {
    const std::filesystem::path dir = std::filesystem::path(node.file()).parent_path();
    if (!dir.empty()) p = dir / p;
  }
  return p;
}

// The action labels: a choice index's name where every state names it alike, else the generated
// "choice k" (also where a state leaves it unnamed: its name is "").
ActionSpace choice_labels(const LabelledModel& m) {
  const auto& k = *m.kernel;
  std::vector<std::string> labels;
  for (Index a = 0; a < k.num_actions(); ++a)
    labels.push_back("choice " + std::to_string(a));
  if (!m.row_action_name.empty()) {
    std::vector<Index> name_of(static_cast<std::size_t>(k.num_actions()), -1);
    std::vector<char> mixed(static_cast<std::size_t>(k.num_actions()), 0);
    for (Index r = 0; r < k.num_rows(); ++r) {
      const auto a = static_cast<std::size_t>(k.row_action(r));
      const Index id = m.row_action_name[static_cast<std::size_t>(r)];
      if (name_of[a] < 0)
        name_of[a] = id;
      else if (name_of[a] != id)
        mixed[a] = 1;
    }
    std::vector<std::string> named = labels;
    bool distinct = true;
    for (std::size_t a = 0; a < named.size(); ++a)
      if (!mixed[a] && name_of[a] >= 0 &&
          !m.action_names[static_cast<std::size_t>(name_of[a])].empty())
        named[a] = m.action_names[static_cast<std::size_t>(name_of[a])];
    for (std::size_t a = 0; a < named.size() && distinct; ++a)
      for (std::size_t b = a + 1; b < named.size(); ++b)
        if (named[a] == named[b]) distinct = false;
    if (distinct) labels = named;
  }
  return ActionSpace::from_labels(labels);
}

class ImportedModelDefinition final : public IndexedModelDefinition {
 public:
  ImportedModelDefinition(std::string type, LabelledModel model, nlohmann::json facts)
      : IndexedModelDefinition(model.kernel, choice_labels(model)),
        type_(std::move(type)),
        m_(std::move(model)),
        facts_(std::move(facts)) {}
  std::string type() const override { return type_; }
  InitialState initial_state(const JsonNode& node) const override {
    if (!node.is_number())
      node.fail_expected("a state index (imported models' states are numbered from 0)");
    return state(node.as_integer(0, num_states() - 1));
  }
  std::vector<InitialState> default_initial_states() const override {
    std::vector<InitialState> out;
    for (StateId s : m_.initial_states) {
      if (out.size() == kReportedInitialStates) break;
      out.push_back(state(s));
    }
    return out;
  }
  nlohmann::json describe() const override {
    nlohmann::json j = facts_;
    j["kind"] = m_.kind == LabelledModelKind::Mdp ? "mdp" : "dtmc";
    j["labels"] = m_.label_names;
    j["initial_states"] = m_.initial_states.size();
    if (m_.initial_states.size() > kReportedInitialStates)
      j["initial_states_reported"] = kReportedInitialStates;
    if (!m_.variables.empty()) j["variables"] = m_.variables;
    return j;
  }
  const std::vector<StateId>* label(std::string_view name) const override { return m_.label(name); }
  std::vector<std::string> label_names() const override { return m_.label_names; }
  const LabelledModel& labelled() const { return m_; }

 private:
  InitialState state(Index s) const {
    InitialState i;
    i.state = s;
    i.label = std::to_string(s);
    if (!m_.valuations.empty()) i.label += " " + m_.valuations[static_cast<std::size_t>(s)];
    return i;
  }
  std::string type_;
  LabelledModel m_;
  nlohmann::json facts_;
};

// Choices summing to less than 1 (within the tolerance) as read: the missing mass counts as
// failure, which an unbounded property compounds (the CLI warns; issue 30).
void add_deficit_facts(const TransitionKernel& k, nlohmann::json& facts) {
  facts["rows_with_deficit"] = k.deficit().rows_with_deficit;
  facts["max_row_deficit"] = k.deficit().max_row_deficit;
}

ExplicitImportOptions import_options(const JsonNode& node) {
  ExplicitImportOptions o;
  if (auto t = node.find("sum_tolerance")) o.sum_tolerance = t->as_real();
  if (auto n = node.find("normalize")) o.normalize = n->as_bool();
  if (auto t = node.find("threads")) o.threads = static_cast<int>(t->as_integer(0, 1024));
  return o;
}

Parameter path_parameter(std::string name, std::string doc, bool required) {
  return {.name = std::move(name),
          .type = ParamType::String,
          .required = required,
          .doc = std::move(doc)};
}

std::vector<Parameter> import_parameters() {
  return {{.name = "sum_tolerance",
           .type = ParamType::Number,
           .doc = "a choice must have |sum - 1| <= this (PRISM's default; a shortfall counts as "
                  "failure)",
           .default_value = 1e-5,
           .minimum = 0,
           .maximum = 0.5},
          {.name = "normalize",
           .type = ParamType::Boolean,
           .doc = "divide each choice by its sum (before the tolerance check: any sum is "
                  "accepted)",
           .default_value = false},
          {.name = "threads",
           .type = ParamType::Integer,
           .doc = "threads reading the file (0: all)",
           .default_value = 0,
           .minimum = 0,
           .maximum = 1024}};
}

}  // namespace

void register_builtin_imported_models(Registry& r) {
  std::vector<Parameter> prism = {
      {.name = "description", .type = ParamType::String, .doc = "free text"},
      path_parameter("transitions", "the .tra file (relative to the spec)", true),
      path_parameter("labels", "the .lab file (without one, state 0 is initial)", false),
      path_parameter("states", "the .sta file (variable values, used in reports)", false),
      {.name = "format",
       .type = ParamType::String,
       .doc = "the dialect: auto (told apart by the first line), prism or storm",
       .default_value = "auto",
       .choices = {"auto", "prism", "storm"}}};
  for (auto& p : import_parameters())
    prism.push_back(std::move(p));
  r.add({.kind = TypeKind::Model,
         .name = "prism",
         .summary = "an MDP or DTMC in PRISM's or Storm's explicit format (.tra, .lab, .sta)",
         .parameters = std::move(prism),
         .factory = ModelFactory(
             [](const JsonNode& node, BuildContext&) -> std::shared_ptr<const ModelDefinition> {
               ExplicitModelFiles files;
               files.transitions = spec_relative(node.at("transitions"));
               if (auto l = node.find("labels")) files.labels = spec_relative(*l);
               if (auto s = node.find("states")) files.states = spec_relative(*s);
               if (auto f = node.find("format")) files.format = f->as_enum(kExplicitFormatNames);
               ExplicitImportReport report;
               LabelledModel m = read_explicit_model(files, import_options(node), &report);
               nlohmann::json facts = {
                   {"transitions_file", files.transitions.string()},
                   {"format", report.format == ExplicitFormat::Storm ? "storm" : "prism"},
                   {"largest_sum_deviation", report.largest_sum_deviation},
                   {"choices_scaled_down", report.choices_scaled_down}};
               add_deficit_facts(*m.kernel, facts);
               return std::make_shared<ImportedModelDefinition>("prism", std::move(m), facts);
             })});
  std::vector<Parameter> mm = {
      {.name = "description", .type = ParamType::String, .doc = "free text"},
      path_parameter("matrix", "the kernel: a coordinate real matrix, one row per choice", true),
      path_parameter("row_groups", "an (n+1) x 1 integer array: each state's first row", true),
      path_parameter("labels", "a PRISM or Storm .lab file", false)};
  for (auto& p : import_parameters())
    if (p.name != "threads") mm.push_back(std::move(p));
  r.add({.kind = TypeKind::Model,
         .name = "matrix_market",
         .summary = "a kernel in Matrix Market files (matrix and row groups), labels from a .lab",
         .parameters = std::move(mm),
         .factory = ModelFactory([](const JsonNode& node,
                                    BuildContext&) -> std::shared_ptr<const ModelDefinition> {
           std::filesystem::path labels;
           if (auto l = node.find("labels")) labels = spec_relative(*l);
           const auto matrix = spec_relative(node.at("matrix"));
           LabelledModel m = read_matrix_market_model(matrix, spec_relative(node.at("row_groups")),
                                                      labels, import_options(node));
           nlohmann::json facts = {{"matrix_file", matrix.string()}};
           add_deficit_facts(*m.kernel, facts);
           return std::make_shared<ImportedModelDefinition>("matrix_market", std::move(m), facts);
         })});
}

}  // namespace reach::detail

namespace reach {

const LabelledModel* imported_labelled_model(const ModelDefinition& model) {
  const auto* imported = dynamic_cast<const detail::ImportedModelDefinition*>(&model);
  return imported ? &imported->labelled() : nullptr;
}

std::vector<std::string> imported_row_action_names(const ModelDefinition& model) {
  const LabelledModel* m = imported_labelled_model(model);
  std::vector<std::string> out;
  if (!m || m->row_action_name.empty()) return out;
  out.reserve(static_cast<std::size_t>(m->kernel->num_rows()));
  for (Index r = 0; r < m->kernel->num_rows(); ++r)
    out.emplace_back(m->action_name(r));
  return out;
}

}  // namespace reach
