// SPDX-License-Identifier: Apache-2.0
#include <catch2/catch.hpp>

#include "../support/load.h"
#include "reach/core/error.h"
#include "reach/model/action_space.h"
#include "reach/space/grid.h"
#include "reach/space/hybrid_space.h"

using namespace reach;
using Catch::Matchers::Contains;

TEST_CASE("Axis::cells tiles [lo, hi] with centers at lo + (i + 1/2) h", "[space]") {
  Axis a = Axis::cells("x", -1.0, 1.0, 4);  // h = 0.5 (hand calculation)
  CHECK(a.size() == 4);
  CHECK(a.step() == Approx(0.5));
  CHECK(a.center(0) == Approx(-0.75));
  CHECK(a.center(3) == Approx(0.75));
  CHECK(a.domain_lo() == Approx(-1.0));
  CHECK(a.domain_hi() == Approx(1.0));
  CHECK(a.cell_of(-1.0) == 0);
  CHECK(a.cell_of(-0.51) == 0);
  CHECK(a.cell_of(-0.49) == 1);
  CHECK(a.cell_of(1.0) == 3);  // the closed upper edge belongs to the last cell
  CHECK(a.cell_of(1.0001) == -1);
  CHECK(a.cell_of(-1.0001) == -1);
  CHECK(a.cell_of(std::nan("")) == -1);
}

TEST_CASE("Axis::nodes puts nodes at lo + i*step up to hi", "[space]") {
  // The paper's pan axis: [-pi/2, 0] by 0.0262 rad -> floor(1.5708/0.0262) + 1 = 60 nodes.
  Axis pan = Axis::nodes("pan", -M_PI / 2, 0.0, 0.0262);
  CHECK(pan.size() == 60);
  CHECK(pan.center(0) == Approx(-M_PI / 2));
  CHECK(pan.center(59) == Approx(-M_PI / 2 + 59 * 0.0262));
  // 0..1 by 0.1 has 11 nodes although 1/0.1 rounds below 10 in binary floating point.
  CHECK(Axis::nodes("t", 0.0, 1.0, 0.1).size() == 11);
  CHECK(pan.cell_of(-M_PI / 2 + 0.0131 - 1e-9) == 0);
  CHECK(pan.cell_of(-M_PI / 2 + 0.0131 + 1e-9) == 1);
}

TEST_CASE("Axis rejects reversed bounds and empty axes", "[space][errors]") {
  CHECK_THROWS_WITH(Axis::cells("x", 1.0, 0.0, 3), Contains("axis 'x'") && Contains("lo < hi"));
  CHECK_THROWS_WITH(Axis::cells("x", 0.0, 1.0, 0), Contains("number of cells"));
  CHECK_THROWS_WITH(Axis::nodes("y", 0.0, 1.0, -0.1), Contains("step must be > 0, got -0.1"));
  CHECK_THROWS_AS(Axis::nodes("y", 1.0, 0.0, 0.1), ModelError);
}

TEST_CASE("Grid flattens in C order, last axis fastest", "[space]") {
  Grid g({Axis::cells("x", 0, 3, 3), Axis::cells("y", 0, 2, 2)});
  CHECK(g.size() == 6);
  std::vector<Index> m{2, 1};
  CHECK(g.flat(m) == 5);  // 2*2 + 1
  CHECK(g.multi_index(3) == std::vector<Index>{1, 1});
  CHECK(g.center(3) == std::vector<Real>{1.5, 1.5});
  std::vector<Real> p{2.9, 0.1};
  CHECK(g.cell_of(p) == 4);
  std::vector<Real> out{3.5, 0.1};
  CHECK_FALSE(g.cell_of(out).has_value());
  CHECK(g.axis_index("y") == 1);
  CHECK_FALSE(g.axis_index("z").has_value());
  // Round trip on every index.
  for (Index i = 0; i < g.size(); ++i)
    CHECK(g.flat(g.multi_index(i)) == i);
  CHECK_THROWS_WITH(Grid({Axis::cells("x", 0, 1, 2), Axis::cells("x", 0, 1, 2)}),
                    Contains("axis name 'x' is used twice"));
}

TEST_CASE("ProductSpace is mixed radix and rejects empty factors", "[space]") {
  ProductSpace p({2, 3, 4});
  CHECK(p.size() == 24);
  CHECK(p.stride(0) == 12);
  CHECK(p.stride(2) == 1);
  CHECK(p.unflat(23) == std::vector<Index>{1, 2, 3});
  CHECK_THROWS_WITH(ProductSpace({2, 0}), Contains("factor 1 has size 0"));
}

TEST_CASE("HybridSpace lays modes one after the other", "[space]") {
  HybridSpace h({Mode{"off", Grid({Axis::cells("T", 0, 1, 3)})},
                 Mode{"on", Grid({Axis::cells("T", 0, 1, 5)})}});
  CHECK(h.size() == 8);
  CHECK(h.offset(1) == 3);
  CHECK(h.flat(1, 2) == 5);
  auto loc = h.locate(5);
  CHECK(loc.mode == 1);
  CHECK(loc.grid_index == 2);
  CHECK(h.locate(2).mode == 0);
  CHECK(h.mode_index("on") == 1);
  CHECK_THROWS_WITH(h.locate(8), Contains("state 8 out of range [0, 8)"));
  CHECK_THROWS_WITH(HybridSpace({Mode{"a", Grid({Axis::cells("T", 0, 1, 1)})},
                                 Mode{"a", Grid({Axis::cells("T", 0, 1, 1)})}}),
                    Contains("mode name 'a' is used twice"));
}

