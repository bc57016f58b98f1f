// SPDX-License-Identifier: Apache-2.0
#include <catch2/catch.hpp>

#include "reach/core/error.h"
#include "reach/sets/covering_sequence.h"

using namespace reach;
using Catch::Matchers::Contains;

TEST_CASE("Covering functions of each kind give their values", "[sets]") {
  auto c = CoveringFunction::constant(4, 0.25);
  CHECK(c.kind() == CoveringFunction::Kind::Constant);
  CHECK(c[3] == 0.25);
  std::vector<Index> members{1, 3};
  auto ind = CoveringFunction::indicator_of(4, members);
  CHECK(ind.to_vector() == std::vector<Real>{0, 1, 0, 1});
  CHECK(ind.complement().to_vector() == std::vector<Real>{1, 0, 1, 0});
  auto d = CoveringFunction::dense({0.1, 0.5, 1.0});
  CHECK(d.complement()[0] == Approx(0.9));
  CHECK(d.first_violation_of_subset(CoveringFunction::everything(3)) == -1);
  CHECK(CoveringFunction::everything(3).first_violation_of_subset(d) == 0);
}

TEST_CASE("Covering functions reject values outside [0, 1]", "[sets][errors]") {
  CHECK_THROWS_WITH(CoveringFunction::dense({0.2, 1.5}),
                    Contains("value 1.5 at state 1 is not a probability in [0, 1]"));
  CHECK_THROWS_WITH(CoveringFunction::dense({-0.1}), Contains("value -0.1 at state 0"));
  CHECK_THROWS_AS(CoveringFunction::dense({std::nan("")}), ModelError);
  CHECK_THROWS_WITH(CoveringFunction::constant(2, 2.0), Contains("constant value 2"));
  std::vector<Index> bad{5};
  CHECK_THROWS_WITH(CoveringFunction::indicator_of(3, bad), Contains("state 5 out of range"));
}

TEST_CASE("Covering sequences store shared steps once", "[sets]") {
  // Terminal hitting: empty for k < N, K at k = N. Two functions stored for N + 1 = 6 steps.
  std::vector<std::shared_ptr<const CoveringFunction>> f{
      std::make_shared<const CoveringFunction>(CoveringFunction::empty(3)),
      std::make_shared<const CoveringFunction>(CoveringFunction::everything(3))};
  auto s = CoveringSequence::shared(f, {0, 0, 0, 0, 0, 1});
  CHECK(s.num_steps() == 6);
  CHECK(s.num_functions() == 2);
  CHECK(s.at(4)[0] == 0);
  CHECK(s.at(5)[0] == 1);
  CHECK(s.complement().at(5)[0] == 0);
  auto c = CoveringSequence::constant(CoveringFunction::everything(3));
  CHECK(c.is_constant());
  CHECK(c.at(1000)[2] == 1);
  CHECK_THROWS_WITH(CoveringSequence::shared(f, {0, 2}), Contains("step 1 uses function 2"));
}
