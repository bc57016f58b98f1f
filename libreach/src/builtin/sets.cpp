// SPDX-License-Identifier: Apache-2.0
// The built-in set types. Each factory receives a node the reader has checked against the
// parameters declared here, and builds a StateSet (sets/state_set.h).
#include <cmath>
#include <iomanip>
#include <sstream>

#include "reach/builtin/builtin_types.h"
#include "reach/core/error.h"
#include "reach/core/format.h"
#include "reach/json/read_helpers.h"

namespace reach::detail {

namespace {

Index axis_of(BuildContext& ctx, const JsonNode& where, const std::string& name) {
  auto j = ctx.set_space().axis(name);
  if (!j) {
    if (ctx.set_space().axis_names.empty())
      where.fail("unknown state axis '" + name +
                 "' (this model's states have no axes; use "
                 "\"states\" or \"covering\" sets)");
    where.fail("unknown state axis '" + name + "'");
  }
  return *j;
}

std::vector<Index> axes_of(BuildContext& ctx, const JsonNode& list) {
  std::vector<Index> axes;
  for (std::size_t i = 0; i < list.array_size(); ++i)
    axes.push_back(axis_of(ctx, list.at(i), list.at(i).as_string()));
  if (axes.empty()) list.fail_expected("a non-empty array of axis names");
  return axes;
}

// Explicit models: state s is the point x = (s).
Index state_of_point(const Real* x) {
  return static_cast<Index>(x[0]);
}

class StateList final : public StateSet {
 public:
  explicit StateList(std::vector<std::uint8_t> member) : member_(std::move(member)) {}
  Real covering(const Real* x, Index, Index) const override { return inside(x) ? 1.0 : 0.0; }
  bool contains(const Real* x, Index, Index, const SetDraw&) const override { return inside(x); }

 private:
  bool inside(const Real* x) const {
    return member_[static_cast<std::size_t>(state_of_point(x))] != 0;
  }
  std::vector<std::uint8_t> member_;
};

// A random set given by its covering function alone (explicit models).
class CoveringTable final : public StateSet {
 public:
  explicit CoveringTable(std::vector<Real> p) : p_(std::move(p)) {}
  Real covering(const Real* x, Index, Index) const override {
    return p_[static_cast<std::size_t>(state_of_point(x))];
  }
  bool contains(const Real* x, Index, Index, const SetDraw&) const override {
    return covering(x, 0, 0) >= 1;
  }

