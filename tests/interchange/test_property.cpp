// SPDX-License-Identifier: Apache-2.0
// The property reader: the forms the issue lists, the state-formula connectives, and errors
// with their column.
#include <catch2/catch.hpp>

#include "../support/files.h"
#include "../support/load.h"
#include "reach/core/error.h"
#include "reach/interchange/property.h"
#include "reach/solve/backward_recursion.h"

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
  auto x = parse_property(R"(Pmax=? [ X !"goal" ])");
  CHECK(x.path == Property::Path::Next);
  CHECK(x.right.kind == StateFormula::Kind::Not);
  CHECK(to_string(x) == R"(Pmax=? [ X !"goal" ])");
  CHECK(objective_node(x)["type"] == "reach");
  CHECK(objective_node(x)["horizon"] == 1);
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
  fails(R"(Q=? [ F "a" ])", "--property:1:1: expected Pmax=?, Pmin=? or P with a bound, got 'Q'");
  fails(R"(Pmax>=0.5 [ F "a" ])", "--property:1:5: expected '=' after Pmax");
  fails(R"(Pmax=0.5 [ F "a" ])", "--property:1:6: expected '?' after Pmax=");
  fails(R"(Pmax=? [ F<=x "a" ])", "--property:1:13: expected a step bound");
  fails(R"(Pmax=? [ F a ])", "--property:1:12: expected a state formula");
  fails(R"(Pmax=? [ F "a ])", "--property:1:12: a label's closing '\"' is missing");
  fails(R"(Pmax=? [ "a" "b" ])", "--property:1:14: expected U (until)");
  fails(R"(Pmax=? [ F "a" ] extra)", "--property:1:18: unexpected 'extra'");
  fails(R"(Pmax=? [ F ("a" ])", "--property:1:17: expected ')'");
}

TEST_CASE("Deeply nested properties are refused, not a stack overflow", "[property][errors]") {
  // Issue 30: 10 000 parentheses or 50 000 '!' crashed the recursive reader (SIGSEGV).
  const std::string parens =
      "Pmax=? [ F " + std::string(10000, '(') + "\"goal\"" + std::string(10000, ')') + " ]";
  // Column 112: "Pmax=? [ F " is 11 characters, then the 101st '('.
  CHECK_THROWS_WITH(parse_property(parens, "--property"),
                    Contains("--property:1:112: more than 100 levels of nesting"));
  const std::string nots = "Pmax=? [ F " + std::string(50000, '!') + "\"goal\" ]";
  CHECK_THROWS_WITH(parse_property(nots, "--property"),
                    Contains("--property:1:112: more than 100 levels of nesting"));
  // 100 levels are fine.
  const std::string deep = "Pmax=? [ F " + std::string(50, '(') + std::string(50, '!') +
                           "\"goal\"" + std::string(50, ')') + " ]";
  CHECK(parse_property(deep).right.kind == StateFormula::Kind::Not);
}

TEST_CASE("Path formulas may stand in parentheses as PRISM allows", "[property]") {
  // Issue 30: (F "goal") was refused.
  CHECK(parse_property(R"(Pmax=? [ (F "goal") ])").path == Property::Path::Eventually);
  auto u = parse_property(R"(Pmin=? [ ((true U<=3 "goal")) ])");
  CHECK(u.path == Property::Path::Until);
  CHECK(u.bound == 3);
  CHECK(parse_property(R"(Pmax=? [ ( G<=2 !"bad" ) ])").path == Property::Path::Globally);
  // A parenthesised state formula before U is still one.
  auto s = parse_property(R"(Pmax=? [ ("a" | ("b")) U "c" ])");
  CHECK(s.left.kind == StateFormula::Kind::Or);
  CHECK(s.right.label == "c");
  CHECK_THROWS_WITH(parse_property(R"(Pmax=? [ (F "goal" ])", "--property"),
                    Contains("--property:1:20: expected ')'"));
}

TEST_CASE("Probability bounds take PRISM's meaning on an MDP", "[property]") {
  // PRISM: P>=p and P>p hold where Pmin meets them, P<=p and P<p where Pmax does.
  auto ge = parse_property(R"(P>=0.5 [ F<=9 "target" ])");
  REQUIRE(ge.threshold);
  CHECK(ge.direction == Direction::Inf);
  CHECK(ge.threshold->op == ProbabilityBound::Op::AtLeast);
  CHECK(ge.threshold->p == 0.5);
  CHECK(to_string(ge) == R"(P>=0.5 [ F<=9 "target" ])");
  auto lt = parse_property(R"(P<0.25 [ G "safe" ])");
  CHECK(lt.direction == Direction::Sup);
  CHECK(lt.threshold->op == ProbabilityBound::Op::Below);
  CHECK(parse_property(R"(P>0 [ F "a" ])").direction == Direction::Inf);
  CHECK(parse_property(R"(P<=1 [ F "a" ])").direction == Direction::Sup);
  CHECK(satisfies(*ge.threshold, 0.5));
  CHECK(!satisfies(*ge.threshold, 0.49));
  CHECK(!satisfies(*lt.threshold, 0.25));
  CHECK(satisfies(*lt.threshold, 0.2));
  // The objective is the optimum that decides the bound.
  CHECK(objective_node(ge)["optimize"] == "min");
  CHECK(objective_node(lt)["optimize"] == "max");
}

