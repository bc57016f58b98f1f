// SPDX-License-Identifier: Apache-2.0
// One interface, one conformance suite: every KernelOperator (the CSR kernel, the factored kernel)
// passes the same checks against references that share no code with the operator: each row's
// entries summed by hand (long double), the optimum found by enumerating the rows, and the
// recursion's stage written out state by state.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <random>

#include "reach/core/error.h"
#include "reach/model/factored_kernel.h"
#include "reach/model/kernel_builder.h"
#include "reach/model/kernel_operator.h"

using namespace reach;
using Catch::Matchers::Contains;

namespace {

std::vector<Real> random_values(Index n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<Real> u(0, 1);
  std::vector<Real> v(static_cast<std::size_t>(n));
  for (auto& x : v)
    x = u(rng);
  return v;
}

// A CSR kernel whose states have different numbers of rows (action 1 missing in odd states),
// sub-stochastic rows and ties between actions.
std::shared_ptr<const KernelOperator> irregular_csr() {
  const Index n = 7;
  KernelBuilder b(n, 3);
  for (Index s = 0; s < n; ++s) {
    b.add(s, 0, s, 0.5);
    b.add(s, 0, (s + 1) % n, 0.5);
    if (s % 2 == 0) b.add(s, 1, (s + 3) % n, 0.9);  // loses 0.1
    b.add(s, 2, (s + 1) % n, 0.5);                  // ties with action 0 where v(s) = v(s+1)
    b.add(s, 2, s, 0.5);
  }
  return std::make_shared<const TransitionKernel>(b.build());
}

std::shared_ptr<const KernelOperator> factored_grid() {
  Grid grid({Axis::cells("x", 0, 1, 6), Axis::cells("y", 0, 1, 5)});
  Eigen::MatrixXd u(3, 1);
  u << -0.2, 0.0, 0.3;
  auto f = std::make_shared<ExpressionDynamics>(std::vector<std::string>{"x + u", "0.7 * y + 0.2"},
                                                std::vector<std::string>{"x", "y"},
                                                std::vector<std::string>{"u"});
  GridModel model{grid,
                  {Boundary::Absorb, Boundary::Saturate},
                  {ModeModel{"m", f, GaussianNoise{Eigen::Vector2d(0.15, 0.1)}}},
                  ActionSpace::from_list({"l", "s", "r"}, {"u"}, u),
                  {},
                  0.0};
  return std::make_shared<const FactoredKernel>(model);
}

// H(row, v) from the row's entries, in long double: independent of the operator's summation.
long double reference_expectation(const KernelOperator& k, Index r, const std::vector<Real>& v) {
  RowBuffer buffer;
  const RowView row = k.row(r, buffer);
  long double h = 0;
  for (std::size_t e = 0; e < row.values.size(); ++e)
    h += static_cast<long double>(row.values[e]) * v[row.columns[e]];
  return h;
}

void check_operator(const KernelOperator& k) {
  const Index n = k.num_states();
  const RowGroups groups = k.row_groups();
  const auto v = random_values(n, 11);
  auto work = k.make_workspace();
  INFO(k.storage());

  SECTION("rows: groups, actions in increasing order, columns ascending, sums <= 1") {
    Index rows = 0;
    for (Index s = 0; s < n; ++s) {
      REQUIRE(groups.end(s) > groups.begin(s));
      for (Index r = groups.begin(s); r < groups.end(s); ++r, ++rows) {
        if (r > groups.begin(s)) CHECK(groups.action(r) > groups.action(r - 1));
        CHECK(groups.find(s, groups.action(r)) == r);
        RowBuffer buffer;
        const RowView row = k.row(r, buffer);
        long double sum = 0;
        for (std::size_t e = 0; e < row.values.size(); ++e) {
          if (e > 0) CHECK(row.columns[e] > row.columns[e - 1]);
          CHECK(row.values[e] >= 0);
          sum += row.values[e];
        }
        CHECK(sum <= 1 + kRowSumTolerance);
        // The deficit record bounds every row's lost mass.
        CHECK(1 - sum <= k.deficit().max_row_deficit + 1e-15);
      }
    }
    CHECK(rows == groups.num_rows());
    CHECK(groups.find(0, static_cast<ActionId>(k.num_actions())) == -1);
  }

  SECTION("optimise: the optimum over each state's rows and its lowest action") {
    for (Direction d : {Direction::Sup, Direction::Inf}) {
      std::vector<Real> best(static_cast<std::size_t>(n));
      std::vector<ActionId> arg(best.size());
      k.optimise({0, n}, d, v.data(), best.data(), arg.data(), work.get(), 1);
      for (Index s = 0; s < n; ++s) {
        long double want = d == Direction::Sup ? -1 : 2;
        for (Index r = groups.begin(s); r < groups.end(s); ++r) {
          const long double h = reference_expectation(k, r, v);
          want = d == Direction::Sup ? std::max(want, h) : std::min(want, h);
        }
        CHECK(std::abs(best[static_cast<std::size_t>(s)] - static_cast<double>(want)) < 1e-14);
        // The action attains the optimum, and no lower action beats it.
        const Index r = groups.find(s, arg[static_cast<std::size_t>(s)]);
        REQUIRE(r >= 0);
        CHECK(std::abs(reference_expectation(k, r, v) - want) < 1e-14);
      }
      // A block of states gives the same numbers as the whole.
      std::vector<Real> part(3);
      std::vector<ActionId> part_arg(3);
      k.optimise({2, 5}, d, v.data(), part.data(), part_arg.data(), work.get(), 2);
      for (Index i = 0; i < 3; ++i) {
        CHECK(part[static_cast<std::size_t>(i)] == best[static_cast<std::size_t>(2 + i)]);
        CHECK(part_arg[static_cast<std::size_t>(i)] == arg[static_cast<std::size_t>(2 + i)]);
      }
    }
  }

  SECTION("evaluate: one given row per state; actions not enabled are refused") {
    std::vector<ActionId> actions(static_cast<std::size_t>(n));
    for (Index s = 0; s < n; ++s)
      actions[static_cast<std::size_t>(s)] = groups.action(groups.end(s) - 1);
    std::vector<Real> out(actions.size());
    k.evaluate({0, n}, actions.data(), v.data(), out.data(), work.get(), 1);
    for (Index s = 0; s < n; ++s)
      CHECK(std::abs(out[static_cast<std::size_t>(s)] -
                     static_cast<double>(reference_expectation(k, groups.end(s) - 1, v))) < 1e-14);
    actions[0] = static_cast<ActionId>(k.num_actions());
    CHECK_THROWS_WITH(k.evaluate({0, n}, actions.data(), v.data(), out.data(), work.get(), 1),
                      Contains("is not enabled in state 0"));
  }

  SECTION("stage: the operator's own (fused) stage is bit for bit stage_by_optimise") {
    // Covering functions of every kind: a dense a, an indicator a + b, and a constant.
    std::vector<Real> a_values = random_values(n, 5);
    for (auto& x : a_values)
      x *= 0.5;
    std::vector<std::uint8_t> member(static_cast<std::size_t>(n));
    for (Index s = 0; s < n; ++s)
      member[static_cast<std::size_t>(s)] = s % 3 != 0;
    std::vector<Real> upper(a_values);
    for (Index s = 0; s < n; ++s)
      upper[static_cast<std::size_t>(s)] =
          std::min<Real>(1, a_values[static_cast<std::size_t>(s)] + 0.3);
    const CoveringFunction dense_a = CoveringFunction::dense(a_values);
    const CoveringFunction dense_upper = CoveringFunction::dense(upper);
    const CoveringFunction empty = CoveringFunction::empty(n);
    const CoveringFunction indicator = CoveringFunction::indicator(member);
    const CoveringFunction everything = CoveringFunction::everything(n);
    const std::pair<const CoveringFunction*, const CoveringFunction*> pairs[] = {
        {&dense_a, &dense_upper},
        {&empty, &indicator},
        {&empty, &everything},
        {&dense_a, &everything}};
    for (const auto& [lo, hi] : pairs)
      for (Direction d : {Direction::Sup, Direction::Inf}) {
        const StageCoefficients c{*lo, *hi};
        std::vector<Real> fused(static_cast<std::size_t>(n)), reference(fused.size());
        std::vector<ActionId> mu(fused.size()), mu_reference(fused.size());
        std::vector<Real> best(fused.size());
        std::vector<ActionId> arg(fused.size());
        ClampStats s1, s2;
        k.stage(c, d, v.data(), fused.data(), mu.data(), work.get(), 2, best, arg, s1);
        stage_by_optimise(k, c, d, v.data(), reference.data(), mu_reference.data(), work.get(), 1,
                          best, arg, s2);
        CHECK(fused == reference);
        CHECK(mu == mu_reference);
        // And each value is a + b * opt H, written out.
        for (Index s = 0; s < n; ++s) {
          const Real b = c.b(s);
          if (b <= 0) {
            CHECK(mu[static_cast<std::size_t>(s)] == groups.action(groups.begin(s)));
            CHECK(fused[static_cast<std::size_t>(s)] == c.a(s));
          } else {
            const Index r = groups.find(s, mu[static_cast<std::size_t>(s)]);
            CHECK(std::abs(fused[static_cast<std::size_t>(s)] -
                           (c.a(s) + b * static_cast<double>(reference_expectation(k, r, v)))) <
                  1e-14);
          }
        }
      }
  }

  SECTION("materialize: the same rows as an explicit matrix, refused above the limit") {
    const auto m = k.materialize();
    REQUIRE(m->num_rows() == groups.num_rows());
    const auto w = random_values(n, 3);
    for (Index r = 0; r < groups.num_rows(); ++r)
      CHECK(std::abs(m->expectation(r, w.data()) -
                     static_cast<double>(reference_expectation(k, r, w))) < 1e-14);
    if (k.explicit_rows() == nullptr)
      CHECK_THROWS_AS(k.materialize(1.0), ModelError);
    else
      CHECK(k.materialize(1.0).get() == k.explicit_rows());  // stored: no copy, no check
  }
}

}  // namespace

TEST_CASE("The CSR kernel is a conforming KernelOperator", "[model][operator]") {
  check_operator(*irregular_csr());
}

TEST_CASE("The factored kernel is a conforming KernelOperator", "[model][operator]") {
  check_operator(*factored_grid());
}