 private:
  std::vector<Real> p_;
};

Index state_named(BuildContext& ctx, const JsonNode& n) {
  const SetSpace& space = ctx.set_space();
  if (space.state_names.empty())
    n.fail("sets of named states need a model with named states (\"type\": \"explicit\")");
  if (n.is_number()) return n.as_integer(0, static_cast<Index>(space.state_names.size()) - 1);
  auto s = space.state(n.as_string());
  if (!s) n.fail("unknown state '" + n.as_string() + "'");
  return *s;
}

// Squares of a random ball's lengths must be finite: Boost's chi-square CDF throws on an
// infinite argument (issue 30: a radius of 1e160, a drift of 1e308 were internal errors).
constexpr Real kMaxLength = 1e154;

void check_coordinates(const JsonNode& where, const std::vector<Real>& v) {
  for (Real x : v)
    if (!(std::abs(x) <= kMaxLength))
      where.fail("expected coordinates of magnitude at most " + round_trip(kMaxLength) + ", got " +
                 round_trip(x));
}

void check_sigma(const JsonNode& where, Real sigma) {
  if (!(sigma <= kMaxLength))
    where.fail("expected a standard deviation whose square is finite (at most " +
               round_trip(kMaxLength) + "), got " + round_trip(sigma));
}

// A random walk's means start + k drift and standard deviations sigma sqrt(k), k = 0..N.
void check_random_walk(const JsonNode& c, const RandomCenter& center, Index horizon) {
  for (std::size_t k = 0; k < center.mean.size(); ++k)
    for (Real m : center.mean[k])
      if (!(std::abs(m) <= kMaxLength))
        c.at(c.contains("drift") && k > 0 ? "drift" : "start")
            .fail("expected a drift with start + k drift of magnitude at most " +
                  round_trip(kMaxLength) + " for every step k <= " + std::to_string(horizon) +
                  ", got " + round_trip(m) + " at step " + std::to_string(k));
  if (!(center.sigma.back() <= kMaxLength))
    c.at("sigma").fail(
        "expected a standard deviation whose square is finite at every step (sigma sqrt(k) at "
        "most " +
        round_trip(kMaxLength) + " for k <= " + std::to_string(horizon) + "), got " +
        round_trip(c.at("sigma").as_real()));
}

StateSetPtr random_ball(const JsonNode& node, BuildContext& ctx) {
  std::vector<Index> axes = axes_of(ctx, node.at("axes"));
  const auto d = static_cast<Index>(axes.size());
  const Real radius = read_positive(node.at("radius"), "a radius");
  if (!(radius <= kMaxLength))
    node.at("radius").fail("expected a radius whose square is finite (at most " +
                           round_trip(kMaxLength) + "), got " + round_trip(radius));
  JsonNode c = node.at("center");
  enum class CenterType { Gaussian, RandomWalk };
  static constexpr std::pair<std::string_view, CenterType> kCenters[] = {
      {"gaussian", CenterType::Gaussian}, {"random_walk", CenterType::RandomWalk}};
  if (!c.is_object()) c.fail_expected("a center distribution object with a \"type\"");
  RandomCenter center;
  switch (c.at("type").as_enum(kCenters)) {
    case CenterType::Gaussian: {
      c.require_fields({"type"}, {"mean", "mean_per_step", "sigma", "sigma_per_step"});
      if (c.contains("mean") == c.contains("mean_per_step"))
        c.fail("give exactly one of \"mean\" and \"mean_per_step\"");
      if (c.contains("sigma") == c.contains("sigma_per_step"))
        c.fail("give exactly one of \"sigma\" and \"sigma_per_step\"");
      if (auto m = c.find("mean")) {
        center.mean.push_back(read_vector(*m, d, "the center's mean"));
        check_coordinates(*m, center.mean.back());
      } else {
        JsonNode mp = c.at("mean_per_step");
        if (mp.array_size() == 0) mp.fail_expected("a non-empty array of means");
        for (std::size_t k = 0; k < mp.array_size(); ++k) {
          center.mean.push_back(read_vector(mp.at(k), d, "a mean"));
          check_coordinates(mp.at(k), center.mean.back());
        }
      }
      if (auto s = c.find("sigma")) {
        center.sigma.push_back(read_nonnegative(*s, "a standard deviation"));
        check_sigma(*s, center.sigma.back());
      } else {
        JsonNode sp = c.at("sigma_per_step");
        if (sp.array_size() == 0) sp.fail_expected("a non-empty array of standard deviations");
        for (std::size_t k = 0; k < sp.array_size(); ++k) {
          center.sigma.push_back(read_nonnegative(sp.at(k), "a standard deviation"));
          check_sigma(sp.at(k), center.sigma.back());
        }
      }
      break;
    }
    case CenterType::RandomWalk: {
      c.require_fields({"type", "start", "sigma"}, {"drift"});
      auto start = read_vector(c.at("start"), d, "the start");
      std::vector<Real> drift(static_cast<std::size_t>(d), 0.0);
      if (auto dr = c.find("drift")) drift = read_vector(*dr, d, "the drift per step");
      const Real sigma = read_nonnegative(c.at("sigma"), "a standard deviation");
      center = RandomCenter::random_walk(start, drift, sigma, ctx.horizon());
      check_random_walk(c, center, ctx.horizon());
      break;
    }
  }
  Index samples = 0;
  std::uint64_t seed = 1;
  if (auto s = node.find("samples")) samples = s->as_integer(1, 100'000'000);
  if (auto s = node.find("seed")) seed = static_cast<std::uint64_t>(s->as_integer(0));
  // Each random_ball node is its own random object (a named set shares it through refs).
  return make_random_ball(ctx.random_source("random_ball@" + node.pointer()), axes, center, radius,
                          samples, seed);
}

// The nesting a JSON value may have (spec/reader.cpp), counted through refs too: queries recurse
// once per level, and 20 000 levels of union(ref ...) overflowed the stack (issue 30).
constexpr Index kMaxSetDepth = 200;
StateSetPtr within_depth(const JsonNode& node, StateSetPtr s) {
  if (nesting_depth(*s) > kMaxSetDepth + 1)
    node.fail("nested more than " + std::to_string(kMaxSetDepth) +
              " levels deep, counting the sets that refs name");
  return s;
}

std::vector<StateSetPtr> children(const JsonNode& of, BuildContext& ctx) {
  std::vector<StateSetPtr> out;
  for (std::size_t i = 0; i < of.array_size(); ++i)
    out.push_back(ctx.set(of.at(i)));
  return out;
}

Parameter set_list(std::string name, std::string doc) {
  return {.name = std::move(name),
          .type = ParamType::SetArray,
          .required = true,
          .doc = std::move(doc)};
}

void register_set_states(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "states",
         .summary = "the listed states of an explicit model",
         .parameters = {{.name = "states",
                         .type = ParamType::Array,
                         .required = true,
                         .doc = "state names or indices",
                         .json_schema = {{"type", "array"},
                                         {"items", {{"type", {"string", "integer"}}}}}}},
         .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) -> StateSetPtr {
           JsonNode list = node.at("states");
           std::vector<std::uint8_t> member(ctx.set_space().state_names.size(), 0);
           if (member.empty()) state_named(ctx, node);  // explains the model needed
           for (std::size_t i = 0; i < list.array_size(); ++i)
             member[static_cast<std::size_t>(state_named(ctx, list.at(i)))] = 1;
           return std::make_shared<StateList>(std::move(member));
         })});
}

