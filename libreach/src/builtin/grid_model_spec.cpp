// SPDX-License-Identifier: Apache-2.0
// Reading a "grid" model node: axes, inputs, modes, dynamics and noise per mode, switching.
#include "grid_model_spec.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

#include "reach/core/error.h"
#include "reach/core/format.h"
#include "reach/json/read_helpers.h"

namespace reach::detail {

namespace {

inline constexpr std::pair<std::string_view, Boundary> kBoundaryNames[] = {
    {"absorb", Boundary::Absorb},
    {"saturate", Boundary::Saturate},
    {"periodic", Boundary::Periodic}};

bool is_identifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

const std::set<std::string>& reserved_names() {
  static const std::set<std::string> r{"k", "pi", "_e", "mode"};
  return r;
}

// Names declared so far (axes, inputs), to reject clashes.
void check_name(const JsonNode& node, const std::string& name, std::set<std::string>& used,
                const char* what) {
  if (!is_identifier(name))
    node.fail(std::string(what) + " name '" + name +
              "' is not an identifier (letters, digits and _, not starting with a digit)");
  if (reserved_names().count(name))
    node.fail(std::string(what) + " name '" + name + "' is reserved (k, pi, _e, mode)");
  if (!used.insert(name).second) node.fail("name '" + name + "' is used twice");
}

// -1e308 to 1e308 is 2e308 wide, beyond a double: the cells' width and centres would be inf.
void require_finite_width(const JsonNode& hi_node, Real lo, Real hi) {
  if (!std::isfinite(hi - lo))
    hi_node.fail("expected hi - lo to be a finite double, got hi - lo = " + round_trip(hi - lo) +
                 " (lo = " + round_trip(lo) + ", hi = " + round_trip(hi) + ")");
}

Axis parse_axis(const JsonNode& node, std::set<std::string>& names, Boundary& boundary) {
  JsonNode name_node = node.at("name");
  std::string name = name_node.as_string();
  check_name(name_node, name, names, "axis");
  const Real lo = node.at("lo").as_real();
  JsonNode hi_node = node.at("hi");
  const Real hi = hi_node.as_real();
  // Cells need a non-empty interval; nodes may be a single point (lo == hi: a fixed variable).
  if (node.contains("step") ? !(lo <= hi) : !(lo < hi))
    hi_node.fail("expected hi " + std::string(node.contains("step") ? ">=" : ">") +
                 " lo = " + round_trip(lo) + ", got " + round_trip(hi));
  require_finite_width(hi_node, lo, hi);
  boundary = Boundary::Absorb;
  if (auto b = node.find("boundary")) boundary = b->as_enum(kBoundaryNames);
  const bool has_cells = node.contains("cells"), has_step = node.contains("step");
  if (has_cells == has_step)
    node.fail("give exactly one of \"cells\" (a number of cells) or \"step\" (a node spacing)");
  // Axis refuses what doubles cannot represent (too many nodes, coinciding centres); the
  // message is placed at the number of cells or the step.
  if (has_cells) {
    JsonNode cells = node.at("cells");
    const Index n = cells.as_integer(1, 100'000'000);
    try {
      return Axis::cells(name, lo, hi, n);
    } catch (const ModelError& e) {
      cells.fail(e.what());
    }
  }
  JsonNode step = node.at("step");
  const Real h = step.as_real();
  if (!(h > 0)) step.fail_expected("a step > 0");
  if (boundary == Boundary::Periodic)
    node.at("boundary").fail("a periodic axis must be tiled by \"cells\" (the period is hi - lo)");
  try {
    return Axis::nodes(name, lo, hi, h);
  } catch (const ModelError& e) {
    step.fail(e.what());
  }
}

// Input points that coincide would be actions with the same label: name why (issue 30 review:
// "action label 's=1' is used twice", exit 4). The points as ActionSpace::grid computes them.
void require_distinct_points(const JsonNode& a, const InputAxis& ia) {
  if (ia.n == 1) return;
  if (ia.lo == ia.hi)
    a.at("hi").fail("input axis '" + ia.name + "' has lo == hi = " + round_trip(ia.lo) + " and " +
                    std::to_string(ia.n) +
                    " points, which would all be the same input: give \"points\": 1 for a "
                    "fixed input, or hi > lo");
  Real previous = ia.lo;
  for (Index i = 1; i < ia.n; ++i) {
    const Real u = ia.lo + (ia.hi - ia.lo) * static_cast<Real>(i) / static_cast<Real>(ia.n - 1);
    if (!(u > previous))
      a.at("points").fail("input axis '" + ia.name + "': points " + std::to_string(i - 1) +
                          " and " + std::to_string(i) + " are both " + round_trip(u) + ": " +
                          std::to_string(ia.n) + " points from " + round_trip(ia.lo) + " to " +
                          round_trip(ia.hi) +
                          " are closer than a double can separate; give fewer points or a "
                          "wider interval");
    previous = u;
  }
}

ActionSpace parse_inputs(const JsonNode* node, std::set<std::string>& names) {
  if (node == nullptr) return ActionSpace::from_labels({"none"});
  if (node->contains("axes")) {
    if (node->contains("names") || node->contains("list"))
      node->fail("give either \"axes\" (a grid of inputs) or \"names\" with \"list\", not both");
    JsonNode axes = node->at("axes");
    if (axes.array_size() == 0) axes.fail_expected("a non-empty array of input axes");
    std::vector<InputAxis> list;
    for (std::size_t i = 0; i < axes.array_size(); ++i) {
      JsonNode a = axes.at(i);
      InputAxis ia;
      ia.name = a.at("name").as_string();
      check_name(a.at("name"), ia.name, names, "input");
      ia.lo = a.at("lo").as_real();
      ia.hi = a.at("hi").as_real();
      if (ia.hi < ia.lo)
        a.at("hi").fail("expected hi >= lo = " + round_trip(ia.lo) + ", got " + round_trip(ia.hi));
      require_finite_width(a.at("hi"), ia.lo, ia.hi);
      ia.n = a.at("points").as_integer(1, 100'000);
      if (ia.n == 1 && ia.lo != ia.hi) a.at("points").fail("1 point needs lo == hi");
      require_distinct_points(a, ia);
      list.push_back(ia);
    }
    return ActionSpace::grid(list);
  }
  if (!node->contains("list"))
    node->fail("missing required field 'list' (the actions, with \"names\")");
  JsonNode names_node = node->at("names");
  std::vector<std::string> input_names;
  for (std::size_t i = 0; i < names_node.array_size(); ++i) {
    input_names.push_back(names_node.at(i).as_string());
    check_name(names_node.at(i), input_names.back(), names, "input");
  }
  JsonNode list = node->at("list");
  if (list.array_size() == 0) list.fail_expected("a non-empty array of actions");
  std::vector<std::string> labels;
  std::set<std::string> seen;
  Eigen::MatrixXd inputs(static_cast<Eigen::Index>(list.array_size()),
                         static_cast<Eigen::Index>(input_names.size()));
  for (std::size_t i = 0; i < list.array_size(); ++i) {
    JsonNode a = list.at(i);
    labels.push_back(a.at("label").as_string());
    if (!seen.insert(labels.back()).second)
      a.at("label").fail("action label '" + labels.back() + "' is used twice");
    auto v = read_vector(a.at("value"), static_cast<Index>(input_names.size()), "input values");
    for (std::size_t j = 0; j < v.size(); ++j)
      inputs(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = v[j];
  }
  return ActionSpace::from_list(labels, input_names, inputs);
}

Grid parse_grid(const JsonNode& state, std::set<std::string>& names,
                std::vector<Boundary>& boundaries) {
  if (!state.is_array() || state.array_size() == 0)
    state.fail_expected("a non-empty array of state axes");
  std::vector<Axis> axes;
  for (std::size_t i = 0; i < state.array_size(); ++i) {
    Boundary b;
    axes.push_back(parse_axis(state.at(i), names, b));
    boundaries.push_back(b);
  }
  try {
    return Grid(axes);
  } catch (const ModelError& e) {
    state.fail(e.what());
  }
}

std::vector<std::string> parse_mode_names(const JsonNode& node) {
  std::vector<std::string> mode_names{"default"};
  if (auto modes = node.find("modes")) {
    mode_names.clear();
    std::set<std::string> seen;
    if (modes->array_size() == 0) modes->fail_expected("a non-empty array of mode names");
    for (std::size_t i = 0; i < modes->array_size(); ++i) {
      mode_names.push_back(modes->at(i).as_string());
      if (!seen.insert(mode_names.back()).second)
        modes->at(i).fail("mode name '" + mode_names.back() + "' is used twice");
    }
  }
  return mode_names;
}

// A mode's noise: its dynamics node's "noise", or else the model's (issue 29: a plugin's dynamics
// type without a noise parameter left the noise nowhere to go). Given in both, it is refused.
JsonNode mode_noise(const JsonNode& model, const JsonNode& dynamics) {
  if (dynamics.contains("noise")) {
    if (model.contains("noise"))
      dynamics.at("noise").fail("give the noise once: here or in " + model.at("noise").pointer() +
                                ", not both");
    return dynamics.at("noise");
  }
  if (model.contains("noise")) return model.at("noise");
  dynamics.fail("no noise for this dynamics: give \"noise\" here or in " + model.pointer() +
                "/noise (for every mode; {\"type\": \"none\"} for deterministic dynamics)");
}

// The dynamics and noise of each mode: one dynamics node for all, or {mode: node}.
std::vector<ModeModel> parse_modes(const JsonNode& node, const std::vector<std::string>& mode_names,
                                   const Grid& grid, const std::vector<Boundary>& boundaries,
                                   const ActionSpace& actions, BuildContext& ctx) {
  JsonNode dyn = node.at("dynamics");
  std::vector<ModeModel> modes;
  const bool per_mode = dyn.is_object() && !dyn.contains("type");
  if (per_mode) {
    for (const auto& [key, v] : dyn.raw().items())
      if (std::find(mode_names.begin(), mode_names.end(), key) == mode_names.end())
        dyn.at(key).fail("unknown mode '" + key + "' (declared in /model/modes)");
  } else if (node.contains("modes") && mode_names.size() > 1 && !dyn.is_object()) {
    dyn.fail_expected("a dynamics object, or one per mode");
  }
  for (const auto& mode : mode_names) {
    if (per_mode && !dyn.contains(mode)) dyn.fail("missing the dynamics of mode '" + mode + "'");
    JsonNode dm = per_mode ? dyn.at(mode) : dyn;
    ModeModel mm;
    mm.name = mode;
    mm.dynamics = ctx.dynamics(dm, grid, actions);
    const JsonNode noise_node = mode_noise(node, dm);
    mm.noise = ctx.noise(noise_node, grid.dimension());
    for (Index j = 0; j < grid.dimension(); ++j)
      if (boundaries[static_cast<std::size_t>(j)] == Boundary::Periodic &&
          std::holds_alternative<CorrelatedGaussianNoise>(mm.noise))
        noise_node.fail("periodic axis '" + grid.axis(j).name() +
                        "' needs noise independent across axes (sigma or variance)");
    modes.push_back(std::move(mm));
  }
  return modes;
}

// One switch's probability: a number, or an expression of the axes and inputs.
ModeSwitch parse_switch(const JsonNode& p_node, Index from, Index to,
                        const std::vector<std::string>& vars) {
  ModeSwitch s;
  s.from = from;
  s.to = to;
  if (p_node.is_string()) {
    try {
      s.probability = std::make_shared<const Expression>(p_node.as_string(), vars);
    } catch (const ExpressionError& e) {
      p_node.fail(e.what());
    }
  } else {
    s.probability = p_node.as_probability();
  }
  return s;
}

// Where the switches stand in the spec, for messages about their values.
struct SwitchNodes {
  std::vector<JsonNode> switches;  ///< parallel to GridModel::switches: /model/switching/a/b
  std::vector<JsonNode> modes;     ///< per mode: /model/switching/a
};

std::vector<ModeSwitch> parse_switches(const JsonNode& node,
                                       const std::vector<std::string>& mode_names, const Grid& grid,
                                       const ActionSpace& actions, SwitchNodes& at) {
  std::vector<ModeSwitch> switches;
  auto sw = node.find("switching");
  if (!sw) return switches;
  if (mode_names.size() < 2) sw->fail("switching needs at least two modes in /model/modes");
  if (!sw->is_object()) sw->fail_expected("an object: {from mode: {to mode: probability}}");
  std::vector<std::string> vars;
  for (const auto& ax : grid.axes())
    vars.push_back(ax.name());
  for (const auto& in : actions.input_names())
    vars.push_back(in);
  at.modes.resize(mode_names.size());
  for (const auto& [from, targets] : sw->raw().items()) {
    JsonNode from_node = sw->at(from);
    auto fi = std::find(mode_names.begin(), mode_names.end(), from);
    if (fi == mode_names.end()) from_node.fail("unknown mode '" + from + "'");
    if (!from_node.is_object()) from_node.fail_expected("an object {to mode: probability}");
    at.modes[static_cast<std::size_t>(fi - mode_names.begin())] = from_node;
    for (const auto& [to, p] : targets.items()) {
      JsonNode p_node = from_node.at(to);
      auto ti = std::find(mode_names.begin(), mode_names.end(), to);
      if (ti == mode_names.end()) p_node.fail("unknown mode '" + to + "'");
      if (ti == fi)
        p_node.fail("the probability of staying is what the switches leave; list other modes only");
      switches.push_back(
          parse_switch(p_node, fi - mode_names.begin(), ti - mode_names.begin(), vars));
      at.switches.push_back(p_node);
    }
  }
  return switches;
}

// Where a switching probability left [0, 1]: the cell centre and the action (v: the centre, then
// the action's inputs).
std::string at_cell(const GridModel& model, const std::vector<Real>& v, ActionId a) {
  std::string out = " at the cell centre (";
  for (Index j = 0; j < model.grid.dimension(); ++j)
    out += (j ? ", " : "") + model.grid.axis(j).name() + " = " +
           round_trip(v[static_cast<std::size_t>(j)]);
  return out + ") with action '" + model.actions.label(a) + "'";
}

// Whether interval bounds over the box vlo..vhi (the cell centres', then the inputs') prove the
// switches from `mode` in [0, 1] with a sum of at most 1 (the builder's tolerance, 1e-12).
bool switches_proven(const GridModel& model, Index mode, const std::vector<Real>& vlo,
                     const std::vector<Real>& vhi) {
  Real away = 0;
  for (const auto& s : model.switches) {
    if (s.from != mode) continue;
    if (const auto* c = std::get_if<Real>(&s.probability)) {
      away += *c;  // in [0, 1]: as_probability
      continue;
    }
    std::pair<Real, Real> b;
    try {
      b = std::get<std::shared_ptr<const Expression>>(s.probability)->bounds(vlo, vhi);
    } catch (const UnsupportedError&) {
      return false;  // no interval form: evaluated at the centres instead
    }
    if (!(b.first >= 0 && b.second <= 1)) return false;
    away += b.second;
  }
  return away <= 1 + 1e-12;
}

// The switches from `mode` for action a at every cell centre, as the builder evaluates them;
// fails at the switch's pointer (the mode's for the sum). Returns the evaluations made.
Index sweep_switches(const GridModel& model, const SwitchNodes& at, Index mode, ActionId a,
                     std::vector<Real>& v, Index budget) {
  const Index d = model.grid.dimension();
  Index count = 0;
  for (Index cell = 0; cell < model.grid.size() && count < budget; ++cell) {
    model.grid.center(cell, std::span<Real>(v.data(), static_cast<std::size_t>(d)));
    Real away = 0;
    for (std::size_t k = 0; k < model.switches.size(); ++k) {
      const ModeSwitch& s = model.switches[k];
      if (s.from != mode) continue;
      Real p = 0;
      if (const auto* c = std::get_if<Real>(&s.probability)) {
        p = *c;
      } else {
        try {
          p = std::get<std::shared_ptr<const Expression>>(s.probability)->evaluate(v);
        } catch (const ExpressionError& e) {
          at.switches[k].fail(e.what() + at_cell(model, v, a));
        }
        ++count;
      }
      if (!(p >= 0 && p <= 1))
        at.switches[k].fail("expected a probability in [0, 1], got " + round_trip(p) +
                            at_cell(model, v, a));
      away += p;
    }
    if (away > 1 + 1e-12)
      at.modes[static_cast<std::size_t>(mode)].fail(
          "the probabilities of switching away from mode '" +
          model.modes[static_cast<std::size_t>(mode)].name + "' sum to " + round_trip(away) +
          at_cell(model, v, a) + ", more than 1");
  }
  return count;
}

// The builder evaluates the switching probabilities at every cell centre and action; one outside
// [0, 1], or a sum above 1, was a ModelError there without file or pointer (issue 30 review).
// Checked here with the switch's pointer, the cell and the action: interval bounds over the box
// of the centres prove most switches at once (constants, 0.9*s with s an input, T/40); the others
// are evaluated at the centres, up to kSweepBudget evaluations (beyond, the builder still checks).
void check_switching(const GridModel& model, const SwitchNodes& at) {
  if (model.switches.empty()) return;
  constexpr Index kSweepBudget = 10'000'000;
  const Index d = model.grid.dimension(), inputs = model.actions.input_dimension();
  const auto n = static_cast<std::size_t>(d + inputs);
  std::vector<Real> vlo(n), vhi(n), v(n);
  for (Index j = 0; j < d; ++j) {
    const Axis& axis = model.grid.axis(j);
    vlo[static_cast<std::size_t>(j)] = axis.center(0);
    vhi[static_cast<std::size_t>(j)] = axis.center(axis.size() - 1);
  }
  const Eigen::MatrixXd& u = model.actions.inputs();
  Index budget = kSweepBudget;
  for (Index mode = 0; mode < model.num_modes(); ++mode) {
    for (Index i = 0; i < inputs; ++i) {  // first all actions at once
      vlo[static_cast<std::size_t>(d + i)] = u.col(i).minCoeff();
      vhi[static_cast<std::size_t>(d + i)] = u.col(i).maxCoeff();
    }
    if (switches_proven(model, mode, vlo, vhi)) continue;
    for (ActionId a = 0; a < static_cast<ActionId>(model.actions.size()); ++a) {
      for (Index i = 0; i < inputs; ++i)
        vlo[static_cast<std::size_t>(d + i)] = vhi[static_cast<std::size_t>(d + i)] =
            v[static_cast<std::size_t>(d + i)] = u(a, i);
      if (switches_proven(model, mode, vlo, vhi)) continue;
      budget -= sweep_switches(model, at, mode, a, v, budget);
      if (budget <= 0) return;
    }
  }
}

}  // namespace

GridModel parse_grid_model(const JsonNode& node, BuildContext& ctx) {
  std::set<std::string> names;
  std::vector<Boundary> boundaries;
  Grid grid = parse_grid(node.at("state"), names, boundaries);
  const std::vector<std::string> mode_names = parse_mode_names(node);
  auto input_node = node.find("inputs");
  ActionSpace actions = parse_inputs(input_node ? &*input_node : nullptr, names);
  std::vector<ModeModel> modes = parse_modes(node, mode_names, grid, boundaries, actions, ctx);
  SwitchNodes switch_nodes;
  std::vector<ModeSwitch> switches = parse_switches(node, mode_names, grid, actions, switch_nodes);
  Real truncation = 1e-12;
  if (auto t = node.find("truncation")) truncation = t->as_real();
  GridModel model{std::move(grid),    std::move(boundaries), std::move(modes),
                  std::move(actions), std::move(switches),   truncation};
  try {
    model.validate();
  } catch (const ModelError& e) {
    node.fail(e.what());
  }
  check_switching(model, switch_nodes);
  return model;
}

}  // namespace reach::detail
