// SPDX-License-Identifier: Apache-2.0
#include "reach/assemble/problem_builder.h"

#include <algorithm>
#include <chrono>
#include <deque>
#include <iomanip>
#include <set>
#include <sstream>

#include "../core/stopwatch.h"
#include "reach/bounds/interval_abstraction.h"
#include "reach/bounds/interval_bounds.h"
#include "reach/core/error.h"
#include "reach/json/parameter.h"

namespace reach {

namespace {

using detail::Clock;
using detail::seconds_since;

class SpecBuildContext final : public BuildContext {
 public:
  SpecBuildContext(const Spec& spec, const Registry& registry, double memory_limit)
      : spec_(spec), registry_(registry), memory_limit_(memory_limit) {}

  Index horizon() const override { return spec_.objective.horizon; }
  double memory_limit_bytes() const override { return memory_limit_; }
  const ModelDefinition& model() const override {
    REACH_THROW_UNLESS(model_ != nullptr, ModelError, "the model is not built yet");
    return *model_;
  }
  const SetSpace& set_space() const override { return model().set_space(); }

  std::shared_ptr<const ModelDefinition> build_model() {
    const TypeEntry& e = entry(TypeKind::Model, spec_.model);
    model_ = std::get<ModelFactory>(e.factory)(with_defaults(spec_.model, e.parameters), *this);
    return model_;
  }

  std::shared_ptr<const Dynamics> dynamics(const JsonNode& node, const Grid& grid,
                                           const ActionSpace& actions) override {
    const TypeEntry& e = entry(TypeKind::Dynamics, node);
    return std::get<DynamicsFactory>(e.factory)(with_defaults(node, e.parameters),
                                                DynamicsContext{grid, actions, *this});
  }
  Noise noise(const JsonNode& node, Index dimension) override {
    const TypeEntry& e = entry(TypeKind::NoiseDistribution, node);
    Noise n = std::get<NoiseFactory>(e.factory)(with_defaults(node, e.parameters), dimension);
    try {
      validate_noise(n, dimension);
    } catch (const ModelError& err) {
      node.fail(err.what());
    }
    return n;
  }
  StateSetPtr set(const JsonNode& node) override {
    const TypeEntry& e = entry(TypeKind::Set, node);
    const std::size_t asked_before = handed_out_.size();
    StateSetPtr s = std::get<SetFactory>(e.factory)(with_defaults(node, e.parameters), *this);
    REACH_THROW_UNLESS(s != nullptr, PluginError,
                       "set type '" << e.name << "' (" << e.provider << ") built no set");
    check_random_leaves(e, *s, asked_before);
    return s;
  }
  // Every random source handed out while a set was built must come back among its leaves, and
  // the set must say it is random: otherwise a random set used twice goes unseen and solves to a
  // wrong value, and a simulation never draws it (issue 29).
  void check_random_leaves(const TypeEntry& e, const StateSet& s, std::size_t asked_before) const {
    if (handed_out_.size() == asked_before) return;
    std::vector<Index> leaves;
    s.collect_random_leaves(leaves);
    for (std::size_t i = asked_before; i < handed_out_.size(); ++i)
      if (std::find(leaves.begin(), leaves.end(), handed_out_[i]) == leaves.end() || !s.is_random())
        throw PluginError("set type '" + e.name + "' (" + e.provider +
                          ") asked for a random source with random_source() but does not report "
                          "it: override is_random() (true) and collect_random_leaves() (push the "
                          "id random_source() returned), so that a random set used twice is "
                          "refused and simulations draw it");
  }
  StateSetPtr named_set(const std::string& name, const JsonNode& where) override {
    if (auto it = named_.find(name); it != named_.end()) return it->second;
    const JsonNode& def = definition(name, where);
    // The sets it names first, deepest first, so that no build nests through refs: a chain of
    // 20 000 refs overflowed the stack (issue 30).
    if (resolving_.empty())
      for (const JsonNode* ref : unbuilt_dependencies(name))
        named_set(ref->as_string(), *ref);
    if (!resolving_.insert(name).second) where.fail("set '" + name + "' refers to itself");
    StateSetPtr s = set(def);
    resolving_.erase(name);
    named_[name] = s;
    return s;
  }
  const JsonNode& definition(const std::string& name, const JsonNode& where) {
    if (index_.empty())
      for (std::size_t i = 0; i < spec_.named_sets.size(); ++i)
        index_.emplace(spec_.named_sets[i].first, i);
    auto it = index_.find(name);
    if (it == index_.end()) where.fail("unknown set '" + name + "' (define it under /sets)");
    return spec_.named_sets[it->second].second;
  }
  // The refs' "name" nodes anywhere in a set's JSON (a plugin's set may nest sets too).
  std::vector<JsonNode> refs_in(const JsonNode& def) const {
    std::vector<JsonNode> found, stack{def};
    while (!stack.empty()) {
      const JsonNode n = std::move(stack.back());
      stack.pop_back();
      if (n.is_array()) {
        for (std::size_t i = n.array_size(); i-- > 0;)
          if (n.raw()[i].is_structured()) stack.push_back(n.at(i));
      } else if (n.is_object()) {
        if (auto t = n.find("type"); t && t->is_string() && t->as_string() == "ref")
          if (auto r = n.find("name"); r && r->is_string()) found.push_back(*r);
        for (const auto& [key, v] : n.raw().items())
          if (v.is_structured()) stack.push_back(n.at(key));
      }
    }
    return found;
  }
  // The refs to named sets `root` needs that are not built yet, each after the refs its set
  // makes (the post-order of an iterative depth-first search); a cycle is refused at the ref that
  // closes it. The nodes live in `ref_nodes_` (deque: stable addresses).
  std::vector<const JsonNode*> unbuilt_dependencies(const std::string& root) {
    struct Frame {
      std::string name;
      std::vector<JsonNode> refs;
      std::size_t next = 0;
      const JsonNode* via = nullptr;
    };
    std::vector<const JsonNode*> order;
    std::set<std::string> on_path, seen{root};
    std::vector<Frame> path;
    path.push_back({root, refs_in(spec_.named_sets[index_.at(root)].second)});
    on_path.insert(root);
    while (!path.empty()) {
      if (path.back().next == path.back().refs.size()) {
        on_path.erase(path.back().name);
        if (path.back().via) order.push_back(path.back().via);
        path.pop_back();
        continue;
      }
      const JsonNode& ref = path.back().refs[path.back().next++];
      const std::string n = ref.as_string();
      if (on_path.count(n)) ref.fail("set '" + n + "' refers to itself");
      if (named_.count(n) || !index_.count(n) || !seen.insert(n).second) continue;
      ref_nodes_.push_back(ref);
      path.push_back({n, refs_in(spec_.named_sets[index_.at(n)].second), 0, &ref_nodes_.back()});
      on_path.insert(n);
    }
    return order;
  }
  Index random_source(const std::string& key) override {
    const Index id = sources_.emplace(key, static_cast<Index>(sources_.size())).first->second;
    handed_out_.push_back(id);
    return id;
  }
  SectionInstance& section(const std::string& name, const JsonNode& where) override {
    auto it = sections_.find(name);
    if (it == sections_.end())
      where.fail("this needs plugin '" + name + "': add \"plugin\": \"" + name +
                 "\" and its section \"" + name + "\" to the spec");
    return *it->second;
  }