void register_set_label(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "label",
         .summary = "the states carrying an atomic proposition of an imported model (prism, "
                    "matrix_market)",
         .parameters = {{.name = "label",
                         .type = ParamType::String,
                         .required = true,
                         .doc = "a label declared in the model's .lab file"}},
         .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) -> StateSetPtr {
           JsonNode name = node.at("label");
           const ModelDefinition& model = ctx.model();
           const std::vector<StateId>* states = model.label(name.as_string());
           if (states == nullptr) {
             const auto names = model.label_names();
             if (names.empty())
               name.fail(
                   "this model has no labels (label sets are for imported models: "
                   "prism, matrix_market with a .lab file)");
             std::string known;
             for (const auto& n : names)
               known += (known.empty() ? "" : ", ") + n;
             name.fail("unknown label '" + name.as_string() + "' (the model declares: " + known +
                       ")");
           }
           std::vector<std::uint8_t> member(static_cast<std::size_t>(model.num_states()), 0);
           for (StateId s : *states)
             member[s] = 1;
           return std::make_shared<StateList>(std::move(member));
         })});
}

void register_set_covering(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "covering",
         .summary = "a random set of an explicit model, given by its covering function",
         .parameters = {{.name = "values",
                         .type = ParamType::Object,
                         .required = true,
                         .doc = "{state name: P(state in the set)}; states not listed: 0",
                         .json_schema = {{"type", "object"},
                                         {"additionalProperties",
                                          {{"type", "number"}, {"minimum", 0}, {"maximum", 1}}}}}},
         .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) -> StateSetPtr {
           JsonNode values = node.at("values");
           std::vector<Real> p(ctx.set_space().state_names.size(), 0.0);
           if (p.empty()) state_named(ctx, node);
           for (const auto& [name, v] : values.raw().items()) {
             JsonNode pn = values.at(name);
             auto s = ctx.set_space().state(name);
             if (!s) pn.fail("unknown state '" + name + "'");
             p[static_cast<std::size_t>(*s)] = pn.as_probability();
           }
           return std::make_shared<CoveringTable>(std::move(p));
         })});
}

void register_set_box(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "box",
         .summary = "an axis-aligned box: lo <= x_axis <= hi on the named axes",
         .parameters = {{.name = "bounds",
                         .type = ParamType::Object,
                         .required = true,
                         .doc = "{axis: [lo, hi]}; other axes are unconstrained",
                         .json_schema = {{"type", "object"},
                                         {"minProperties", 1},
                                         {"additionalProperties",
                                          {{"type", "array"},
                                           {"items", {{"type", "number"}}},
                                           {"minItems", 2},
                                           {"maxItems", 2}}}}}},
         .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) -> StateSetPtr {
           JsonNode bounds = node.at("bounds");
           if (bounds.raw().empty()) bounds.fail_expected("an object {axis: [lo, hi]}");
           std::vector<Index> axes;
           std::vector<Real> lo, hi;
           for (const auto& [name, v] : bounds.raw().items()) {
             JsonNode b = bounds.at(name);
             axes.push_back(axis_of(ctx, b, name));
             auto range = read_vector(b, 2, "[lo, hi]");
             if (range[0] > range[1])
               b.fail("expected lo <= hi, got [" + round_trip(range[0]) + ", " +
                      round_trip(range[1]) + "]");
             lo.push_back(range[0]);
             hi.push_back(range[1]);
           }
           return make_box(axes, lo, hi);
         })});
}