TEST_CASE("Queries the reader does not support get a specific message", "[property][errors]") {
  auto fails = [](const char* text, const char* expected) {
    INFO(text);
    CHECK_THROWS_WITH(parse_property(text, "--property"), Contains(expected));
  };
  fails(R"(R=? [ F "goal" ])", "--property:1:1: reward properties (R=? [ ... ]) are not supported");
  fails(R"(R{"time"}min=? [ F "goal" ])", "--property:1:1: reward properties");
  fails(R"(filter(max, Pmax=? [ F "goal" ], "init"))",
        "--property:1:1: filter(...) is not supported");
  fails(R"(multi(Pmax=? [ F "a" ], Pmax=? [ F "b" ]))",
        "--property:1:1: multi-objective queries (multi(...)) are not supported");
  fails(R"(P=? [ F "a" ])", "--property:1:2: P=? needs Pmax=? or Pmin=? on an MDP");
  fails(R"(P>=1.5 [ F "a" ])", "--property:1:4: expected a probability in [0, 1], got '1.5'");
  fails(R"(P>=0.5 F "a")", "--property:1:8: expected '[' opening the path formula");
}

TEST_CASE("X is the probability of the next state satisfying the formula", "[property]") {
  // PRISM's tiny model (docs' reference); "safe" = {0, 1, 4}. By hand, max over choices of the
  // mass moving into safe: 0: a 0.5 (to 1), b 0.9 (to 0); 1: a 0.5, b 0.8; 2, 3: 0; 4: 1.
  // F<=1 "safe" would give 1 at 0 and 1, which are safe themselves.
  const auto fx = test::source_path("tests/interchange/fixtures");
  const double pmax[] = {0.9, 0.8, 0, 0, 1}, pmin[] = {0.5, 0.5, 0, 0, 1};
  for (const char* text : {R"(Pmax=? [ X "safe" ])", R"(Pmin=? [ (X "safe") ])"}) {
    INFO(text);
    const Property p = parse_property(text);
    nlohmann::json spec = {{"model",
                            {{"type", "prism"},
                             {"transitions", (fx / "tiny.tra").string()},
                             {"labels", (fx / "tiny.lab").string()}}},
                           {"objective", objective_node(p)}};
    auto loaded = test::load_json(spec, "next");
    loaded.built.problem = next_step_problem(p, loaded.built.problem);
    const auto r = reach::solve(loaded);
    for (Index x = 0; x < 5; ++x)
      CHECK(r.value(0, x) ==
            Approx(p.direction == Direction::Sup ? pmax[x] : pmin[x]).margin(1e-15));
  }
}

TEST_CASE("Nested temporal and P operators get a specific message", "[property][errors]") {
  // Issue 30 review: each said "expected a state formula ... got 'X'". Columns counted by hand.
  auto fails = [](const char* text, const char* expected) {
    INFO(text);
    CHECK_THROWS_WITH(parse_property(text, "--property"), Contains(expected));
  };
  const char* ltl = "nested temporal operators (LTL) are not supported";
  fails(R"(Pmax=? [ X X "a" ])", "--property:1:12: nested temporal operators (LTL)");
  fails(R"(Pmax=? [ F G "a" ])", "--property:1:12: nested temporal operators (LTL)");
  fails(R"(Pmax=? [ G X "a" ])", "--property:1:12: nested temporal operators (LTL)");
  fails(R"(Pmax=? [ "safe" U<=3 X "t" ])", "--property:1:22: nested temporal operators (LTL)");
  fails(R"(Pmax=? [ !(F "a") ])", "--property:1:12: nested temporal operators (LTL)");
  fails(R"(Pmin=? [ F "a" U "b" ])", "--property:1:16: nested temporal operators (LTL)");
  fails(R"(Pmax=? [ F ("a" U "b") ])", "--property:1:17: nested temporal operators (LTL)");
  fails(R"(Pmax=? [ X X "a" ])", ltl);
  // The message says what is supported.
  fails(R"(Pmax=? [ X X "a" ])", "one F, G, X or U");
  const char* pctl = "nested P operators are not supported";
  fails(R"(Pmax=? [ F P>=0.5 [ G "a" ] ])", "--property:1:12: nested P operators");
  fails(R"(Pmax=? [ F Pmax=? [ G "a" ] ])", "--property:1:12: nested P operators");
  fails(R"(Pmax=? [ F "a" & P>0.5 [ X "b" ] ])", "--property:1:18: nested P operators");
  fails(R"(Pmax=? [ F P>=0.5 [ G "a" ] ])", pctl);
  fails(R"(Pmax=? [ F P>=0.5 [ G "a" ] ])", "label those states");
}