// Issue 30, item 18: an axis from -1e308 to 1e308 has the width inf, so its cells' width and
// centres were inf or NaN, found only later as non-finite means. An axis is refused unless its
// width, its ends and its neighbouring centres are finite and distinct doubles.
TEST_CASE("Axis refuses widths and cells that doubles cannot represent", "[space][errors]") {
  // 1e308 - (-1e308) = 2e308 > DBL_MAX ~ 1.8e308: inf.
  CHECK_THROWS_WITH(Axis::cells("x", -1e308, 1e308, 10),
                    Contains("axis 'x'") && Contains("the width hi - lo is not a finite double"));
  CHECK_THROWS_AS(Axis::nodes("x", -1e308, 1e308, 1e300), ModelError);
  // Within range: 2e307 is finite, cells of 2e306.
  CHECK(Axis::cells("x", -1e307, 1e307, 10).center(9) == Approx(0.9e307));
  // [1, 1 + 4e-16] is two ulps wide (ulp(1) = 2^-52 ~ 2.2e-16): 100 cells would share centres.
  CHECK_THROWS_WITH(Axis::cells("x", 1.0, 1.0 + 4e-16, 100),
                    Contains("neighbouring cell centres are the same double"));
  // ulp(1e16) = 2, so nodes 0.5 apart from 1e16 collapse onto each other.
  CHECK_THROWS_WITH(Axis::nodes("x", 1e16, 1e16 + 4, 0.5),
                    Contains("neighbouring cell centres are the same double"));
  // A step of 1e-12 over [0, 1]: 1e12 + 1 nodes, over the limit of 2^32 - 1.
  CHECK_THROWS_WITH(Axis::nodes("x", 0.0, 1.0, 1e-12),
                    Contains("a step of 1e-12 over [0, 1] gives 1e+12 nodes, more than the "
                             "limit 4294967295"));
}

// Issue 30 review: input points 1, 1.0000005, 1.000001 are distinct doubles, but their labels were
// printed with 6 significant digits, all "s=1", and the grid was refused as "action label 's=1'
// is used twice" (exit 4). An axis whose labels collide so is printed exactly.
TEST_CASE("Input grid labels tell apart points that differ beyond 6 digits", "[space][actions]") {
  const ActionSpace close = ActionSpace::grid({InputAxis{"s", 1, 1.000001, 3}});
  REQUIRE(close.size() == 3);
  CHECK(close.label(0) == "s=1");
  CHECK(close.label(1) == "s=1.0000005");  // 1 + 0.000001/2, shortest round trip
  CHECK(close.label(2) == "s=1.000001");
  // Axes whose 6-digit labels differ keep them (the labels in existing results do not change).
  const ActionSpace usual =
      ActionSpace::grid({InputAxis{"u", -1, 1, 4}, InputAxis{"v", 1, 1.000001, 2}});
  CHECK(usual.label(0) == "u=-1,v=1");
  CHECK(usual.label(2) == "u=-0.333333,v=1");
  CHECK(usual.label(3) == "u=-0.333333,v=1.000001");
}

// Issue 30 review: a switching probability outside [0, 1] was a ModelError at build time with no
// file or pointer; the spec reader now checks it (tests/spec_errors/grid_switching_*). Where
// interval bounds are loose it evaluates at the cell centres, as the builder does: 4 x (1 - x)
// has the bounds [0.01, 3.61] over the centres 0.05 ... 0.95 (interval arithmetic, by hand) but is
// at most 4 * 0.45 * 0.55 = 0.99 at a centre, so the spec is accepted and solves.
TEST_CASE("Switching probabilities with loose bounds are checked at the cell centres",
          "[space][switching]") {
  nlohmann::json spec = {
      {"model",
       {{"type", "grid"},
        {"state", {{{"name", "x"}, {"lo", 0}, {"hi", 1}, {"cells", 10}}}},
        {"modes", {"a", "b"}},
        {"dynamics", {{"type", "affine"}, {"A", {{1}}}, {"noise", {{"type", "none"}}}}},
        {"switching", {{"a", {{"b", "4*x*(1-x)"}}}}}}},
      {"objective",
       {{"type", "safety"},
        {"optimize", "max"},
        {"horizon", 1},
        {"safe", {{"type", "box"}, {"bounds", {{"x", {0, 1}}}}}}}}};
  CHECK_NOTHROW(test::load_json(spec, "loose_switching"));
  spec["model"]["switching"]["a"]["b"] = "4.2*x*(1-x)";  // 4.2 * 0.2475 = 1.0395 at x = 0.45
  CHECK_THROWS_WITH(test::load_json(spec, "loose_switching"),
                    Catch::Contains("at /model/switching/a/b: expected a probability in [0, 1], "
                                    "got 1.0395") &&
                        Catch::Contains("at the cell centre (x = 0.45) with action 'none'"));
}