void register_set_ball(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "ball",
         .summary = "a Euclidean ball |x_axes - center| <= radius",
         .parameters = {{.name = "center",
                         .type = ParamType::Object,
                         .required = true,
                         .doc = "{axis: coordinate}",
                         .json_schema = {{"type", "object"},
                                         {"minProperties", 1},
                                         {"additionalProperties", {{"type", "number"}}}}},
                        {.name = "radius",
                         .type = ParamType::Number,
                         .required = true,
                         .doc = "the radius",
                         .minimum = 0,
                         .exclusive_minimum = true}},
         .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) -> StateSetPtr {
           JsonNode center = node.at("center");
           if (center.raw().empty()) center.fail_expected("an object {axis: coordinate}");
           std::vector<Index> axes;
           std::vector<Real> c;
           for (const auto& [name, v] : center.raw().items()) {
             axes.push_back(axis_of(ctx, center.at(name), name));
             c.push_back(center.at(name).as_real());
           }
           return make_ball(axes, c, read_positive(node.at("radius"), "a radius"));
         })});
}

void register_set_polytope(Registry& r) {
  r.add(
      {.kind = TypeKind::Set,
       .name = "polytope",
       .summary = "a polytope A x_axes <= b",
       .parameters =
           {{.name = "axes",
             .type = ParamType::StringArray,
             .required = true,
             .doc = "the axes x_axes, in the order of A's columns"},
            {.name = "A",
             .type = ParamType::Matrix,
             .required = true,
             .doc = "#constraints x #axes"},
            {.name = "b", .type = ParamType::NumberArray, .required = true, .doc = "#constraints"}},
       .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) -> StateSetPtr {
         std::vector<Index> axes = axes_of(ctx, node.at("axes"));
         auto b = read_vector(node.at("b"), -1, "constraint bounds b");
         Eigen::MatrixXd A =
             read_matrix(node.at("A"), static_cast<Index>(b.size()),
                         static_cast<Index>(axes.size()), "the constraint matrix A");
         return make_polytope(
             axes, A, Eigen::Map<Eigen::VectorXd>(b.data(), static_cast<Eigen::Index>(b.size())));
       })});
}

void register_set_expression(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "expression",
         .summary = "the points where a muparser expression of the axes and k is nonzero",
         .parameters = {{.name = "expression",
                         .type = ParamType::String,
                         .required = true,
                         .doc = "e.g. \"x^2 + v^2 < 1 && k >= 3\""}},
         .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) -> StateSetPtr {
           JsonNode e = node.at("expression");
           std::vector<std::string> vars = ctx.set_space().axis_names;
           if (vars.empty()) node.fail("expression sets need a model with state axes (a grid)");
           vars.push_back("k");
           try {
             return make_predicate(std::make_shared<const Expression>(e.as_string(), vars),
                                   static_cast<Index>(ctx.set_space().axis_names.size()),
                                   "at " + node.file() + " " + node.pointer());
           } catch (const ExpressionError& err) {
             e.fail(err.what());
           }
         })});
}

void register_set_everything(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "everything",
         .summary = "every state",
         .factory = SetFactory([](const JsonNode&, BuildContext&) { return make_everything(); })});
}

void register_set_nothing(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "nothing",
         .summary = "no state",
         .factory = SetFactory([](const JsonNode&, BuildContext&) { return make_nothing(); })});
}

void register_set_modes(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "modes",
         .summary = "the states in the named discrete modes",
         .parameters = {{.name = "modes",
                         .type = ParamType::StringArray,
                         .required = true,
                         .doc = "mode names"}},
         .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) -> StateSetPtr {
           JsonNode list = node.at("modes");
           std::vector<Index> modes;
           for (std::size_t i = 0; i < list.array_size(); ++i) {
             auto q = ctx.set_space().mode(list.at(i).as_string());
             if (!q) list.at(i).fail("unknown mode '" + list.at(i).as_string() + "'");
             modes.push_back(*q);
           }
           return make_modes(modes);
         })});
}

void register_set_union(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "union",
         .summary = "the union; covering 1 - prod(1 - p_i) (independent random parts)",
         .parameters = {set_list("of", "the sets")},
         .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) {
           return within_depth(node, make_union(children(node.at("of"), ctx)));
         })});
}