  void build_sections() {
    for (const auto& [name, node] : spec_.sections) {
      const TypeEntry* e = registry_.find(TypeKind::Section, name);
      sections_[name] =
          std::get<SectionFactory>(e->factory)(with_defaults(node, e->parameters), *this);
    }
  }
  const std::map<std::string, std::shared_ptr<SectionInstance>>& sections() const {
    return sections_;
  }

  /// A top-level set expression: no random source may occur twice in it.
  StateSetPtr expression(const JsonNode& node) {
    StateSetPtr s = set(node);
    std::vector<Index> leaves;
    s->collect_random_leaves(leaves);
    std::sort(leaves.begin(), leaves.end());
    if (std::adjacent_find(leaves.begin(), leaves.end()) != leaves.end())
      node.fail(
          "a random set occurs twice in this set expression; its covering function would "
          "need the dependence between the occurrences (use it once)");
    return s;
  }

 private:
  const TypeEntry& entry(TypeKind kind, const JsonNode& node) const {
    const TypeEntry* e = registry_.find(kind, node.at("type").as_string());
    if (e == nullptr)
      node.at("type").fail_expected("one of " + registry_.names(kind) + " (" +
                                    std::string(to_string(kind)) + " types)");
    return *e;
  }

  const Spec& spec_;
  const Registry& registry_;
  double memory_limit_ = 0;
  std::shared_ptr<const ModelDefinition> model_;
  std::map<std::string, StateSetPtr> named_;
  std::set<std::string> resolving_;
  std::map<std::string, std::size_t> index_;  // named set -> its place in spec_.named_sets
  std::deque<JsonNode> ref_nodes_;
  std::map<std::string, Index> sources_;
  std::vector<Index> handed_out_;  // every id random_source() returned, in order
  std::map<std::string, std::shared_ptr<SectionInstance>> sections_;
};

bool all_zero(const CoveringSequence& s, Index horizon) {
  for (Index k = 0; k <= horizon; ++k) {
    const auto& f = s.at(k);
    if (f.kind() == CoveringFunction::Kind::Constant) {
      if (f[0] > 0) return false;
      continue;
    }
    for (Index x = 0; x < f.size(); ++x)
      if (f[x] > 0) return false;
  }
  return true;
}

bool is_nothing(const std::optional<JsonNode>& set) {
  return set && set->at("type").as_string() == "nothing";
}

// The model, the plugin sections and the sets (every named set built, so that an unused one
// with an error is still reported), with the description results report.
SpecBuildContext& build_model_and_sets(SpecBuildContext& ctx, const Spec& spec, BuiltProblem& out) {
  const auto t0 = Clock::now();
  out.model = ctx.build_model();
  const ModelDefinition& model = *out.model;
  ctx.build_sections();
  for (const auto& [name, node] : spec.named_sets)
    ctx.named_set(name, node);
  out.safe_set = spec.objective.safe ? ctx.expression(*spec.objective.safe) : make_everything();
  out.target_set = spec.objective.target ? ctx.expression(*spec.objective.target) : make_nothing();
  out.sections = ctx.sections();

  ProblemDescription& d = out.description;
  d.name = spec.name;
  d.model_type = model.type();
  d.objective = std::string(to_string(spec.objective.kind));
  d.action_labels = model.actions().labels();
  for (const JsonNode& node : spec.initial_states)
    d.initial_states.push_back(model.initial_state(node));
  if (spec.initial_states.empty()) d.initial_states = model.default_initial_states();
  d.model = model.describe();
  out.timings.model_seconds = seconds_since(t0);

  if (spec.objective.unbounded) {
    // N = infinity needs time-invariant sets (their 0/1 values are checked once built).
    const char* why = "an unbounded horizon needs a time-invariant set; this one changes with k";
    if (out.safe_set->depends_on_step()) spec.objective.safe->fail(why);
    if (out.target_set->depends_on_step()) spec.objective.target->fail(why);
  }
  return ctx;
}

// The memory guard, before anything large is allocated.
void check_memory(const Spec& spec, const BuildOptions& options, const MemoryBudget& limit,
                  BuiltProblem& out) {
  const ModelDefinition& model = *out.model;
  SolverSettings kept = spec.settings;
  if (options.stored_values) kept.stored_values = *options.stored_values;
  if (options.store_policy) kept.store_policy = *options.store_policy;
  const Index N = out.horizon;
  const Index steps = (out.safe_set->depends_on_step() ? N + 1 : 1) +
                      (out.target_set->depends_on_step() ? N + 1 : 1);
  out.memory = estimate_memory(model.estimate_nonzeros(), model.num_states(), N, kept, steps);
  // The unbounded solvers multiply a factored kernel out: the matrix, its reverse graph and a
  // copy (solve/unbounded.cpp; issue 30: 75 MiB by this estimate, 19 GB in fact).
  const NonzeroEstimate& nz = out.memory.nonzeros;
  if (spec.objective.unbounded && nz.factored)
    out.memory.kernel_bytes += 3 * 12 * (nz.nonzeros + nz.rows);
  if (out.memory.total_bytes() <= limit.bytes) return;
  std::ostringstream msg;
  msg << std::setprecision(3) << "this problem needs about " << out.memory.total_bytes() / (1 << 30)
      << " GiB (" << model.num_states() << " states, about " << out.memory.nonzeros.nonzeros
      << " kernel nonzeros), more than the " << describe_memory_limit(limit)
      << (spec.objective.unbounded && nz.factored
              ? "; the unbounded solvers multiply the factored kernel out (with its reverse graph "
                "and a copy)"
              : "")
      << "; use fewer cells, a larger /model/truncation, or \"output\": "
         "{\"values\": \"first_stage\", \"policy\": false} (reach solve --values first_stage "
         "--no-policy)";
  spec.model.fail(msg.str());
}

// The covering sequences of the target and the safe set; on a grid, a set that covers no cell
// center at any step is refused (a typo in its bounds, most likely).
std::pair<CoveringSequence, CoveringSequence> build_coverings(const Spec& spec, BuiltProblem& out) {
  const ModelDefinition& model = *out.model;
  const Index N = out.horizon;
  const auto t0 = Clock::now();
  CoveringSequence safe = model.covering(*out.safe_set, N);
  CoveringSequence target = model.covering(*out.target_set, N);
  out.timings.covering_seconds = seconds_since(t0);
  out.covering_standard_error =
      std::max(out.safe_set->covering_standard_error(), out.target_set->covering_standard_error());
  if (model.grid_model() != nullptr) {
    const char* why =
        "the set contains no grid cell center at any step (outside the grid, or thinner than a "
        "cell?)";
    if (spec.objective.target && !is_nothing(spec.objective.target) && all_zero(target, N))
      spec.objective.target->fail(why);
    if (spec.objective.safe && !is_nothing(spec.objective.safe) && all_zero(safe, N))
      spec.objective.safe->fail(why);
  }
  return {std::move(target), std::move(safe)};
}

// A problem's refusal, blamed on the spec node it concerns.
[[noreturn]] void blame(const Spec& spec, const ProblemError& e) {
  const auto& node = e.about_target() ? spec.objective.target : spec.objective.safe;
  const bool changes_with_k =
      e.fault() == ProblemFault::TargetChangesWithK || e.fault() == ProblemFault::SafeChangesWithK;
  (changes_with_k && node ? *node : spec.objective.node).fail(e.what());
}

// make_problem, with a refusal blamed on the spec node it concerns.
std::shared_ptr<const ReachAvoidProblem> pose_problem(const Spec& spec,
                                                      std::shared_ptr<const KernelOperator> kernel,
                                                      CoveringSequence target,
                                                      CoveringSequence safe) {
  const Objective objective = spec.objective.kind;
  try {
    return std::make_shared<const ReachAvoidProblem>(make_problem(
        std::move(kernel), objective,
        has_target(objective) ? std::optional(std::move(target)) : std::nullopt,
        has_safe_set(objective) ? std::optional(std::move(safe)) : std::nullopt,
        spec.objective.unbounded ? std::nullopt : std::optional<Index>(spec.objective.horizon),
        spec.objective.direction));
  } catch (const ProblemError& e) {
    blame(spec, e);
  }
}

// `reach check` (no kernel): the refusals of pose_problem that concern the sets alone.
void check_sets(const Spec& spec, Index num_states, const CoveringSequence& target,
                const CoveringSequence& safe) {
  try {
    validate_sets(target, safe, num_states, spec.objective.unbounded ? 0 : spec.objective.horizon,
                  spec.objective.unbounded);
  } catch (const ProblemError& e) {
    blame(spec, e);
  }
}

// What summary.json reports of the build: storage, truncation, integration error, estimates.
void describe_build(BuiltProblem& out) {
  nlohmann::json& b = out.description.build;
  const KernelOperator& kernel = out.problem->kernel();
  if (out.model->grid_model() != nullptr) {
    const auto& r = out.kernel_report;
    const auto& nz = out.memory.nonzeros;
    b["kernel"] = {
        {"storage", kernel.storage()},
        {"estimated_sweep_seconds",
         {{"sparse", nz.sparse_sweep_seconds}, {"factored", nz.factored_sweep_seconds}}}};
    if (kernel.storage() == "factored")
      b["kernel"]["meaning"] =
          "applied axis by axis without storing the matrix; exact: nothing is truncated";
    b["truncation"] = {{"threshold", r.truncation},
                       {"max_row_dropped", r.max_row_dropped},
                       {"total_dropped", r.total_dropped},
                       {"max_row_absorbed", r.max_row_absorbed},
                       {"meaning", "dropped and absorbed mass counts as failure"}};
    b["integration_error"] = {
        {"max_row", r.max_row_integration_error},
        {"meaning",
         "bound on one kernel row's numerical integration error, summed over its entries "
         "(correlated Gaussian noise; 0 when every noise is integrated in closed form)"}};
    b["covering_standard_error"] = out.covering_standard_error;
  }
  b["memory_estimate"] = {{"nonzeros", out.memory.nonzeros.nonzeros},
                          {"bytes", out.memory.total_bytes()},
                          {"exact_count", out.memory.nonzeros.exact}};
  for (const auto& [name, section] : out.sections)
    if (auto s = section->summary(); !s.is_null()) b["sections"][name] = s;
}

// The refusals of a bounds solve that need no tables (also run by `reach check`).
void check_bounds_supported(const Spec& spec, double memory_limit, const BuiltProblem& out) {
  const JsonNode& blame = spec.solver_node ? *spec.solver_node : spec.objective.node;
  const GridModel* grid = out.model->grid_model();
  if (grid == nullptr)
    blame.fail(
        "interval bounds need a grid model, whose cells are regions of a continuous "
        "state; this model (\"" +
        out.model->type() +
        "\") has none. Its states are "
        "nodes: the value computed on them is the value of that finite model itself "
        "(docs/bounds.md, \"What is guaranteed\")");
  if (auto why = IntervalAbstraction::explain_unsupported(*grid); !why.empty())
    spec.model.fail("no interval bounds for this model: " + why);
  const double bytes = IntervalAbstraction::estimate_bytes(*grid);
  if (bytes > memory_limit)
    blame.fail("the interval abstraction needs about " + std::to_string(bytes / (1 << 30)) +
               " GiB, more than the " + describe_memory_limit(reach::memory_limit(memory_limit)));
  const Grid& g = grid->grid;
  std::vector<Real> lo(static_cast<std::size_t>(g.dimension())), hi(lo);
  for (Index j = 0; j < g.dimension(); ++j) {
    lo[static_cast<std::size_t>(j)] = g.axis(j).domain_lo();
    hi[static_cast<std::size_t>(j)] = g.axis(j).domain_lo() + g.axis(j).step();
  }
  for (const auto& [set, node] : {std::pair{out.target_set, spec.objective.target},
                                  std::pair{out.safe_set, spec.objective.safe}})
    if (node && !set->covering_range(lo.data(), hi.data(), 0, 0))
      node->fail(
          "no interval bounds for this set: it cannot bound its covering function over a "
          "cell (a sampled covering function, or a plugin's set without covering_range)");
}

// A bounds solve: the interval abstraction's bounding problems, attached to the problem. Each
// refusal blames the node it concerns: the model (dynamics, noise), a set, or the solver.
void attach_bounds(const Spec& spec, double memory_limit, BuiltProblem& out) {
  check_bounds_supported(spec, memory_limit, out);
  const JsonNode& blame = spec.solver_node ? *spec.solver_node : spec.objective.node;
  const GridModel* grid = out.model->grid_model();
  BoundsOptions o;
  o.abstraction = spec.settings.abstraction;
  o.threads = spec.settings.threads;
  o.memory_limit_bytes = memory_limit;
  try {
    auto b = make_bounding_problems(
        *grid, *out.target_set, *out.safe_set, spec.objective.kind,
        spec.objective.unbounded ? std::nullopt : std::optional<Index>(spec.objective.horizon),
        spec.objective.direction, o);
    out.problem = std::make_shared<const ReachAvoidProblem>(out.problem->with_bounds(std::move(b)));
  } catch (const UnsupportedError& e) {
    blame.fail(std::string("no interval bounds: ") + e.what());
  } catch (const ModelError& e) {
    blame.fail(std::string("no interval bounds: ") + e.what());
  }
}

}  // namespace

BuiltProblem build_problem(const Spec& spec, const Registry& registry,
                           const BuildOptions& options) {
  BuiltProblem out;
  out.objective = spec.objective.kind;
  out.horizon = spec.objective.horizon;
  out.direction = spec.objective.direction;
  const MemoryBudget limit = reach::memory_limit(options.memory_limit_bytes);
  const double memory_limit = limit.bytes;
  SpecBuildContext ctx(spec, registry, memory_limit);
  build_model_and_sets(ctx, spec, out);
  check_memory(spec, options, limit, out);
  const bool bounds = spec.solver != nullptr && spec.solver->name == "interval_bounds";
  if (!options.build_kernel) {
    // `reach check`: every refusal that needs no kernel (issue 29: check passed specs that
    // solve refused). The covering functions are built, within the memory estimate just checked.
    auto [target, safe] = build_coverings(spec, out);
    check_sets(spec, out.model->num_states(), target, safe);
    if (bounds) check_bounds_supported(spec, memory_limit, out);
    return out;
  }

  const auto t0 = Clock::now();
  BuiltKernel built = out.model->build_kernel([&options](double f) {
    if (options.progress) options.progress("building the kernel", f);
  });
  out.kernel_report = built.report;
  out.timings.kernel_seconds = seconds_since(t0);
  if (options.progress) options.progress("covering functions", 0);
  auto [target, safe] = build_coverings(spec, out);
  out.problem = pose_problem(spec, std::move(built.kernel), std::move(target), std::move(safe));
  if (bounds) {
    if (options.progress) options.progress("interval abstraction", 0);
    const auto t1 = Clock::now();
    attach_bounds(spec, memory_limit, out);
    out.timings.bounds_seconds = seconds_since(t1);
  }
  describe_build(out);
  return out;
}

}  // namespace reach
