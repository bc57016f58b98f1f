// SPDX-License-Identifier: Apache-2.0
// Issue 30, items 4 and 7: named sets are a DAG. A chain of 20 000 refs overflowed the stack
// while the sets were built (SIGSEGV), and s_i = union(ref s_{i+1}, ref s_{i+1}) was walked once
// per path, 2^levels times (24 levels: 7.4 s; 30 levels: over 120 s).
#include <catch2/catch.hpp>

#include <string>

#include "../support/load.h"
#include "reach/core/error.h"
#include "reach/sets/state_set.h"

using namespace reach;
using Catch::Matchers::Contains;

namespace {

// A 1-D grid on [0, 1] with 10 cells, noise-free, x' = x: a state is in the target at step 0 or
// never, so V_0 is the target's indicator at the cell centre.
nlohmann::json line_spec(nlohmann::json sets, nlohmann::json target) {
  return {
      {"model",
       {{"type", "grid"},
        {"state", {{{"name", "x"}, {"lo", 0}, {"hi", 1}, {"cells", 10}}}},
        {"dynamics", {{"type", "affine"}, {"A", {{1}}}, {"noise", {{"type", "none"}}}}}}},
      {"sets", std::move(sets)},
      {"objective", {{"type", "reach"}, {"optimize", "max"}, {"horizon", 2}, {"target", target}}}};
}

nlohmann::json ref_to(const std::string& name) {
  return {{"type", "ref"}, {"name", name}};
}

std::string name_of(int i) {
  return "s" + std::to_string(i);
}

// The box [0.2, 0.4]: cells 2 and 3 (centres 0.25, 0.35).
const nlohmann::json kBox = {{"type", "box"}, {"bounds", {{"x", {0.2, 0.4}}}}};

void check_values_are_the_box(const LoadedProblem& p) {
  const SolveResult r = solve(p);
  for (Index s = 0; s < 10; ++s)
    CHECK(r.value(0, s) == (s == 2 || s == 3 ? 1.0 : 0.0));  // by hand: the box's cells
}

// A deterministic set that counts the queries that reach it.
class Counted final : public StateSet {
 public:
  Real covering(const Real*, Index, Index) const override { return ++calls, 1.0; }
  bool contains(const Real*, Index, Index, const SetDraw&) const override { return ++calls, true; }
  std::optional<std::pair<Real, Real>> covering_range(const Real*, const Real*, Index,
                                                      Index) const override {
    return ++calls, std::pair<Real, Real>{1.0, 1.0};
  }
  mutable long calls = 0;
};

}  // namespace

TEST_CASE("A chain of 20000 named sets each a ref to the next loads as its last set",
          "[sets][regression]") {
  const int n = 20000;
  nlohmann::json sets = nlohmann::json::object();
  for (int i = 0; i < n; ++i)
    sets[name_of(i)] = ref_to(name_of(i + 1));
  sets[name_of(n)] = kBox;
  check_values_are_the_box(test::load_json(line_spec(sets, ref_to(name_of(0))), "chain.json"));
}

TEST_CASE("A chain of 200000 named sets loads as its last set", "[sets][regression]") {
  // Over 120 s before: the reader's callback parser rescanned /sets at the end of each member
  // (quadratic), and the sets were searched for by name one after the other.
  const int n = 200000;
  nlohmann::json sets = nlohmann::json::object();
  for (int i = 0; i < n; ++i)
    sets[name_of(i)] = ref_to(name_of(i + 1));
  sets[name_of(n)] = kBox;
  check_values_are_the_box(test::load_json(line_spec(sets, ref_to(name_of(0))), "long.json"));
}

TEST_CASE("A ref cycle through 20000 named sets is refused at the ref that closes it",
          "[sets][regression][errors]") {
  const int n = 20000;
  nlohmann::json sets = nlohmann::json::object();
  for (int i = 0; i < n; ++i)
    sets[name_of(i)] = ref_to(name_of((i + 1) % n));
  CHECK_THROWS_WITH(test::load_json(line_spec(sets, ref_to(name_of(0))), "cycle.json"),
                    Contains("cycle.json: at /sets/") && Contains("/name: set '") &&
                        Contains("' refers to itself"));
}

TEST_CASE("Sets nested 20000 deep through refs are refused with a pointer",
          "[sets][regression][errors]") {
  const int n = 20000;
  nlohmann::json sets = nlohmann::json::object();
  for (int i = 0; i < n; ++i)
    sets[name_of(i)] = {{"type", "union"}, {"of", {ref_to(name_of(i + 1))}}};
  sets[name_of(n)] = kBox;
  // The limit of sets nested in one JSON value (spec/reader.cpp), counted through refs.
  CHECK_THROWS_WITH(
      test::load_json(line_spec(sets, ref_to(name_of(0))), "deep.json"),
      Contains("deep.json: at /sets/s") && Contains("nested more than 200 levels deep"));
}

TEST_CASE("Named sets each the union of the next twice load and solve as the last set",
          "[sets][regression]") {
  // 30 levels: 2^30 paths from s0 to the box, 31 distinct sets.
  const int n = 30;
  nlohmann::json sets = nlohmann::json::object();
  for (int i = 0; i < n; ++i)
    sets[name_of(i)] = {{"type", "union"},
                        {"of", {ref_to(name_of(i + 1)), ref_to(name_of(i + 1))}}};
  sets[name_of(n)] = kBox;
  check_values_are_the_box(test::load_json(line_spec(sets, ref_to(name_of(0))), "dag.json"));
}

TEST_CASE("A set shared by every level of a DAG is queried once per query", "[sets]") {
  auto leaf = std::make_shared<Counted>();
  StateSetPtr s = leaf;
  for (int i = 0; i < 20; ++i)  // 2^20 paths to the leaf
    s = i % 2 ? make_union({s, s}) : make_intersection({s, make_complement(make_complement(s))});
  const Real x[1] = {0.5};
  CHECK(s->covering(x, 0, 0) == 1.0);  // by hand: every level of 1 is 1
  CHECK(leaf->calls == 1);
  CHECK(s->contains(x, 0, 0, SetDraw{}));
  CHECK(leaf->calls == 2);
  const auto r = s->covering_range(x, x, 0, 0);
  REQUIRE(r);
  CHECK(r->first == 1.0);
  CHECK(leaf->calls == 3);
  std::vector<Index> ids;
  s->collect_random_leaves(ids);
  CHECK(ids.empty());
  CHECK_FALSE(s->is_random());
}

TEST_CASE("A random set reached twice in a DAG is still reported twice", "[sets][random-sets]") {
  RandomCenter c;
  c.mean = {{0.0}};
  c.sigma = {0.1};
  StateSetPtr s = make_random_ball(7, {0}, c, 0.5);
  for (int i = 0; i < 40; ++i)  // 2^40 paths: the report must not list them all
    s = make_union({s, s});
  std::vector<Index> ids;
  s->collect_random_leaves(ids);
  REQUIRE(ids.size() >= 2);
  CHECK(ids.size() < 100);
  for (Index id : ids)
    CHECK(id == 7);
  CHECK(s->is_random());
}
