// SPDX-License-Identifier: Apache-2.0
// The property reader: the forms the issue lists, the state-formula connectives, and errors
// with their column.
#include <catch2/catch.hpp>

#include "reach/core/error.h"
#include "reach/interchange/property.h"

using namespace reach;
using Catch::Matchers::Contains;

TEST_CASE("Properties parse into direction, path operator, bound and formulas", "[property]") {
  auto p = parse_property(R"(Pmax=? [ "safe" U<=9 "target" ])");
  CHECK(p.direction == Direction::Sup);
  CHECK(p.path == Property::Path::Until);
  CHECK(p.bound == 9);
  CHECK(p.left.label == "safe");
  CHECK(p.right.label == "target");
  CHECK(to_string(p) == R"(Pmax=? [ "safe" U<=9 "target" ])");

  auto f = parse_property(R"(Pmin=?[F<=3 "goal"])");
  CHECK(f.direction == Direction::Inf);
  CHECK(f.path == Property::Path::Eventually);
  CHECK(f.bound == 3);
  auto g = parse_property(R"(Pmax=? [ G "safe" ])");
  CHECK(g.path == Property::Path::Globally);
  CHECK(!g.bound);
  // U<k is U<=k-1 (PRISM).
  CHECK(parse_property(R"(Pmax=? [ F<10 "goal" ])").bound == 9);
  CHECK(!parse_property(R"(Pmax=? [ "a" U "b" ])").bound);

  auto c = parse_property(R"(Pmax=? [ !"crash" & ("a" | "b") U<=5 "goal" | "home" ])");
  CHECK(c.left.kind == StateFormula::Kind::And);
  CHECK(c.left.operands[0].kind == StateFormula::Kind::Not);
  CHECK(c.left.operands[1].kind == StateFormula::Kind::Or);
  CHECK(c.right.kind == StateFormula::Kind::Or);
  CHECK(to_string(c) == R"(Pmax=? [ (!"crash" & ("a" | "b")) U<=5 ("goal" | "home") ])");
  CHECK(parse_property("Pmin=? [ true U false ]").left.kind == StateFormula::Kind::True);
}

TEST_CASE("Properties become the objective of a spec", "[property]") {
  auto ra = objective_node(parse_property(R"(Pmax=? [ "safe" U<=9 "target" ])"));
  CHECK(ra["type"] == "reach_avoid");
  CHECK(ra["horizon"] == 9);
  // PRISM counts a target state reached even if unsafe: K' = safe | target.
  CHECK(ra["safe"]["type"] == "union");
  CHECK(objective_node(parse_property(R"(Pmin=? [ F "goal" ])"))["horizon"] == "unbounded");
  CHECK(objective_node(parse_property(R"(Pmin=? [ true U<=2 "goal" ])"))["type"] == "reach");
  auto g = objective_node(parse_property(R"(Pmax=? [ G<=4 !"bad" ])"));
  CHECK(g["type"] == "safety");
  CHECK(g["safe"]["type"] == "complement");
}

TEST_CASE("Malformed properties are refused with the column", "[property][errors]") {
  auto fails = [](const char* text, const char* expected) {
    INFO(text);
    CHECK_THROWS_WITH(parse_property(text, "--property"), Contains(expected));
  };
  fails(R"(P=? [ F "a" ])", "--property:1:1: expected Pmax=? or Pmin=?, got 'P'");
  fails(R"(Pmax>=0.5 [ F "a" ])", "--property:1:5: expected '=' after Pmax");
  fails(R"(Pmax=0.5 [ F "a" ])", "--property:1:6: expected '?' (only queries");
  fails(R"(Pmax=? [ F<=x "a" ])", "--property:1:13: expected a step bound");
  fails(R"(Pmax=? [ F a ])", "--property:1:12: expected a state formula");
  fails(R"(Pmax=? [ F "a ])", "--property:1:12: a label's closing '\"' is missing");
  fails(R"(Pmax=? [ "a" "b" ])", "--property:1:14: expected U (until)");
  fails(R"(Pmax=? [ X "a" ])", "--property:1:10: the next operator X is not supported");
  fails(R"(Pmax=? [ F "a" ] extra)", "--property:1:18: unexpected 'extra'");
  fails(R"(Pmax=? [ F ("a" ])", "--property:1:17: expected ')'");
}