void register_set_intersection(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "intersection",
         .summary = "the intersection; covering prod p_i (independent random parts)",
         .parameters = {set_list("of", "the sets")},
         .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) {
           return within_depth(node, make_intersection(children(node.at("of"), ctx)));
         })});
}

void register_set_complement(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "complement",
         .summary = "the complement; covering 1 - p",
         .parameters = {{.name = "of", .type = ParamType::Set, .required = true, .doc = "the set"}},
         .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) {
           return within_depth(node, make_complement(ctx.set(node.at("of"))));
         })});
}

void register_set_time_indexed(Registry& r) {
  r.add({.kind = TypeKind::Set,
         .name = "time_indexed",
         .summary = "a different set at each step k = 0..N",
         .parameters = {set_list("steps", "N + 1 sets, one per step")},
         .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) -> StateSetPtr {
           JsonNode steps = node.at("steps");
           if (static_cast<Index>(steps.array_size()) != ctx.horizon() + 1)
             steps.fail("expected one set per step k = 0..N, i.e. " +
                        std::to_string(ctx.horizon() + 1) + " entries, got " +
                        std::to_string(steps.array_size()));
           std::vector<StateSetPtr> per_step;
           for (std::size_t k = 0; k < steps.array_size(); ++k)
             per_step.push_back(ctx.set(steps.at(k)));
           return within_depth(node, make_time_indexed(per_step));
         })});
}

void register_set_terminal(Registry& r) {
  r.add(
      {.kind = TypeKind::Set,
       .name = "terminal",
       .summary = "nothing before step N, the given set at N",
       .parameters =
           {{.name = "set", .type = ParamType::Set, .required = true, .doc = "the set at step N"}},
       .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) -> StateSetPtr {
         std::vector<StateSetPtr> per_step(static_cast<std::size_t>(ctx.horizon()), make_nothing());
         per_step.push_back(ctx.set(node.at("set")));
         return within_depth(node, make_time_indexed(per_step));
       })});
}

void register_set_ref(Registry& r) {
  r.add(
      {.kind = TypeKind::Set,
       .name = "ref",
       .summary = "the set defined as /sets/NAME",
       .parameters =
           {{.name = "name", .type = ParamType::String, .required = true, .doc = "a key of /sets"}},
       .factory = SetFactory([](const JsonNode& node, BuildContext& ctx) {
         JsonNode n = node.at("name");
         return ctx.named_set(n.as_string(), n);
       })});
}

void register_set_random_ball(Registry& r) {
  r.add(
      {.kind = TypeKind::Set,
       .name = "random_ball",
       .summary = "a ball of fixed radius around a random (Gaussian) center; exact covering "
                  "(noncentral chi-square) or sampled",
       .parameters = {{.name = "axes",
                       .type = ParamType::StringArray,
                       .required = true,
                       .doc = "the axes of the ball"},
                      {.name = "radius",
                       .type = ParamType::Number,
                       .required = true,
                       .doc = "the radius",
                       .minimum = 0,
                       .exclusive_minimum = true},
                      {.name = "center",
                       .type = ParamType::Object,
                       .required = true,
                       .doc = "{\"type\": \"gaussian\", mean | mean_per_step, sigma | "
                              "sigma_per_step} or {\"type\": \"random_walk\", start, sigma, drift}",
                       .json_schema = {{"type", "object"},
                                       {"required", {"type"}},
                                       {"properties",
                                        {{"type", {{"enum", {"gaussian", "random_walk"}}}}}}}},
                      {.name = "samples",
                       .type = ParamType::Integer,
                       .doc = "estimate the covering function from this many draws (absent: exact)",
                       .minimum = 1,
                       .maximum = 100'000'000},
                      {.name = "seed",
                       .type = ParamType::Integer,
                       .doc = "seed of the draws",
                       .default_value = 1,
                       .minimum = 0}},
       .factory = SetFactory(random_ball)});
}

}  // namespace

void register_builtin_sets(Registry& r) {
  register_set_states(r);
  register_set_label(r);
  register_set_covering(r);
  register_set_box(r);
  register_set_ball(r);
  register_set_polytope(r);
  register_set_expression(r);
  register_set_everything(r);
  register_set_nothing(r);
  register_set_modes(r);
  register_set_union(r);
  register_set_intersection(r);
  register_set_complement(r);
  register_set_time_indexed(r);
  register_set_terminal(r);
  register_set_ref(r);
  register_set_random_ball(r);
}

}  // namespace reach::detail
